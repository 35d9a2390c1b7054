// test_idl.cpp - proves the IDL -> fastddsgen -> Fast CDR toolchain: every topic
// type round-trips through its generated PubSubType and carries its fully
// qualified DDS type name.

#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "Common.h"
#include "EscTelemetryPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

// Values are part of the wire contract (DroneCAN NodeStatus health order).
static_assert(hil::msg::HEALTH_OK == 0);
static_assert(hil::msg::HEALTH_WARNING == 1);
static_assert(hil::msg::HEALTH_ERROR == 2);
static_assert(hil::msg::HEALTH_CRITICAL == 3);
static_assert(hil::msg::CONTROLLER_MODE_DISARMED == 0);
static_assert(hil::msg::MAX_ROTORS == 16);

// Serializes `in` with the PubSubType into a payload of the type's maximum size,
// deserializes into `out`. Returns false if serialization failed.
template <typename PubSubType, typename T>
bool round_trip(PubSubType& type, T& in, T& out) {
  SerializedPayload_t payload(type.m_typeSize);
  if (!type.serialize(&in, &payload)) {
    return false;
  }
  // The size provider must agree with what was actually written.
  EXPECT_EQ(type.getSerializedSizeProvider(&in)(), payload.length);
  EXPECT_LE(payload.length, type.m_typeSize);
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return true;
}

hil::msg::RotorTelemetry make_rotor(std::uint32_t i) {
  hil::msg::RotorTelemetry r;
  r.node_id(static_cast<std::uint8_t>(20 + i));
  r.omega_radps(100.25 * (i + 1) * (i % 2 == 0 ? 1.0 : -1.0));
  r.failure_flags(0x80000001u >> i);
  r.health(static_cast<hil::msg::Health>(i % 4));
  r.error_count(1000u * i + 7u);
  r.status_age_us(i == 3 ? 0xFFFFFFFFu : 250u * i);
  r.online(i % 3 != 0);
  r.voltage_V(14.8f + static_cast<float>(i));
  r.current_A(2.5f * static_cast<float>(i));
  r.temperature_K(300.0f + static_cast<float>(i));
  r.power_rating_pct(static_cast<std::uint8_t>(10 * i));
  return r;
}

TEST(IdlTypes, TypeNamesAreFullyQualified) {
  hil::msg::RotorCommandPubSubType rotor_command;
  hil::msg::EscTelemetryPubSubType esc_telemetry;
  hil::msg::VehicleStatePubSubType vehicle_state;
  EXPECT_EQ(std::string(rotor_command.getName()), "hil::msg::RotorCommand");
  EXPECT_EQ(std::string(esc_telemetry.getName()), "hil::msg::EscTelemetry");
  EXPECT_EQ(std::string(vehicle_state.getName()), "hil::msg::VehicleState");
  // No @key fields: every topic is a single keyless instance.
  EXPECT_FALSE(rotor_command.m_isGetKeyDefined);
  EXPECT_FALSE(esc_telemetry.m_isGetKeyDefined);
  EXPECT_FALSE(vehicle_state.m_isGetKeyDefined);
}

TEST(IdlTypes, RotorCommandRoundTrips) {
  hil::msg::RotorCommand in;
  in.sim_time_ns(0x0123456789ABCDEFull);
  in.seq(0xFEDCBA98u);
  in.controller_mode(hil::msg::CONTROLLER_MODE_FAILSAFE);
  in.disabled_rotors_mask(0b001001u);
  for (std::uint32_t i = 0; i < hil::msg::MAX_ROTORS; ++i) {
    in.omega_cmd_radps().push_back(i % 3 == 0 ? 0.0 : -1234.5678 + 97.125 * i);
  }

  hil::msg::RotorCommandPubSubType type;
  hil::msg::RotorCommand out;
  ASSERT_TRUE(round_trip(type, in, out));

  EXPECT_EQ(out.sim_time_ns(), 0x0123456789ABCDEFull);
  EXPECT_EQ(out.seq(), 0xFEDCBA98u);
  EXPECT_EQ(out.controller_mode(), hil::msg::CONTROLLER_MODE_FAILSAFE);
  EXPECT_EQ(out.disabled_rotors_mask(), 0b001001u);
  ASSERT_EQ(out.omega_cmd_radps().size(), hil::msg::MAX_ROTORS);
  for (std::size_t i = 0; i < out.omega_cmd_radps().size(); ++i) {
    EXPECT_EQ(out.omega_cmd_radps()[i], in.omega_cmd_radps()[i]) << "rotor " << i;
  }
  EXPECT_TRUE(out == in);
}

TEST(IdlTypes, EscTelemetryRoundTrips) {
  hil::msg::EscTelemetry in;
  in.sim_time_ns(42'000'000'123ull);
  in.seq(7u);
  for (std::uint32_t i = 0; i < 6; ++i) {
    in.rotors().push_back(make_rotor(i));
  }
  in.rotors()[5].voltage_V(std::nanf(""));  // "unknown" must survive

  hil::msg::EscTelemetryPubSubType type;
  hil::msg::EscTelemetry out;
  ASSERT_TRUE(round_trip(type, in, out));

  EXPECT_EQ(out.sim_time_ns(), 42'000'000'123ull);
  EXPECT_EQ(out.seq(), 7u);
  ASSERT_EQ(out.rotors().size(), 6u);
  for (std::uint32_t i = 0; i < 6; ++i) {
    const hil::msg::RotorTelemetry& r = out.rotors()[i];
    const hil::msg::RotorTelemetry e = make_rotor(i);
    SCOPED_TRACE("rotor " + std::to_string(i));
    EXPECT_EQ(r.node_id(), e.node_id());
    EXPECT_EQ(r.omega_radps(), e.omega_radps());
    EXPECT_EQ(r.failure_flags(), e.failure_flags());
    EXPECT_EQ(r.health(), e.health());
    EXPECT_EQ(r.error_count(), e.error_count());
    EXPECT_EQ(r.status_age_us(), e.status_age_us());
    EXPECT_EQ(r.online(), e.online());
    if (i == 5) {
      EXPECT_TRUE(std::isnan(r.voltage_V()));
    } else {
      EXPECT_EQ(r.voltage_V(), e.voltage_V());
    }
    EXPECT_EQ(r.current_A(), e.current_A());
    EXPECT_EQ(r.temperature_K(), e.temperature_K());
    EXPECT_EQ(r.power_rating_pct(), e.power_rating_pct());
  }
  EXPECT_EQ(out.rotors()[3].health(), hil::msg::HEALTH_CRITICAL);
  EXPECT_EQ(out.rotors()[3].status_age_us(), 0xFFFFFFFFu);
}

TEST(IdlTypes, EmptySequencesRoundTrip) {
  hil::msg::EscTelemetry in;
  in.seq(1u);
  hil::msg::EscTelemetryPubSubType type;
  hil::msg::EscTelemetry out;
  out.rotors().push_back(make_rotor(1));  // stale content must be replaced
  ASSERT_TRUE(round_trip(type, in, out));
  EXPECT_TRUE(out.rotors().empty());
  EXPECT_EQ(out.seq(), 1u);
}

TEST(IdlTypes, VehicleStateRoundTrips) {
  hil::msg::VehicleState in;
  in.sim_time_ns(1'000'000'000ull);
  in.seq(123456u);
  in.p_W_m({1.5, -2.25, 10.125});
  in.v_W_mps({0.1, 0.2, -0.3});
  in.q_WB({0.7071067811865476, 0.0, 0.0, 0.7071067811865476});
  in.omega_B_radps({-0.01, 3.14159, 1e-9});

  hil::msg::VehicleStatePubSubType type;
  hil::msg::VehicleState out;
  ASSERT_TRUE(round_trip(type, in, out));

  EXPECT_EQ(out.sim_time_ns(), 1'000'000'000ull);
  EXPECT_EQ(out.seq(), 123456u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(out.p_W_m()[k], in.p_W_m()[k]);
    EXPECT_EQ(out.v_W_mps()[k], in.v_W_mps()[k]);
    EXPECT_EQ(out.omega_B_radps()[k], in.omega_B_radps()[k]);
  }
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(out.q_WB()[k], in.q_WB()[k]);
  }
  // Fixed-size type: serialized size is the maximum size.
  EXPECT_EQ(type.getSerializedSizeProvider(&in)(), type.m_typeSize);
}

// Generated code does not check sequence bounds itself; a sample with more than
// MAX_ROTORS rotors only fails because it overflows the maximum-size payload.
// Publishers must keep sequences within MAX_ROTORS.
TEST(IdlTypes, OversizedSequenceDoesNotFitMaxPayload) {
  hil::msg::RotorCommand command;
  command.omega_cmd_radps().assign(hil::msg::MAX_ROTORS + 1, 1.0);
  hil::msg::RotorCommandPubSubType command_type;
  SerializedPayload_t command_payload(command_type.m_typeSize);
  EXPECT_FALSE(command_type.serialize(&command, &command_payload));

  hil::msg::EscTelemetry telemetry;
  telemetry.rotors().assign(hil::msg::MAX_ROTORS + 1, make_rotor(0));
  hil::msg::EscTelemetryPubSubType telemetry_type;
  SerializedPayload_t telemetry_payload(telemetry_type.m_typeSize);
  EXPECT_FALSE(telemetry_type.serialize(&telemetry, &telemetry_payload));
}

}  // namespace

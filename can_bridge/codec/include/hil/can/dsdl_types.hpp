// The DroneCAN data types the bridge and the virtual ESCs speak, as plain structs with
// encode/decode. Layouts from can_bridge/codec/dsdl/uavcan/ (cited per type); every field is in
// the DSDL default cast mode "saturated" except GlobalTimeSync's "truncated uint56".
//
// encode() clamps each field to its DSDL range (and array counts to their maximum), then packs;
// it cannot fail. decode() returns false when the payload does not have exactly the size the
// layout implies (a fixed-size type of another length, a tail array with leftover bytes or more
// than its maximum elements, a truncated field); `out` is then unspecified.
//
// Tail array optimisation (v0 spec, "Data serialization"): the last field of a type, when it is a
// dynamic array of elements of at least 8 bits, has no length prefix; its length is what is left
// of the payload. Other dynamic arrays have a prefix of array_length_prefix_bits(max) bits.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hil/can/frame.hpp"

namespace hil::can {

// A serialized payload in a fixed buffer (no allocation).
template <std::size_t Capacity>
struct Payload {
  std::array<std::uint8_t, Capacity> bytes{};
  std::size_t size = 0;
  std::span<const std::uint8_t> view() const { return {bytes.data(), size}; }
};

// uavcan.equipment.esc.RawCommand (1030): int14[<=20] cmd, tail array.
struct RawCommand {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1030;
  static constexpr std::uint64_t kSignature = 0x217F5C87D7EC951Dull;
  static constexpr std::size_t kMaxCommands = 20;
  static constexpr unsigned kCommandBits = 14;
  static constexpr std::size_t kMaxPayloadBytes = (kMaxCommands * kCommandBits + 7) / 8;  // 35
  static constexpr std::int16_t kCommandMin = -8192;
  static constexpr std::int16_t kCommandMax = 8191;

  std::array<std::int16_t, kMaxCommands> cmd{};
  std::uint8_t count = 0;  // > 20 is sent as 20
};

// uavcan.equipment.esc.RPMCommand (1031): int18[<=20] rpm, tail array.
struct RPMCommand {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1031;
  static constexpr std::uint64_t kSignature = 0xCE0F9F621CF7E70Bull;
  static constexpr std::size_t kMaxCommands = 20;
  static constexpr unsigned kRpmBits = 18;
  static constexpr std::size_t kMaxPayloadBytes = (kMaxCommands * kRpmBits + 7) / 8;  // 45
  static constexpr std::int32_t kRpmMin = -131072;
  static constexpr std::int32_t kRpmMax = 131071;

  std::array<std::int32_t, kMaxCommands> rpm{};
  std::uint8_t count = 0;
};

// uavcan.equipment.esc.Status (1034): uint32 error_count, float16 voltage, float16 current,
// float16 temperature, int18 rpm, uint7 power_rating_pct, uint5 esc_index = 110 bits.
// Unknown values should be NaN (DSDL comment).
struct EscStatus {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1034;
  static constexpr std::uint64_t kSignature = 0xA9AF28AEA2FBB254ull;
  static constexpr std::size_t kMaxPayloadBytes = 14;

  std::uint32_t error_count = 0;
  float voltage_v = 0.0f;
  float current_a = 0.0f;
  float temperature_k = 0.0f;
  std::int32_t rpm = 0;               // int18
  std::uint8_t power_rating_pct = 0;  // uint7, 0..127
  std::uint8_t esc_index = 0;         // uint5, 0..31
};

// uavcan.equipment.esc.StatusExtended (1036), the current layout (its signature
// 0x02DC203C50960EDC is recomputed from this field list in the tests): uint7 input_pct,
// uint7 output_pct, int9 motor_temperature_degC, uint9 motor_angle, uint19 status_flags,
// uint5 esc_index = 56 bits.
struct EscStatusExtended {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1036;
  static constexpr std::uint64_t kSignature = 0x02DC203C50960EDCull;
  static constexpr std::size_t kMaxPayloadBytes = 7;

  std::uint8_t input_pct = 0;               // uint7
  std::uint8_t output_pct = 0;              // uint7
  std::int16_t motor_temperature_degc = 0;  // int9, -256..255
  std::uint16_t motor_angle_deg = 0;        // uint9, 0..511 (0..360 used)
  std::uint32_t status_flags = 0;           // uint19, product-defined failure flags
  std::uint8_t esc_index = 0;               // uint5
};

// uavcan.protocol.NodeStatus (341): uint32 uptime_sec, uint2 health, uint3 mode, uint3 sub_mode,
// uint16 vendor_specific_status_code = 56 bits.
struct NodeStatus {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 341;
  static constexpr std::uint64_t kSignature = 0x0F0868D0C1A7C6F1ull;
  static constexpr std::size_t kMaxPayloadBytes = 7;
  static constexpr std::uint16_t kMaxBroadcastingPeriodMs = 1000;
  static constexpr std::uint16_t kOfflineTimeoutMs = 3000;

  static constexpr std::uint8_t kHealthOk = 0;
  static constexpr std::uint8_t kHealthWarning = 1;
  static constexpr std::uint8_t kHealthError = 2;
  static constexpr std::uint8_t kHealthCritical = 3;
  static constexpr std::uint8_t kModeOperational = 0;
  static constexpr std::uint8_t kModeInitialization = 1;
  static constexpr std::uint8_t kModeMaintenance = 2;
  static constexpr std::uint8_t kModeSoftwareUpdate = 3;
  static constexpr std::uint8_t kModeOffline = 7;

  std::uint32_t uptime_sec = 0;
  std::uint8_t health = kHealthOk;       // uint2
  std::uint8_t mode = kModeOperational;  // uint3
  std::uint8_t sub_mode = 0;             // uint3
  std::uint16_t vendor_specific_status_code = 0;
};

// uavcan.protocol.GlobalTimeSync (4): truncated uint56 previous_transmission_timestamp_usec.
// Signature 0x20271116A793C2DB, recomputed from the DSDL in the tests. "truncated": values of
// 2^56 and above keep their low 56 bits (not clamped).
struct GlobalTimeSync {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 4;
  static constexpr std::uint64_t kSignature = 0x20271116A793C2DBull;
  static constexpr std::size_t kMaxPayloadBytes = 7;
  static constexpr std::uint16_t kMaxBroadcastingPeriodMs = 1100;
  static constexpr std::uint16_t kMinBroadcastingPeriodMs = 40;

  std::uint64_t previous_transmission_timestamp_usec = 0;  // 0 in the first message
};

// uavcan.protocol.SoftwareVersion (nested): uint8 major, uint8 minor, uint8 optional_field_flags,
// uint32 vcs_commit, uint64 image_crc = 15 bytes.
struct SoftwareVersion {
  static constexpr std::uint8_t kOptionalFieldFlagVcsCommit = 1;
  static constexpr std::uint8_t kOptionalFieldFlagImageCrc = 2;

  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t optional_field_flags = 0;
  std::uint32_t vcs_commit = 0;
  std::uint64_t image_crc = 0;
};

// uavcan.protocol.HardwareVersion (nested): uint8 major, uint8 minor, uint8[16] unique_id,
// uint8[<=255] certificate_of_authenticity. Inside GetNodeInfo.Response it is not the last field,
// so the certificate has an 8-bit length prefix.
struct HardwareVersion {
  static constexpr std::size_t kMaxCertificateBytes = 255;

  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::array<std::uint8_t, 16> unique_id{};
  std::array<std::uint8_t, kMaxCertificateBytes> certificate_of_authenticity{};
  std::uint8_t certificate_of_authenticity_length = 0;
};

// uavcan.protocol.GetNodeInfo (service 1), request: empty.
struct GetNodeInfoRequest {
  static constexpr TransferKind kKind = TransferKind::kRequest;
  static constexpr std::uint16_t kDataTypeId = 1;
  static constexpr std::uint64_t kSignature = 0xEE468A8121C46A9Eull;
  static constexpr std::size_t kMaxPayloadBytes = 0;
};

// uavcan.protocol.GetNodeInfo (service 1), response: NodeStatus status, SoftwareVersion
// software_version, HardwareVersion hardware_version, uint8[<=80] name (tail array).
// 7 + 15 + (2 + 16 + 1 + 255) + 80 = 376 bytes at most: the largest payload of this codec.
struct GetNodeInfoResponse {
  static constexpr TransferKind kKind = TransferKind::kResponse;
  static constexpr std::uint16_t kDataTypeId = 1;
  static constexpr std::uint64_t kSignature = 0xEE468A8121C46A9Eull;
  static constexpr std::size_t kMaxNameLength = 80;
  static constexpr std::size_t kMaxPayloadBytes =
      7 + 15 + (2 + 16 + 1 + HardwareVersion::kMaxCertificateBytes) + kMaxNameLength;  // 376

  NodeStatus status;
  SoftwareVersion software_version;
  HardwareVersion hardware_version;
  std::array<char, kMaxNameLength> name{};  // ASCII, not NUL terminated
  std::uint8_t name_length = 0;

  // Sets `name` (longer names are cut at 80 characters).
  void set_name(std::string_view text) {
    name_length = static_cast<std::uint8_t>(std::min(text.size(), kMaxNameLength));
    std::copy_n(text.data(), name_length, name.begin());
  }
  std::string_view name_view() const { return {name.data(), std::min<std::size_t>(name_length, kMaxNameLength)}; }
};

// Largest payload of any type above: the receiver's and the transmitter's buffer size.
inline constexpr std::size_t kMaxPayloadBytes = GetNodeInfoResponse::kMaxPayloadBytes;

Payload<RawCommand::kMaxPayloadBytes> encode(const RawCommand& msg);
Payload<RPMCommand::kMaxPayloadBytes> encode(const RPMCommand& msg);
Payload<EscStatus::kMaxPayloadBytes> encode(const EscStatus& msg);
Payload<EscStatusExtended::kMaxPayloadBytes> encode(const EscStatusExtended& msg);
Payload<NodeStatus::kMaxPayloadBytes> encode(const NodeStatus& msg);
Payload<GlobalTimeSync::kMaxPayloadBytes> encode(const GlobalTimeSync& msg);
Payload<1> encode(const GetNodeInfoRequest& msg);  // size 0
Payload<GetNodeInfoResponse::kMaxPayloadBytes> encode(const GetNodeInfoResponse& msg);

bool decode(std::span<const std::uint8_t> payload, RawCommand& out);
bool decode(std::span<const std::uint8_t> payload, RPMCommand& out);
bool decode(std::span<const std::uint8_t> payload, EscStatus& out);
bool decode(std::span<const std::uint8_t> payload, EscStatusExtended& out);
bool decode(std::span<const std::uint8_t> payload, NodeStatus& out);
bool decode(std::span<const std::uint8_t> payload, GlobalTimeSync& out);
bool decode(std::span<const std::uint8_t> payload, GetNodeInfoRequest& out);
bool decode(std::span<const std::uint8_t> payload, GetNodeInfoResponse& out);

}  // namespace hil::can

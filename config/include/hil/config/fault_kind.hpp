// The drill fault kinds (docs/drills.md), stated once: each kind's name in files, class, who
// carries it out, whether it needs the CAN bus, its YAML fields, and for a rotor fault what it
// does to the motor and the failure flag that reports it. Everything else (the YAML reader,
// the SIL plant, the virtual ESC, the bridge, the runner, the reports, the in-process lane)
// asks this table. Adding a rotor fault kind: the enum and its row here, and its
// core::MotorFaultKind with MotorModel::apply (core/motor.hpp, core/src/motor.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "hil/core/failsafe.hpp"
#include "hil/core/motor.hpp"

namespace hil::config {

enum class FaultKind {
  kRotorFail,      // motor stops, thrust decays with t_1/2 = 0.1 s, failure flag raised
  kRotorDegrade,   // thrust efficiency to `value` (0-1)
  kRotorStuck,     // speed frozen
  kRotorRestore,   // healthy again
  kSensorDropout,  // no new measurement for `duration_s`
  kSensorDelay,    // extra delay `value` s for `duration_s`
  kSensorNoise,    // noise scaled by `value` for `duration_s`
  kCanLoss,        // the bridge loses each frame with probability `value` for `duration_s`
  kCanLatency,     // command frames reach the bus `value` s late for `duration_s`
  kCanCorrupt,     // frames corrupted (transfer CRC / tail) with probability `value`
  kEscRestart,     // the CAN bridge sends uavcan.protocol.RestartNode to the ESCs of `rotors`
  kCanBabble,      // a foreign node floods the bus for `duration_s`
  kProcessKill,    // SIGKILL `node`; restarted after `duration_s` (0: never)
  kProcessFreeze,  // SIGSTOP `node`, SIGCONT after `duration_s`
};

enum class FaultClass { kRotor, kSensor, kCanLink, kEscService, kBus, kProcess };

// Who carries a fault out: the rotor's motor model (SIL: the plant's; HIL: the rotor's
// virtual ESC), the plant (sensor), the CAN bridge, or the drill runner (launcher).
enum class FaultActor { kMotor, kPlant, kBridge, kRunner };

struct FaultKindInfo {
  FaultKind kind;
  const char* name;  // as written in drill files
  FaultClass cls;
  FaultActor by;
  bool needs_can_bus;        // carried out on the DroneCAN bus or by its nodes: refused in SIL
  const char* value_key;     // YAML key of Fault::value; nullptr: none
  const char* duration_key;  // YAML key of Fault::duration_s; nullptr: none
  bool rotors;               // takes `rotors: [..]`
  bool node;                 // takes `node: NAME`
  std::optional<core::MotorFaultKind> motor;  // rotor faults: what the motor model does
  std::uint32_t raises_flag;                  // rotor faults: the ESC failure flag reporting it (0: clears them)
};

namespace flag = core::esc_flags;
inline constexpr FaultKindInfo kFaultKinds[] = {
    {FaultKind::kRotorFail, "rotor_fail", FaultClass::kRotor, FaultActor::kMotor, false, nullptr, nullptr, true, false,
     core::MotorFaultKind::kFail, flag::kMotorFailed},
    {FaultKind::kRotorDegrade, "rotor_degrade", FaultClass::kRotor, FaultActor::kMotor, false, "thrust_fraction", nullptr, true, false,
     core::MotorFaultKind::kDegrade, flag::kDegraded},
    {FaultKind::kRotorStuck, "rotor_stuck", FaultClass::kRotor, FaultActor::kMotor, false, nullptr, nullptr, true, false,
     core::MotorFaultKind::kStuck, flag::kStuck},
    {FaultKind::kRotorRestore, "rotor_restore", FaultClass::kRotor, FaultActor::kMotor, false, nullptr, nullptr, true, false,
     core::MotorFaultKind::kRestore, 0},
    {FaultKind::kSensorDropout, "sensor_dropout", FaultClass::kSensor, FaultActor::kPlant, false, nullptr, "for_s", false, false,
     std::nullopt, 0},
    {FaultKind::kSensorDelay, "sensor_delay", FaultClass::kSensor, FaultActor::kPlant, false, "delay_s", "for_s", false, false,
     std::nullopt, 0},
    {FaultKind::kSensorNoise, "sensor_noise", FaultClass::kSensor, FaultActor::kPlant, false, "scale", "for_s", false, false,
     std::nullopt, 0},
    {FaultKind::kCanLoss, "can_loss", FaultClass::kCanLink, FaultActor::kBridge, true, "rate", "for_s", false, false, std::nullopt, 0},
    {FaultKind::kCanLatency, "can_latency", FaultClass::kCanLink, FaultActor::kBridge, true, "delay_s", "for_s", false, false,
     std::nullopt, 0},
    {FaultKind::kCanCorrupt, "can_corrupt", FaultClass::kCanLink, FaultActor::kBridge, true, "rate", "for_s", false, false,
     std::nullopt, 0},
    {FaultKind::kEscRestart, "esc_restart", FaultClass::kEscService, FaultActor::kBridge, true, nullptr, nullptr, true, false,
     std::nullopt, 0},
    {FaultKind::kCanBabble, "can_babble", FaultClass::kBus, FaultActor::kRunner, true, nullptr, "for_s", false, false, std::nullopt, 0},
    {FaultKind::kProcessKill, "process_kill", FaultClass::kProcess, FaultActor::kRunner, false, nullptr, "restart_after_s", false, true,
     std::nullopt, 0},
    {FaultKind::kProcessFreeze, "process_freeze", FaultClass::kProcess, FaultActor::kRunner, false, nullptr, "for_s", false, true,
     std::nullopt, 0},
};

// The table is indexed by kind: a row out of order (or missing) does not compile.
constexpr bool fault_table_in_order() {
  for (std::size_t i = 0; i < std::size(kFaultKinds); ++i) {
    if (static_cast<std::size_t>(kFaultKinds[i].kind) != i) return false;
  }
  return static_cast<std::size_t>(FaultKind::kProcessFreeze) + 1 == std::size(kFaultKinds);
}
static_assert(fault_table_in_order(), "kFaultKinds: one row per FaultKind, in enum order");

constexpr const FaultKindInfo& fault_info(FaultKind k) { return kFaultKinds[static_cast<std::size_t>(k)]; }

// The rotor fault a change of a motor's failure flags reports (the plant's `fault` events in
// HIL, where the ESC carries the fault out): the kind whose flag was raised, else (flags
// cleared) restore.
inline FaultKind rotor_fault_of_flags(std::uint32_t was, std::uint32_t now) {
  for (const FaultKindInfo& k : kFaultKinds) {
    if (k.cls == FaultClass::kRotor && (now & ~was & k.raises_flag) != 0) return k.kind;
  }
  return FaultKind::kRotorRestore;
}

}  // namespace hil::config

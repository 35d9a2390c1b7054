// One run of the closed loop, as data: written by `hil fly` into the run directory
// (config.yaml) and read by every node, so that a run is fully described by its files.
#pragma once

#include <algorithm>

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hil/config/fault_kind.hpp"
#include "hil/core/failsafe.hpp"

namespace hil::config {

enum class TimeMode { kLockstep, kRealtime };
enum class Wiring { kSil, kHil };

const char* to_string(FaultKind k);  // as written in drill files: "rotor_fail", ...

struct Fault {
  double t_s = 0.0;  // simulation time
  FaultKind kind = FaultKind::kRotorFail;
  std::vector<int> rotors;  // 0-based (files are 1-based)
  std::string node;         // process faults: controller, can_bridge, ground_station, escN (1-based)
  double value = 0.0;
  double duration_s = 0.0;  // 0: until the end of the run (process kill: no restart)
  const FaultKindInfo& info() const { return fault_info(kind); }
  bool is_rotor() const { return info().cls == FaultClass::kRotor; }
  bool is_sensor() const { return info().cls == FaultClass::kSensor; }
  bool is_bridge() const { return info().cls == FaultClass::kCanLink; }  // link rates
  // Carried out on the DroneCAN bus or by its nodes: refused in SIL.
  bool needs_can_bus() const { return info().needs_can_bus || node == "can_bridge" || node.rfind("esc", 0) == 0; }
  // A rotor fault: what it does to the motor model (SIL plant, virtual ESC).
  std::optional<core::MotorFault> motor_fault() const {
    if (!info().motor) return std::nullopt;
    return core::MotorFault{*info().motor, value};
  }
  // Active at t (faults with a duration), or started by t (others).
  bool active_at(double t) const { return t >= t_s && (duration_s <= 0.0 || t < t_s + duration_s); }
};

struct RunConfig {
  std::string airframe_path;
  std::string manoeuvre = "custom";
  std::string run_dir;
  std::uint32_t domain_id = 0;
  TimeMode time_mode = TimeMode::kLockstep;
  // Real time where the platform is known not to hold it (the vcan sandbox): run anyway,
  // and say so in the summary (--realtime-anyway).
  bool realtime_override = false;
  Wiring wiring = Wiring::kSil;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  double control_rate_hz = 500.0;   // seed 000 Sec. VII: 500 Hz control
  double physics_rate_hz = 2000.0;  // >= 1 kHz
  double ground_z_m = -1.0;

  // Initial state of the vehicle.
  Eigen::Vector3d p0_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v0_W_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q0_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega0_B_radps = Eigen::Vector3d::Zero();
  bool start_at_hover_speed = true;  // rotors spinning at the hover input at t = 0

  // Constant reference (thesis Sec. 5.2).
  Eigen::Vector3d p_ref_W_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ref_WR = Eigen::Quaterniond::Identity();

  // Sensor model of seed 000 Sec. VII.
  double sensor_rate_hz = 100.0;
  double sensor_delay_s = 0.012;
  double sensor_noise_scale = 1.0;
  // Motor model: setpoint quantisation bits (0 = off) and speed noise on/off.
  int motor_quantization_bits = 10;
  bool motor_noise = true;

  // HIL wiring (docs/dronecan.md): the bus, node ids, command type, telemetry rate.
  std::string can_iface = "vcan0";
  int bridge_node_id = 10;
  int esc_node_id_base = 20;  // ESC i is node base + i
  bool raw_command = false;   // esc.RawCommand instead of esc.RPMCommand
  double esc_status_rate_hz = 100.0;
  // The nodes whose esc.RPMCommand / RawCommand the virtual ESCs obey; empty: any node (as an
  // AP_Periph ESC). Commands from others are counted in each ESC's stats, never obeyed.
  std::vector<int> esc_command_sources;
  // HIL rotors flown on what their ESC reports (esc.Status rpm, docs/dronecan.md "ESCs not
  // wired to the plant") instead of the motor wiring: a virtual ESC started unwired, standing
  // for a real ESC on a bench or another stack's. 0-based (files are 1-based).
  std::vector<int> unwired_rotors;
  // Rotors whose ESC is not ours: the run starts no virtual ESC for them (the user's own, on
  // the bus); they are unwired too.
  std::vector<int> foreign_escs;
  bool on_telemetry(int rotor) const {
    return std::find(unwired_rotors.begin(), unwired_rotors.end(), rotor) != unwired_rotors.end() ||
           std::find(foreign_escs.begin(), foreign_escs.end(), rotor) != foreign_escs.end();
  }
  bool any_on_telemetry() const { return !unwired_rotors.empty() || !foreign_escs.empty(); }
  // The motor wiring between plant and ESCs (plant/wiring): "" for the abstract Unix socket
  // of the run's domain; "tcp:ADDR:PORT" when the ESCs run in the vcan sandbox's CAN segment.
  std::string motor_wiring;
  // DDS Security (docs/security.md): every participant of the run authenticates, is allowed
  // only its own topics and encrypts, with the files of this directory (`hil security
  // init`); absolute. Empty: no DDS Security.
  std::string security_dir;
  // Nodes started by hand with `hil node` (on this host or another; docs/multi-host.md), not
  // by the launcher, which starts the others and waits for these: controller, can_bridge,
  // ground_station (the plant, whose clock the launcher follows, stays with it).
  std::vector<std::string> remote_nodes;
  // A controller of the user's own (docs/controller.md): the command the launcher starts as
  // the controller node instead of hil-controller (its program an absolute path), and the
  // version the user gave. Empty: ours.
  std::string controller_command;
  std::string controller_version;

  // Fault drill: the schedule, and the failsafe policy (the airframe's, unless the drill overrides).
  std::string drill;  // drill name; empty for `hil fly`
  std::vector<Fault> faults;
  std::optional<core::StopOpposite> stop_opposite;  // none: the airframe file's
  bool hold_position_on_failure = false;
  std::optional<core::AllocationMethod> failsafe_allocation;  // none: the airframe file's (issue 13)

  double peer_timeout_s = 2.0;   // a peer silent this long is reported and the node exits
  double ready_timeout_s = 30.0;  // every node ready (matched, peers found) within this, or exit 3
  // DDS participant announcement period. A participant that starts while the others are
  // busy (a restarted node on a loaded machine) can miss part of the endpoint exchange; the
  // next announcement repairs it (Fast DDS's default is 3 s). 250 ms brings a controller
  // killed for 200 ms back inside the fall the vehicle recovers from.
  double discovery_announcement_s = 0.25;
  bool ground_station = true;   // the plant waits for the recorder before it starts
  // The ground station records `hil replay` (docs/replay.md), not a live run: the run's
  // topics (of `wiring`) each come from the play alone.
  bool replay = false;
};

// A fault as the plant's events, the reports and the live view name it: "rotor_fail rotor 1",
// "rotor_stuck rotor 1,4", "process_kill controller for 2 s" (a restart after 2 s).
std::string fault_text(const Fault& f);

// What a run cannot do with foreign ESCs: lockstep (they keep their own clock), a drill fault
// on one (it is not ours: no rotor or process fault), e.g. "rotor_fail on rotor 1: its ESC is
// foreign (foreign_escs): the run cannot carry the fault out"; "" when nothing.
std::string foreign_esc_conflict(const RunConfig& rc);

// The failsafe settings of a run: the airframe file's, overridden by the drill's.
inline core::FailsafeConfig failsafe_for(core::FailsafeConfig airframe, const RunConfig& rc) {
  airframe.stop_opposite = rc.stop_opposite.value_or(airframe.stop_opposite);
  airframe.hold_position_on_failure = airframe.hold_position_on_failure || rc.hold_position_on_failure;
  airframe.allocation = rc.failsafe_allocation.value_or(airframe.allocation);
  return airframe;
}

const char* to_string(TimeMode m);
const char* to_string(Wiring w);

// Throws ConfigError naming the file, line and field.
RunConfig load_run_config(const std::string& path);
void save_run_config(const RunConfig& c, const std::string& path);

}  // namespace hil::config

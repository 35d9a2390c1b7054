// One virtual DroneCAN ESC (docs/dronecan.md): a speed-controlled BLDC motor and propeller
// (the shared core::MotorModel) behind the ESC's CAN protocol. Pure logic: frames in,
// frames out, no sockets, so it is tested without a bus; the hil-virtual-esc process wraps
// it with SocketCAN. on_frame(), advance_to() and the frame queue neither allocate nor throw.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <random>
#include <span>
#include <string_view>

#include "hil/can/priorities.hpp"
#include "hil/can/receiver.hpp"
#include "hil/can/transmit.hpp"
#include "hil/core/bldc.hpp"
#include "hil/core/failsafe.hpp"
#include "hil/core/motor.hpp"

namespace hil::can {

// StatusExtended.status_flags bits (docs/dronecan.md), shared with the SIL plant.
namespace esc_flags = core::esc_flags;

struct VirtualEscConfig {
  std::uint8_t node_id = 20;
  std::uint8_t esc_index = 0;  // rotor index: element of the command arrays
  // Lockstep: a GlobalTimeSync carries the simulation time to advance to (the product's
  // convention). Real time: it is a real time-sync master's message and the ESC runs on its
  // monotonic clock (advance_to), whatever the sync says.
  bool lockstep = true;
  std::uint8_t status_priority = priority::kEscStatus;        // esc.Status, StatusExtended
  std::uint8_t node_status_priority = priority::kNodeStatus;  // GetNodeInfo: the request's
  double status_rate_hz = 100.0;                              // esc.Status
  double status_extended_rate_hz = 10.0;
  double node_status_rate_hz = 1.0;
  std::uint64_t command_timeout_us = static_cast<std::uint64_t>(core::kEscCommandTimeout_s * 1e6);  // outputs to zero
  double physics_rate_hz = 2000.0;                                                                  // motor model substeps
  core::BldcParams bldc;
  // Nodes whose esc.RPMCommand / RawCommand the ESC obeys; none set: any node (as an AP_Periph
  // ESC). Commands from others are counted (commands_rejected()), never obeyed.
  std::bitset<128> command_sources;
  // GetNodeInfo: hardware_version.unique_id (all zeros means "undefined": never send that)
  // and the software version of the program.
  std::array<std::uint8_t, 16> unique_id{};
  std::uint8_t software_major = 0, software_minor = 0;
};

// The ESC's settings served over uavcan.protocol.param.GetSet, by index (this order, stable)
// and by name; docs/dronecan.md "Parameters". Rates are float32 (real_value), the rest int64.
enum class EscParam : std::uint8_t { kEscIndex, kNodeId, kCommandTimeoutMs, kStatusRateHz, kStatusExtendedRateHz };
struct EscParamSpec {
  std::string_view name;
  bool integer;
  double min, max;
};
inline constexpr std::array<EscParamSpec, 5> kEscParams{{
    {"esc_index", true, 0, 19},             // element of the command arrays
    {"node_id", true, 1, 125},              // DroneCAN node id
    {"command_timeout_ms", true, 10, 10000},  // outputs to zero after this long without a command
    {"status_rate_hz", false, 1, 500},      // esc.Status
    {"status_extended_rate_hz", false, 1, 100},  // esc.StatusExtended
}};
using EscParamValues = std::array<double, kEscParams.size()>;

// After a RestartNode the ESC initialises for this long (NodeStatus mode INITIALIZATION, motor
// stopped, commands ignored), then is OPERATIONAL. Its Status keeps its grid meanwhile, so a
// lockstep bridge is never left waiting.
inline constexpr std::uint64_t kRestartInitialization_us = 500'000;

// A drill's fault of this ESC's motor, carried out when the motor's time reaches t_us: before
// the motor steps on from there and before the telemetry of that time (as the SIL plant
// applies it at the start of the tick, before it reports), so a fault on the Status grid is
// on the bus at once.
struct ScheduledMotorFault {
  std::uint64_t t_us = 0;
  core::MotorFault fault;
};

class VirtualEsc {
 public:
  VirtualEsc(const core::Rotor& rotor, const core::MotorConfig& motor, const VirtualEscConfig& config, std::uint64_t seed);

  // A frame from the bus at (simulation or monotonic) time now_us: commands, time sync,
  // GetNodeInfo requests. Lockstep: a GlobalTimeSync advances the motor to its time.
  void on_frame(const Frame& frame, std::uint64_t now_us);
  // Advances the motor model to t_us and queues the messages that are due by then.
  void advance_to(std::uint64_t t_us);
  // Restarted on a running bus (lockstep): the first GlobalTimeSync sets the clock instead of
  // advancing to it (there is no motor history to integrate), and starts the command timeout.
  void join_at_first_sync() { join_at_first_sync_ = true; }

  std::span<const Frame> outgoing() const { return {out_.data(), out_count_}; }
  // The motor wiring (plant/wiring): the propeller's effective speed at the end of each
  // physics substep since the last clear, oldest first (core::MotorModel::effective_speed_radps).
  std::span<const double> motor_substeps() const { return {substeps_.data(), substep_count_}; }
  void clear_motor_substeps() { substep_count_ = 0; }
  std::uint64_t motor_substeps_lost() const { return substeps_lost_; }
  void clear_outgoing() { out_count_ = 0; }

  // Fault injection (drills): in time order, at most 16 (more are refused: false).
  bool schedule(const ScheduledMotorFault& fault);
  std::size_t faults_applied() const { return next_fault_; }
  const ScheduledMotorFault& fault(std::size_t i) const { return faults_[i]; }
  // The motor itself (tests; drills use schedule()).
  core::MotorModel& motor() { return motor_; }
  const core::MotorModel& motor() const { return motor_; }
  std::uint32_t status_flags() const;
  const RxCounters& rx_counters() const { return rx_.counters(); }
  std::uint64_t time_us() const { return t_us_; }
  std::uint64_t next_status_us() const { return next_status_us_; }  // the next Status grid point
  std::uint64_t last_sync_us() const { return last_sync_us_; }
  std::uint32_t invalid_commands() const { return invalid_commands_; }
  // esc.Status.error_count: this ESC's own errors since it started (DSDL: "resets when the
  // motor restarts"): reception errors (RxCounters::errors(); the tail of a transfer that
  // began before the ESC first heard one is no error), transfers abandoned incomplete,
  // payloads that do not decode, invalid commands, frames its transmit queue dropped. Frames
  // for other nodes and types it ignores are not errors.
  std::uint32_t error_count() const;
  std::uint64_t time_syncs_ignored() const { return syncs_ignored_; }  // real time
  std::uint32_t dropped_tx_frames() const { return dropped_tx_; }
  std::uint64_t status_sent() const { return status_sent_; }
  std::uint64_t status_skipped() const { return status_skipped_; }  // grid points passed between two steps
  std::uint64_t commands_rejected() const { return commands_rejected_; }  // not from command_sources
  std::uint8_t last_rejected_source() const { return last_rejected_source_; }
  std::uint64_t commands_while_initializing() const { return commands_while_initializing_; }  // after a restart

  // Parameters: what they are now, their defaults (the configuration the ESC started with)
  // and what is saved (param.ExecuteOpcode SAVE; ERASE saves the defaults). A RestartNode
  // loads the saved values; the storage lives as long as the ESC's process.
  const EscParamValues& params() const { return params_; }
  const EscParamValues& saved_params() const { return saved_; }
  std::uint8_t node_id() const { return cfg_.node_id; }
  // Every GetSet that changed a value, ExecuteOpcode and RestartNode (the node logs them).
  struct ServiceEvent {
    enum class Kind : std::uint8_t { kParamSet, kParamRejected, kSave, kErase, kRestart, kRestartRejected };
    Kind kind = Kind::kParamSet;
    std::uint8_t param = 0;  // kParamSet, kParamRejected
    double value = 0.0;      // the value set, or asked for (rejected)
    std::uint8_t source_node_id = 0;
    std::uint64_t t_us = 0;
  };
  std::uint64_t service_events() const { return service_events_; }  // since start
  const ServiceEvent& last_service_event() const { return last_event_; }
  std::uint64_t restarts() const { return restarts_; }
  bool initializing() const { return t_us_ < operational_at_us_; }

 private:
  void queue(std::span<const Frame> frames);
  template <typename T>
  void send(const T& msg, std::uint8_t& transfer_id, std::uint8_t destination = 0, std::uint8_t response_tid = 0,
            std::uint8_t response_priority = 0);
  void handle(const Transfer& t);
  bool handle_command(const Transfer& t);
  void handle_time_sync(const Transfer& t);
  void handle_get_set(const Transfer& t);
  void handle_execute_opcode(const Transfer& t);
  void handle_restart(const Transfer& t);
  void answer_node_info(const Transfer& t);
  void apply_params(const EscParamValues& values);
  void note(ServiceEvent::Kind kind, const Transfer& t, std::size_t param = 0, double value = 0.0);
  void restart();
  void apply_due_faults();
  void send_telemetry();

  core::MotorModel motor_;
  VirtualEscConfig cfg_;
  std::mt19937_64 rng_;
  Receiver rx_;
  Transfer transfer_;
  std::uint64_t t_us_ = 0;
  std::uint64_t last_command_us_ = 0;
  bool have_command_ = false;
  bool join_at_first_sync_ = false;
  bool timed_out_ = false;
  bool speed_limited_ = false;
  std::uint64_t last_sync_us_ = 0;
  std::uint64_t next_status_us_ = 0, next_status_ext_us_ = 0, next_node_status_us_ = 0;
  double last_speed_radps_ = 0.0;
  double speed_rate_radps2_ = 0.0;
  double speed_integral_rad_ = 0.0;  // since the last Status: its rpm is the mean over the period
  double speed_integral_s_ = 0.0;
  bool heard_transfer_ = false;  // a first transfer completed
  std::uint64_t rx_errors_ = 0;  // reception errors (see error_count())
  std::uint32_t malformed_ = 0;  // transfers whose payload did not decode
  std::uint64_t syncs_ignored_ = 0;
  std::uint32_t invalid_commands_ = 0;
  std::uint32_t dropped_tx_ = 0;
  std::uint64_t errors_since_start() const;
  std::uint64_t errors_at_restart_ = 0;
  std::uint64_t commands_rejected_ = 0, commands_while_initializing_ = 0;
  std::uint64_t status_sent_ = 0, status_skipped_ = 0;
  bool announce_operational_ = false;
  std::uint8_t last_rejected_source_ = 0;
  EscParamValues params_{}, defaults_{}, saved_{};
  std::uint64_t service_events_ = 0, restarts_ = 0;
  ServiceEvent last_event_;
  std::uint64_t uptime_from_us_ = 0;     // a restart starts the uptime again
  std::uint64_t operational_at_us_ = 0;  // end of the initialisation after a restart
  std::uint32_t last_flags_sent_ = 0;
  std::uint8_t tid_status_ = 0, tid_status_ext_ = 0, tid_node_status_ = 0;
  std::array<ScheduledMotorFault, 16> faults_{};
  std::size_t fault_count_ = 0, next_fault_ = 0;
  std::array<double, 16> substeps_{};
  std::size_t substep_count_ = 0;
  std::uint64_t substeps_lost_ = 0;
  std::array<Frame, 64> out_{};
  std::size_t out_count_ = 0;
};

}  // namespace hil::can

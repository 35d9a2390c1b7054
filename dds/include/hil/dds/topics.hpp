// The topics of a run and why each is delivered the way it is.
//
// Their types, delivery and who publishes and takes each in which mode: node/ (topics.hpp,
// wiring.cpp). All but the node state use Delivery::kEverySample (reliable, keep-all, bounded, 1 s liveliness):
//  - the lockstep loop needs every measurement and every command, in order;
//  - the ground station must record every sample for the run log and replay;
//  - liveliness (AUTOMATIC, 1 s lease) lets a reader notice a killed writer, while the
//    nodes' own bounded waits (RunConfig::peer_timeout_s) decide what to do about it.
#pragma once

namespace hil::dds::topics {

inline constexpr const char* kVehicleState = "hil/vehicle_state";          // plant: ground truth
inline constexpr const char* kStateMeasurement = "hil/state_measurement";  // plant -> controller
inline constexpr const char* kRotorCommand = "hil/rotor_command";          // controller -> plant / bridge
inline constexpr const char* kEscTelemetry = "hil/esc_telemetry";          // plant (SIL) / bridge (HIL)
inline constexpr const char* kControllerStatus = "hil/controller_status";  // controller
inline constexpr const char* kRunEvent = "hil/run_event";                  // every node
inline constexpr const char* kCanFrames = "hil/can_frames";                // bridge (HIL): raw bus traffic
inline constexpr const char* kNodeState = "hil/node_state";                // every node: its lifecycle state
inline constexpr const char* kClock = "hil/clock";                          // hil replay: the replay's simulated time

}  // namespace hil::dds::topics

// What the bridge's socket sees on the bus, its own frames included (their echo, in bus
// order): the load of the whole bus and of the vehicle's own traffic (docs/dronecan.md
// "Bus load"). Pure logic, no sockets.
//
// Vehicle traffic: the frames this bridge sent (their echo: `own`), and the frames of the
// configured ESC nodes of the types an ESC of this product sends (esc.Status,
// esc.StatusExtended, NodeStatus, GetNodeInfo responses to the bridge). Everything else is
// foreign: other nodes, a babbling node, a frame with an ESC's source id but of another type.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hil/can/bus_load.hpp"
#include "hil/can/frame.hpp"

namespace hil::can {

// The traffic of a node on the bus that is not the vehicle's (a second master, the DroneCAN
// GUI tool, a pydronecan script, a babbling node): what it sent, and what the ESCs answered it.
struct OtherNode {
  std::uint64_t frames = 0;          // sent by it
  std::uint64_t command_frames = 0;  // of them esc.RPMCommand / RawCommand
  std::uint64_t request_frames = 0;  // of them service requests (GetNodeInfo, param.GetSet, ...)
  std::uint64_t answer_frames = 0;   // service responses of the vehicle's ESCs to it
};

class BusMonitor {
 public:
  BusMonitor(std::uint8_t bridge_node_id, std::vector<std::uint8_t> esc_node_ids)
      : bridge_(bridge_node_id), escs_(std::move(esc_node_ids)) {}

  bool is_vehicle_frame(const Frame& frame, bool own) const;
  // One frame seen on the bus; `own`: this bridge's socket sent it.
  void on_frame(const Frame& frame, bool own) {
    bus_.add(frame);
    if (is_vehicle_frame(frame, own)) {
      vehicle_.add(frame);
    } else {
      ++foreign_;
      count_other(frame);
    }
  }
  // A standard (11-bit) frame: never DroneCAN, counted on the bus at the extended-frame cost.
  void on_standard_frame(std::size_t data_bytes) {
    bus_.add_frame(data_bytes);
    ++foreign_;
  }

  const BusLoadMeter& bus() const { return bus_; }           // every frame
  const BusLoadMeter& vehicle() const { return vehicle_; }   // the vehicle's own traffic
  std::uint64_t foreign_frames() const { return foreign_; }  // every frame that is not the vehicle's
  // By node id: the nodes other than the bridge and its ESCs, and the bridge's own id used by
  // another sender (frames that are not its echo).
  const std::array<OtherNode, 128>& other_nodes() const { return others_; }
  // The vehicle meter starts again (lockstep: at the first tick, so that it covers exactly
  // the simulated time it is divided by); the bus meter and the foreign count go on.
  void reset_vehicle() { vehicle_.reset(); }

 private:
  std::uint8_t bridge_;
  std::vector<std::uint8_t> escs_;
  void count_other(const Frame& frame);

  BusLoadMeter bus_, vehicle_;
  std::uint64_t foreign_ = 0;
  std::array<OtherNode, 128> others_{};
};

}  // namespace hil::can

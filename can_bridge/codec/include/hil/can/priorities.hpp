// The transfer priorities this product sends with (docs/dronecan.md "Priorities"), as the
// common DroneCAN stacks do: commands high, telemetry lower, node status lowest. 0 is the
// highest of the 32 levels; on a real bus a lower number wins arbitration.
//   ArduPilot AP_DroneCAN: esc.RawCommand CANARD_TRANSFER_PRIORITY_HIGH - 1 (7), NodeStatus
//     CANARD_TRANSFER_PRIORITY_LOWEST (31); AP_Periph ESCs: esc.Status and StatusExtended
//     CANARD_TRANSFER_PRIORITY_LOW (24), service responses at the request's priority.
//   libuavcan: GlobalTimeSyncMaster TransferPriority::OneLowerThanHighest (1),
//     NodeInfoRetriever (GetNodeInfo requests) TransferPriority::OneHigherThanLowest (30).
#pragma once

#include <cstdint>

#include "hil/can/frame.hpp"

namespace hil::can::priority {

inline constexpr std::uint8_t kEscCommand = kPriorityHigh - 1;  // 7: RPMCommand / RawCommand
// Lockstep's per-tick GlobalTimeSync follows the command of its tick: one level below it, so
// that arbitration could never deliver it first.
inline constexpr std::uint8_t kLockstepTimeSync = kEscCommand + 1;     // 8
inline constexpr std::uint8_t kTimeSync = kPriorityHighest + 1;        // 1: real-time GlobalTimeSync
inline constexpr std::uint8_t kEscStatus = kPriorityLow;               // 24: esc.Status, esc.StatusExtended
inline constexpr std::uint8_t kNodeInfoRequest = kPriorityLowest - 1;  // 30: GetNodeInfo requests
inline constexpr std::uint8_t kRestartRequest = kNodeInfoRequest;      // 30: RestartNode (a drill's esc_restart)
inline constexpr std::uint8_t kNodeStatus = kPriorityLowest;           // 31: NodeStatus

static_assert(kTimeSync < kEscCommand && kEscCommand < kLockstepTimeSync && kLockstepTimeSync < kEscStatus &&
              kEscStatus < kNodeInfoRequest && kNodeInfoRequest < kNodeStatus);

}  // namespace hil::can::priority

#include "hil/can/bus_monitor.hpp"
#include "hil/can/dsdl_types.hpp"
#include "hil/can/frame_recorder.hpp"

#include <algorithm>

namespace hil::can {

bool BusMonitor::is_vehicle_frame(const Frame& frame, bool own) const {
  if (own) return true;
  const CanIdFields id = parse_can_id(frame.id);
  if (std::find(escs_.begin(), escs_.end(), id.source_node_id) == escs_.end()) return false;
  switch (id.kind) {
    case TransferKind::kMessage:
      return id.data_type_id == EscStatus::kDataTypeId || id.data_type_id == EscStatusExtended::kDataTypeId ||
             id.data_type_id == NodeStatus::kDataTypeId;
    case TransferKind::kResponse:  // to the bridge's GetNodeInfo and RestartNode (a drill's esc_restart)
      return (id.data_type_id == GetNodeInfoResponse::kDataTypeId || id.data_type_id == RestartNodeResponse::kDataTypeId) &&
             id.destination_node_id == bridge_;
    case TransferKind::kRequest: return false;
  }
  return false;
}

void BusMonitor::count_other(const Frame& frame) {
  const CanIdFields id = parse_can_id(frame.id);
  const bool from_esc = std::find(escs_.begin(), escs_.end(), id.source_node_id) != escs_.end();
  if (from_esc) {  // an ESC answering another node (its other frames are counted as foreign only)
    if (id.kind == TransferKind::kResponse) ++others_[id.destination_node_id & 0x7F].answer_frames;
    return;
  }
  OtherNode& n = others_[id.source_node_id & 0x7F];
  ++n.frames;
  if (id.kind == TransferKind::kRequest) ++n.request_frames;
  if (id.kind == TransferKind::kMessage &&
      (id.data_type_id == RPMCommand::kDataTypeId || id.data_type_id == RawCommand::kDataTypeId)) {
    ++n.command_frames;
  }
}

void FrameRecorder::record(const Frame& frame) {
  // The queue is full and this frame would complete a batch that has nowhere to go.
  if (full_.size() >= max_queued_ && current_.size() == kBatchFrames - 1) {
    ++dropped_;
    return;
  }
  if (current_.capacity() < kBatchFrames) current_.reserve(kBatchFrames);
  current_.push_back(frame);
  if (frame.timestamp_us < last_us_) {
    ++raised_;
    current_.back().timestamp_us = last_us_;
  }
  last_us_ = current_.back().timestamp_us;
  ++recorded_;
  if (current_.size() == kBatchFrames) {
    full_.push_back(std::move(current_));
    current_ = {};
  }
}

bool FrameRecorder::pop_full(std::vector<Frame>& out) {
  if (full_.empty()) return false;
  out = std::move(full_.front());
  full_.pop_front();
  return true;
}

void FrameRecorder::pop_current(std::vector<Frame>& out) {
  out = std::move(current_);
  current_ = {};
}

}  // namespace hil::can

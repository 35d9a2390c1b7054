#include "hil/can/bridge.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hil/can/priorities.hpp"
#include "hil/core/failsafe.hpp"

namespace hil::can {

namespace {
using core::kRpmPerRadps;
}

Bridge::Bridge(const BridgeConfig& config) : cfg_(config), rx_(config.node_id), rx_requests_(config.node_id) {
  rx_requests_.add_type<GetNodeInfoRequest>();
  rotors_.resize(cfg_.esc_node_ids.size());
  rx_.add_type<EscStatus>();
  rx_.add_type<EscStatusExtended>();
  rx_.add_type<NodeStatus>();
  rx_.add_type<GetNodeInfoResponse>();
  rx_.add_type<RestartNodeResponse>();
}

int Bridge::rotor_of(std::uint8_t node_id) const {
  for (std::size_t i = 0; i < cfg_.esc_node_ids.size(); ++i) {
    if (cfg_.esc_node_ids[i] == node_id) return static_cast<int>(i);
  }
  return -1;
}

void Bridge::command(std::span<const double> omega_cmd_radps, TxFrames& out) {
  const std::size_t n = std::min<std::size_t>(omega_cmd_radps.size(), RPMCommand::kMaxCommands);
  TxResult r;
  if (cfg_.raw_command) {
    RawCommand c;
    c.count = static_cast<std::uint8_t>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double w = std::isfinite(omega_cmd_radps[i]) ? std::max(0.0, omega_cmd_radps[i]) : 0.0;
      const double w_max = i < cfg_.max_speed_radps.size() ? cfg_.max_speed_radps[i] : 1.0;
      c.cmd[i] = static_cast<std::int16_t>(
          std::clamp(std::lround(w / w_max * RawCommand::kCommandMax), 0l, static_cast<long>(RawCommand::kCommandMax)));
    }
    r = encode_frames(c, make_header<RawCommand>(priority::kEscCommand, cfg_.node_id, tid_command_), out);
  } else {
    RPMCommand c;
    c.count = static_cast<std::uint8_t>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double w = std::isfinite(omega_cmd_radps[i]) ? std::max(0.0, omega_cmd_radps[i]) : 0.0;
      c.rpm[i] = static_cast<std::int32_t>(std::lround(w * kRpmPerRadps));  // encode() saturates to int18
    }
    r = encode_frames(c, make_header<RPMCommand>(priority::kEscCommand, cfg_.node_id, tid_command_), out);
  }
  tid_command_ = static_cast<std::uint8_t>((tid_command_ + 1) & kTransferIdMask);
  if (r != TxResult::kOk) {
    out.count = 0;
    return;
  }
  stats_.tx_frames += out.count;
  stats_.tx_command_frames += out.count;
}

void Bridge::time_sync(std::uint64_t sync_time_us, TxFrames& out) {
  GlobalTimeSync s;
  s.previous_transmission_timestamp_usec = sync_time_us;
  if (encode_frames(s, make_header<GlobalTimeSync>(priority::kLockstepTimeSync, cfg_.node_id, tid_sync_), out) != TxResult::kOk) {
    out.count = 0;
  }
  tid_sync_ = static_cast<std::uint8_t>((tid_sync_ + 1) & kTransferIdMask);
  stats_.tx_frames += out.count;
  stats_.tx_sync_frames += out.count;
}

bool Bridge::real_time_sync_due(std::uint64_t mono_us) const {
  const std::uint64_t period_us =
      std::max<std::uint64_t>(cfg_.time_sync_period_us, 1000ull * GlobalTimeSync::kMinBroadcastingPeriodMs);
  return !sync_sent_ || mono_us >= last_sync_mono_us_ + period_us;
}

void Bridge::real_time_sync(std::uint64_t mono_us, TxFrames& out) {
  const bool long_period = !sync_sent_ || mono_us >= last_sync_mono_us_ + 1000ull * GlobalTimeSync::kMaxBroadcastingPeriodMs;
  GlobalTimeSync s;
  s.previous_transmission_timestamp_usec = long_period ? 0 : prev_sync_bus_us_;
  prev_sync_bus_us_ = 0;  // the echo of this one sets it
  sync_sent_ = true;
  last_sync_mono_us_ = mono_us;
  last_sync_tid_ = tid_sync_;
  if (encode_frames(s, make_header<GlobalTimeSync>(priority::kTimeSync, cfg_.node_id, tid_sync_), out) != TxResult::kOk) {
    out.count = 0;
  }
  tid_sync_ = static_cast<std::uint8_t>((tid_sync_ + 1) & kTransferIdMask);
  stats_.tx_frames += out.count;
  stats_.tx_sync_frames += out.count;
}

void Bridge::on_own_frame(const Frame& frame, std::uint64_t bus_time_us) {
  if (frame.len == 0) return;
  const CanIdFields id = parse_can_id(frame.id);
  const std::uint8_t tail = frame.data[frame.len - 1];
  if (id.kind == TransferKind::kMessage && id.data_type_id == GlobalTimeSync::kDataTypeId && id.source_node_id == cfg_.node_id &&
      tail_start_of_transfer(tail) && tail_end_of_transfer(tail) && tail_transfer_id(tail) == last_sync_tid_ && sync_sent_) {
    prev_sync_bus_us_ = bus_time_us;
  }
}

NodeStatus Bridge::own_status(std::uint32_t uptime_s) const {
  NodeStatus s;
  s.uptime_sec = uptime_s;
  s.mode = mode_;
  std::uint16_t offline = 0;
  for (std::size_t i = 0; i < rotors_.size(); ++i) {
    if (rotors_[i].seen && !rotors_[i].online && i < 16) offline = static_cast<std::uint16_t>(offline | 1u << i);
  }
  s.health = offline != 0 ? NodeStatus::kHealthWarning : NodeStatus::kHealthOk;
  s.vendor_specific_status_code = offline;
  return s;
}

void Bridge::node_status(std::uint64_t now_us, std::uint32_t uptime_s, TxFrames& out) {
  const NodeStatus s = own_status(uptime_s);
  const double rate = cfg_.node_status_rate_hz > 0 ? cfg_.node_status_rate_hz : 1.0;
  next_node_status_us_ = now_us + static_cast<std::uint64_t>(std::llround(1e6 / rate));
  if (encode_frames(s, make_header<NodeStatus>(priority::kNodeStatus, cfg_.node_id, tid_node_status_), out) != TxResult::kOk) {
    out.count = 0;
  }
  tid_node_status_ = static_cast<std::uint8_t>((tid_node_status_ + 1) & kTransferIdMask);
  stats_.tx_frames += out.count;
  stats_.tx_node_status += out.count;
}

void Bridge::restart_node_status() {
  const double rate = cfg_.node_status_rate_hz > 0 ? cfg_.node_status_rate_hz : 1.0;
  next_node_status_us_ = static_cast<std::uint64_t>(std::llround(1e6 / rate));
  // The id a receiver would drop after the last one sent: a repeat (a duplicate within the
  // transfer-id timeout), or the one after the expected next (libcanard and libuavcan take a
  // forward distance of 1 from the expected id for a stray frame). 16 and 20 are never both.
  const std::uint8_t last = static_cast<std::uint8_t>((tid_node_status_ - 1) & kTransferIdMask);
  const auto dropped = [&](std::uint8_t tid) {
    const int ahead = (tid - last) & kTransferIdMask;
    return ahead == 0 || ahead == 2;
  };
  tid_node_status_ = dropped(kRestartedNodeStatusTid) ? kRestartedNodeStatusTid + 4 : kRestartedNodeStatusTid;
}

void Bridge::request_restart(std::size_t rotor, TxFrames& out) {
  out.count = 0;
  if (rotor >= cfg_.esc_node_ids.size()) return;
  const std::uint8_t destination = cfg_.esc_node_ids[rotor];
  std::uint8_t& tid = tid_restart_[destination & 0x7F];
  RestartNodeRequest r;
  r.magic_number = RestartNodeRequest::kMagicNumber;
  if (encode_frames(r, make_header<RestartNodeRequest>(priority::kRestartRequest, cfg_.node_id, tid, destination), out) !=
      TxResult::kOk) {
    out.count = 0;
  }
  tid = static_cast<std::uint8_t>((tid + 1) & kTransferIdMask);
  stats_.tx_frames += out.count;
}

void Bridge::request_node_info(std::size_t rotor, TxFrames& out) {
  out.count = 0;
  if (rotor >= cfg_.esc_node_ids.size()) return;
  const std::uint8_t destination = cfg_.esc_node_ids[rotor];
  std::uint8_t& tid = tid_info_[destination & 0x7F];
  if (encode_frames(
          GetNodeInfoRequest{},
          make_header<GetNodeInfoRequest>(priority::kNodeInfoRequest, cfg_.node_id, tid, destination),
          out) != TxResult::kOk) {
    out.count = 0;
  }
  tid = static_cast<std::uint8_t>((tid + 1) & kTransferIdMask);
  stats_.tx_frames += out.count;
}

void Bridge::on_request(const Frame& frame, std::uint64_t now_us) {
  Transfer t;
  if (rx_requests_.accept(frame, now_us, t) != RxResult::kTransferComplete) return;
  if (pending_count_ == pending_.size()) {
    ++stats_.node_info_not_answered;
    return;
  }
  pending_[pending_count_++] = {t.source_node_id, t.transfer_id, t.priority};
}

void Bridge::answer_node_info(std::uint32_t uptime_s, TxFrames& out) {
  out.count = 0;
  if (pending_count_ == 0) return;
  const PendingRequest r = pending_[0];
  std::copy(pending_.begin() + 1, pending_.begin() + static_cast<std::ptrdiff_t>(pending_count_), pending_.begin());
  --pending_count_;
  GetNodeInfoResponse info;
  info.status = own_status(uptime_s);
  info.software_version.major = cfg_.software_major;
  info.software_version.minor = cfg_.software_minor;
  info.hardware_version.major = 1;
  info.hardware_version.unique_id = cfg_.unique_id;
  info.set_name("org.hil.can_bridge");
  // A response has the request's transfer id and priority (spec 4.2.2, as libcanard answers).
  if (encode_frames(info, make_header<GetNodeInfoResponse>(r.priority, cfg_.node_id, r.transfer_id, r.source_node_id), out) !=
      TxResult::kOk) {
    out.count = 0;
    return;
  }
  ++stats_.node_info_answered;
  stats_.tx_frames += out.count;
}

void Bridge::on_frame(const Frame& frame, std::uint64_t now_us) {
  ++stats_.rx_frames;
  const CanIdFields id = parse_can_id(frame.id);
  if (id.kind == TransferKind::kRequest && id.destination_node_id == cfg_.node_id) {
    if (rotor_of(id.source_node_id) < 0) ++stats_.foreign_frames;
    on_request(frame, now_us);  // from any node, an ESC too
    return;
  }
  const int rotor = rotor_of(id.source_node_id);
  if (rotor < 0) {
    ++stats_.foreign_frames;  // not one of ours: count, never obey
    return;
  }
  if (rx_.accept(frame, now_us, transfer_) != RxResult::kTransferComplete) return;
  RotorLink& link = rotors_[static_cast<std::size_t>(rotor)];
  const auto payload = transfer_.payload_view();
  switch (transfer_.data_type_id) {
    case EscStatus::kDataTypeId: {
      EscStatus s;
      if (!decode(payload, s)) return;
      link.omega_radps = std::max(0, s.rpm) / kRpmPerRadps;
      link.error_count = s.error_count;
      link.voltage_v = s.voltage_v;
      link.current_a = s.current_a;
      link.temperature_k = s.temperature_k;
      link.power_rating_pct = s.power_rating_pct;
      link.last_status_us = now_us;
      link.seen = true;
      link.online = true;
      ++link.status_count;
      ++stats_.rx_status;
      break;
    }
    case EscStatusExtended::kDataTypeId: {
      EscStatusExtended s;
      if (!decode(payload, s)) return;
      link.failure_flags = s.status_flags;
      ++stats_.rx_status_extended;
      break;
    }
    case NodeStatus::kDataTypeId: {
      NodeStatus s;
      if (!decode(payload, s)) return;
      link.health = s.health;
      ++stats_.rx_node_status;
      break;
    }
    case GetNodeInfoResponse::kDataTypeId:
      if (transfer_.kind == TransferKind::kResponse) link.node_info = true;
      break;
    case RestartNodeResponse::kDataTypeId: {
      RestartNodeResponse r;
      if (transfer_.kind == TransferKind::kResponse && decode(payload, r) && r.ok) ++link.restarts_confirmed;
      break;
    }
    default: break;
  }
}

void Bridge::update(std::uint64_t now_us) {
  for (RotorLink& r : rotors_) {
    if (r.seen && now_us > r.last_status_us + cfg_.offline_timeout_us) r.online = false;
  }
}

bool Bridge::every_esc_reported(std::uint64_t n) const {
  return std::all_of(rotors_.begin(), rotors_.end(), [n](const RotorLink& r) { return r.status_count >= n; });
}

}  // namespace hil::can

#include "hil/view/run_feed.hpp"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "CanFramesPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/can/bus_load.hpp"
#include "hil/config/airframe_file.hpp"
#include "hil/dds/topics.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"

namespace hil::view {

namespace {

namespace fs = std::filesystem;

std::optional<nlohmann::json> read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in.is_open()) return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;  // still being written
  return j;
}

// A fault of the schedule in words, for the page's timeline: "rotor_fail rotor 1".
nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

// The newest command, telemetry and status are kept as bytes and decoded only when a frame
// takes them: a lockstep run records hundreds of each per frame.
struct RunFeed::Decoders {
  msg::VehicleStatePubSubType state_type;
  msg::RotorCommandPubSubType command_type;
  msg::EscTelemetryPubSubType telemetry_type;
  msg::ControllerStatusPubSubType status_type;
  msg::CanFrameBatchPubSubType can_type;
  msg::VehicleState state;
  msg::RotorCommand command;
  msg::EscTelemetry telemetry;
  msg::ControllerStatus status;
  msg::CanFrameBatch can;
  std::vector<std::uint8_t> command_bytes, telemetry_bytes, status_bytes;
};

RunFeed::RunFeed(const std::string& run_dir, FeedMode mode)
    : run_dir_(run_dir), mode_(mode), rc_(config::load_run_config(run_dir + "/config.yaml")), dec_(std::make_unique<Decoders>()) {
  const config::AirframeFile af = config::load_airframe_file(rc_.airframe_path);
  nlohmann::json rotors = nlohmann::json::array();
  for (const core::Rotor& r : af.airframe.rotors)
    rotors.push_back({{"p_B_m", vec(r.p_B_m)}, {"axis_B", vec(r.z_B)}, {"ccw", r.spin == core::SpinDirection::kCcw}});
  airframe_json_ = nlohmann::json{{"airframe", af.airframe.name}, {"rotors", rotors}}.dump();
  frame_period_s_ = frame_period_s(rc_.duration_s, kMaxFrames);
  frame_period_ns_ = static_cast<std::int64_t>(std::llround(frame_period_s_ * 1e9));
}

RunFeed::~RunFeed() = default;

void RunFeed::poll() {
  if (ended_) return;
  // Live, the end is checked before the log is read: all written before the summary is read now.
  if (mode_ == FeedMode::kLive) check_end();
  read_log();
  if (mode_ == FeedMode::kRecorded) check_end();  // a recorded run has ended, summary or not
}

void RunFeed::read_log() {
  const std::string path = run_dir_ + "/run.hlog";
  if (!fs::exists(path)) return;
  logs::RunLogReader reader;
  try {
    reader.open(path);
  } catch (const logs::LogError& e) {
    log_error_ = e.what();
    return;
  }
  log_seen_ = true;
  log_error_.clear();
  if (offset_ > 0) reader.seek(offset_);
  logs::Record rec;
  while (reader.next(rec)) {
    if (const auto* d = std::get_if<logs::DataRecord>(&rec.body)) {
      if (d->topic_id < topic_of_.size()) on_data(topic_of_[d->topic_id], *d);
    } else if (const auto* s = std::get_if<logs::SchemaRecord>(&rec.body)) {
      if (s->topic_id >= topic_of_.size()) topic_of_.resize(s->topic_id + 1u);
      topic_of_[s->topic_id] = s->topic_name;
    } else if (const auto* e = std::get_if<logs::EventRecord>(&rec.body)) {
      on_event(*e);
    }
    // An INDEX is not passed: a restarted recorder replaces it with its own records.
    if (rec.type != logs::RecordType::kIndex) offset_ = rec.offset + rec.size_bytes;
  }
  // A live log's last record may be half written: only damage before intact records counts.
  const logs::ReadStats& st = reader.stats();
  damaged_regions_ += st.damaged_region_count - (st.truncated_tail ? 1 : 0);
  if (st.truncated_tail && (mode_ == FeedMode::kRecorded || ended_)) ++damaged_regions_;
}

void RunFeed::on_data(const std::string& topic, const logs::DataRecord& d) {
  Decoders& x = *dec_;
  if (topic == dds::topics::kVehicleState) {
    if (d.source_time_ns < next_frame_ns_ || !logs::deserialize_sample(x.state_type, d.payload, x.state)) return;
    const bool cmd = !x.command_bytes.empty() && logs::deserialize_sample(x.command_type, x.command_bytes, x.command);
    const bool tel = !x.telemetry_bytes.empty() && logs::deserialize_sample(x.telemetry_type, x.telemetry_bytes, x.telemetry);
    const bool sts = !x.status_bytes.empty() && logs::deserialize_sample(x.status_type, x.status_bytes, x.status);
    // Bus time per simulated second over the last kCanWindowFrames frames: the bridge sends
    // its frames in batches, so one frame period alone would swing with where a batch fell.
    double load = NAN;
    if (rc_.wiring == config::Wiring::kHil && frames_.next() > 0) {
      can_window_bits_[(frames_.next() - 1) % kCanWindowFrames] = can_bits_;
      const std::uint64_t n = std::min<std::uint64_t>(frames_.next(), kCanWindowFrames);
      std::uint64_t bits = 0;
      for (std::uint64_t k = 0; k < n; ++k) bits += can_window_bits_[k];
      load = can::bus_load_fraction(bits, static_cast<double>(n) * frame_period_s_);
    }
    frames_.push(frame_json(frames_.next(), x.state, rc_.p_ref_W_m, cmd ? &x.command : nullptr, tel ? &x.telemetry : nullptr,
                            sts ? &x.status : nullptr, load));
    can_bits_ = 0;
    next_frame_ns_ = (d.source_time_ns / frame_period_ns_ + 1) * frame_period_ns_;
    sim_time_s_ = 1e-9 * static_cast<double>(d.source_time_ns);
    position_error_m_ = (Eigen::Vector3d(x.state.p_W_m().data()) - rc_.p_ref_W_m).norm();
    if (cmd) controller_mode_ = mode_name(x.command.controller_mode());
  } else if (topic == dds::topics::kRotorCommand) {
    x.command_bytes.assign(d.payload.begin(), d.payload.end());
  } else if (topic == dds::topics::kEscTelemetry) {
    x.telemetry_bytes.assign(d.payload.begin(), d.payload.end());
  } else if (topic == dds::topics::kControllerStatus) {
    x.status_bytes.assign(d.payload.begin(), d.payload.end());
  } else if (topic == dds::topics::kCanFrames && logs::deserialize_sample(x.can_type, d.payload, x.can)) {
    for (const msg::CanFrame& f : x.can.frames()) can_bits_ += can::extended_frame_bus_bits_worst_case(f.len());
  }
}

void RunFeed::on_event(const logs::EventRecord& e) {
  const nlohmann::json t = e.source_time_ns == logs::kNoTime ? nlohmann::json(nullptr)
                                                             : nlohmann::json(1e-9 * static_cast<double>(e.source_time_ns));
  std::string severity = logs::to_string(e.severity);  // "WARNING" -> "warning", as the page and docs have it
  for (char& c : severity) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  events_.push(nlohmann::json{{"seq", events_.next()},
                              {"t", t},
                              {"severity", severity},
                              {"node", e.source_node},
                              {"text", e.text}}
                   .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  ++event_count_;
}

// Ended: the summary is written, and for a drill the report too (its verdict).
void RunFeed::check_end() {
  const std::optional<nlohmann::json> summary = read_json(run_dir_ + "/summary.json");
  if (!summary && mode_ == FeedMode::kLive) return;
  std::optional<nlohmann::json> report;
  if (!rc_.drill.empty()) {
    report = read_json(run_dir_ + "/report.json");
    if (!report && mode_ == FeedMode::kLive) return;
  }
  ended_ = true;
  if (report && report->contains("verdict") && (*report)["verdict"].is_string()) {
    verdict_ = (*report)["verdict"];
  } else if (summary && summary->contains("exit_reason") && (*summary)["exit_reason"].is_string()) {
    verdict_ = (*summary)["exit_reason"];
  }
}

std::string RunFeed::run_json() const {
  nlohmann::json faults = nlohmann::json::array();
  for (const config::Fault& f : rc_.faults) faults.push_back({{"t_s", f.t_s}, {"text", config::fault_text(f)}});
  nlohmann::json j = nlohmann::json::parse(airframe_json_);
  j["run"] = run_dir_;
  j["mode"] = mode_ == FeedMode::kLive ? "live" : "recorded";
  j["wiring"] = config::to_string(rc_.wiring);
  j["drill"] = rc_.drill.empty() ? nlohmann::json(nullptr) : nlohmann::json(rc_.drill);
  j["duration_s"] = rc_.duration_s;
  j["frame_period_s"] = frame_period_s_;
  j["reference_W_m"] = vec(rc_.p_ref_W_m);
  j["faults"] = faults;
  return j.dump();
}

std::string RunFeed::status_json() const {
  nlohmann::json j;
  j["run"] = run_dir_;
  j["mode"] = mode_ == FeedMode::kLive ? "live" : "recorded";
  j["state"] = ended_ ? "ended" : log_seen_ ? "flying" : "waiting";
  j["sim_time_s"] = sim_time_s_;
  j["duration_s"] = rc_.duration_s;
  j["position_error_m"] = position_error_m_ < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(position_error_m_);
  j["controller_mode"] = controller_mode_.empty() ? nlohmann::json(nullptr) : nlohmann::json(controller_mode_);
  j["verdict"] = verdict_.empty() ? nlohmann::json(nullptr) : nlohmann::json(verdict_);
  j["frames"] = frames_.next();
  j["events"] = event_count_;
  j["frames_evicted"] = frames_.evicted();
  j["events_not_shown"] = events_.evicted();
  j["log_damaged_regions"] = damaged_regions_;
  if (!log_error_.empty()) j["log_error"] = log_error_;
  return j.dump();
}

std::string RunFeed::events_json(std::uint64_t since) const {
  std::string page = events_.page("events", since, kMaxEvents);
  // "not_shown" beside "next": the events evicted before the oldest held.
  return "{\"not_shown\":" + std::to_string(events_.evicted()) + "," + page.substr(1);
}

std::optional<std::string> RunFeed::report_json() const {
  if (rc_.drill.empty()) return std::nullopt;
  std::ifstream in(run_dir_ + "/report.json");
  if (!in.is_open() || !ended_) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace hil::view

#include "hil/ground_station/ground_station.hpp"

#include <sys/resource.h>

#include <fastdds/dds/core/condition/WaitSet.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <thread>
#include <type_traits>

#include "hil/dds/dds.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil_git_version.hpp"  // generated at build time

namespace hil::ground_station {

namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text of the IDL file that defines `type` (Type.idl, else the file declaring it).
std::string idl_defining(const std::string& idl_dir, const std::string& type) {
  const std::filesystem::path direct = std::filesystem::path(idl_dir) / (type + ".idl");
  if (std::filesystem::exists(direct)) return read_text(direct);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(idl_dir, ec)) {
    const std::string text = read_text(e.path());
    if (text.find("struct " + type + "\n") != std::string::npos) return text;
  }
  return "";
}

std::string idl_dir() {
  const char* home = std::getenv("HIL_HOME");
  return std::string(home != nullptr && *home ? home : HIL_SOURCE_DIR) + "/idl";
}

logs::Severity severity_of(const msg::RunEvent& e) {
  return e.severity() == msg::EVENT_ERROR     ? logs::Severity::kError
         : e.severity() == msg::EVENT_WARNING ? logs::Severity::kWarning
                                              : logs::Severity::kInfo;
}

}  // namespace

// One recorded topic: an input port whose samples go to the log as CDR bytes.
class Channel {
 public:
  virtual ~Channel() = default;
  virtual const char* topic() const = 0;
  virtual node::Waitable& input() = 0;
  virtual fdds::StatusCondition* condition() = 0;  // nullptr for an in-memory input
  virtual void drain(logs::RunLogWriter& w) = 0;
  std::uint64_t recorded = 0;
};

namespace {

template <class Topic>
class TypedChannel final : public Channel {
 public:
  using Msg = typename Topic::Msg;

  TypedChannel(node::Ports& ports, logs::RunLogWriter& w, const std::string& idl) : in_(ports.input<Topic>()) {
    const std::string type_name = type_.getName();
    topic_id_ = w.add_topic(Topic::name, type_name, idl_defining(idl, type_name.substr(type_name.rfind(':') + 1)));
    if (auto* r = in_.dds_reader()) r->raw()->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  }
  const char* topic() const override { return Topic::name; }
  node::Waitable& input() override { return in_; }
  fdds::StatusCondition* condition() override {
    auto* r = in_.dds_reader();
    return r == nullptr ? nullptr : &r->raw()->get_statuscondition();
  }
  void drain(logs::RunLogWriter& w) override {
    while (in_.take(sample_)) {
      const auto sim_ns = static_cast<std::int64_t>(sample_.sim_time_ns());
      if constexpr (std::is_same_v<Topic, node::topic::RunEvent>) {
        // Also as a log event, so `hil log info/events` lists what happened in words.
        w.write_event(logs::monotonic_now_ns(), sim_ns, severity_of(sample_), std::string(sample_.node()),
                      std::string(sample_.kind()) + ": " + std::string(sample_.text()));
      }
      w.write(topic_id_, logs::monotonic_now_ns(), sim_ns, sample_.seq(), logs::serialize_sample_into(type_, sample_, buf_));
      ++recorded;
    }
  }

 private:
  typename Topic::PubSub type_;
  node::Input<Topic>& in_;
  Msg sample_;
  eprosima::fastrtps::rtps::SerializedPayload_t buf_;  // each sample's bytes, reused
  std::uint16_t topic_id_ = 0;
};

// One channel per topic of the table that the wiring has the ground station take: every
// topic with a publisher in this run, and the node state.
template <class... Topics>
std::vector<std::unique_ptr<Channel>> channels_for(const node::Wiring& wiring, node::Ports& ports, logs::RunLogWriter& w) {
  const std::string idl = idl_dir();
  std::vector<std::unique_ptr<Channel>> out;
  auto add = [&]<class Topic>() {
    if (wiring.takes(node::NodeName::kGroundStation, Topic::name))
      out.push_back(std::make_unique<TypedChannel<Topic>>(ports, w, idl));
  };
  (add.template operator()<Topics>(), ...);
  return out;
}

// The documents a re-run needs (logs/FORMAT.md, ATTACHMENT): attached to a new log, and on
// append only those the file lacks. A file that cannot be read is named in a WARNING event.
void attach_run_documents(const config::RunConfig& rc, const logs::AppendInfo& append, logs::RunLogWriter& w) {
  std::vector<std::pair<std::string, std::string>> files = {{"config.yaml", rc.run_dir + "/config.yaml"},
                                                            {"airframe.yaml", rc.airframe_path}};
  if (!rc.drill.empty()) files.emplace_back("drill.yaml", rc.run_dir + "/drill.yaml");  // copied there by `hil drill`
  const auto attached = [&](const std::string& name) {
    return std::find(append.attachments.begin(), append.attachments.end(), name) != append.attachments.end();
  };
  for (const auto& [name, path] : files) {
    if (attached(name)) continue;
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    if (in.is_open()) text << in.rdbuf();
    if (!in.is_open() || in.bad() || !w.attach(name, text.str())) {
      w.write_event(logs::monotonic_now_ns(), logs::kNoTime, logs::Severity::kWarning, "ground_station",
                    name + " not attached: '" + path + "' cannot be read (a re-run of this log needs it)");
    }
  }
  if (!attached("version")) w.attach("version", std::string("hil ") + HIL_VERSION + "\ngit " + HIL_GIT_DESCRIBE + "\n");
}

// The recorder's writer: the run log's defaults (format 1.2, zstd chunks), or the zstd level
// HIL_LOG_ZSTD_LEVEL says (0: every record framed on its own, the 1.1 layout; to measure
// what compression costs, e.g. `HIL_LOG_ZSTD_LEVEL=0 hil bench loop`).
logs::WriterConfig recorder_config() {
  logs::WriterConfig c;
  const char* level = std::getenv("HIL_LOG_ZSTD_LEVEL");
  if (level == nullptr || *level == '\0') return c;
  char* end = nullptr;
  const long v = std::strtol(level, &end, 10);
  if (*end != '\0' || v < 0 || v > 19) {
    throw logs::LogError(std::string("HIL_LOG_ZSTD_LEVEL: '") + level + "' is not a zstd level (0 = no compression, 1..19)");
  }
  c.zstd_level = static_cast<int>(v);
  return c;
}

}  // namespace

// Wakes on any recorded topic's data. On DDS: a WaitSet on the readers' status conditions,
// then a few milliseconds' sleep to let samples gather: one wake-up per few milliseconds
// instead of one per sample leaves the cores to the plant and the controller (the readers
// keep every sample). In memory: whether any input holds a sample (never blocks).
class Arrivals final : public node::Waitable {
 public:
  explicit Arrivals(const std::vector<std::unique_ptr<Channel>>& channels) {
    for (const auto& c : channels) {
      if (fdds::StatusCondition* cond = c->condition()) {
        waitset_.attach_condition(*cond);
        on_dds_ = true;
      } else {
        memory_.push_back(&c->input());
      }
    }
  }
  bool wait(std::chrono::nanoseconds timeout) override {
    for (node::Waitable* in : memory_) {
      if (in->wait(0ns)) return true;
    }
    if (!on_dds_) return false;
    fdds::ConditionSeq active;
    if (waitset_.wait(active, dds::to_duration(timeout)) != dds::ReturnCode::RETCODE_OK) return false;
    std::this_thread::sleep_for(5ms);
    return true;
  }

 private:
  fdds::WaitSet waitset_;
  bool on_dds_ = false;
  std::vector<node::Waitable*> memory_;
};

GroundStationNode::GroundStationNode(const config::RunConfig& rc, const node::Wiring& wiring, node::Ports& ports,
                                     std::ostream& log)
    : path_(rc.run_dir + "/run.hlog"), writer_(recorder_config()) {
  const logs::AppendInfo append = writer_.open(path_, "hil run " + rc.manoeuvre, logs::OpenMode::kAppend);
  if (append.appended) {
    log << "ground station: appending to " << path_ << " (previous session "
        << (append.previous_clean_close ? "closed cleanly" : "was cut short") << ")\n";
  }
  namespace t = node::topic;
  channels_ = channels_for<t::VehicleState, t::StateMeasurement, t::RotorCommand, t::EscTelemetry, t::ControllerStatus,
                           t::RunEvent, t::CanFrames, t::NodeState>(wiring, ports, writer_);
  attach_run_documents(rc, append, writer_);
  if (append.appended) {
    writer_.write_event(logs::monotonic_now_ns(), logs::kNoTime, logs::Severity::kWarning, "ground_station",
                        "ground station restarted: samples published while it was down are missing");
  }
  arrivals_ = std::make_unique<Arrivals>(channels_);
}

GroundStationNode::~GroundStationNode() = default;

void GroundStationNode::drain() {
  for (auto& c : channels_) {
    const std::uint64_t before = c->recorded;
    c->drain(writer_);
    recorded_ += c->recorded - before;
  }
}

node::Wake GroundStationNode::step(node::Clock::time_point) {
  drain();
  return {arrivals_.get(), 50ms};
}

void GroundStationNode::end(node::Clock::time_point) { close_log(); }

void GroundStationNode::intruded(node::Clock::time_point, const std::string& who) {
  writer_.write_event(logs::monotonic_now_ns(), logs::kNoTime, logs::Severity::kError, "ground_station", "intruder: " + who);
  ++intruders_;
}

void GroundStationNode::close_log() {
  if (closed_) return;
  drain();  // whatever the inputs still hold is part of the run
  writer_.close();
  closed_ = true;
}

std::vector<std::string> GroundStationNode::topics() const {
  std::vector<std::string> out;
  for (const auto& c : channels_) out.emplace_back(c->topic());
  return out;
}

void GroundStationNode::stats(nlohmann::json& j) const {
  j["recorded"] = recorded_;
  j["intruders"] = intruders_;
  nlohmann::json per_topic = nlohmann::json::object();
  for (const auto& c : channels_) per_topic[c->topic()] = c->recorded;
  j["recorded_per_topic"] = per_topic;
  const logs::WriterStats w = writer_.stats();
  j["log_rejected_records"] = w.rejected_records;
  j["log_dropped_records"] = w.dropped_records;
  j["log_io_errors"] = w.io_errors;
  j["log_bytes_written"] = w.bytes_written;
  j["log_chunks"] = w.chunks;                    // format 1.2: the records compressed in chunks
  j["log_chunk_raw_bytes"] = w.chunk_raw_bytes;  // their bytes before compression
  // The recorder's CPU: the whole process (DDS delivery, writing, the flusher's compression),
  // read after the log is closed (node.cpp writes the stats after end()).
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  j["cpu_s"] = seconds(ru.ru_utime) + seconds(ru.ru_stime);
}

int run_ground_station(const node::ProcessContext& context) {
  node::DdsProcess process(context, node::NodeName::kGroundStation);
  GroundStationNode gs(context.run.config, process.wiring(), process.ports, context.log);
  process.options.ends_with_plant = false;  // it records what the others flush at their end
  const int exit_code = process.run(gs);
  gs.close_log();  // also when the run never got to run (not ready, stopped before)
  context.log << "ground station: recorded " << gs.recorded() << " samples into " << gs.path() << std::endl;
  return exit_code;
}

}  // namespace hil::ground_station

// `hil replay RUN` (play) end to end: a recorded SIL run played onto the DDS domain of a real
// ground station process, whose new log must hold the same samples, topic by topic, byte for
// byte, in order; the --topics/--from/--to filters; an unknown topic; a truncated log.
// The logs are compared with RunLogReader, independently of the replay's own code.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <regex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "ClockPubSubTypes.h"
#include "NodeStatePubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/dds/dds.hpp"
#include "hil/dds/topics.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

// Domains of this test only (claim_domain 1-200, unit tests 100-199, bench 201-230).
constexpr int kDomainFull = 231;
constexpr int kDomainFiltered = 232;

struct Sample {
  std::int64_t source_time_ns;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Sample&) const = default;
};
using Samples = std::map<std::string, std::vector<Sample>>;  // topic name -> DATA in file order

Samples read_samples(const fs::path& log, hil::logs::ReadStats* stats = nullptr) {
  hil::logs::RunLogReader reader;
  reader.open(log.string());
  std::map<std::uint16_t, std::string> names;
  Samples out;
  hil::logs::Record r;
  while (reader.next(r)) {
    if (const auto* s = std::get_if<hil::logs::SchemaRecord>(&r.body)) names[s->topic_id] = s->topic_name;
    if (const auto* d = std::get_if<hil::logs::DataRecord>(&r.body)) {
      out[names.at(d->topic_id)].push_back({d->source_time_ns, {d->payload.begin(), d->payload.end()}});
    }
  }
  if (stats != nullptr) *stats = reader.stats();
  return out;
}

std::size_t count(const Samples& s) {
  std::size_t n = 0;
  for (const auto& [topic, v] : s) n += v.size();
  return n;
}

// The 1 s SIL hover every test plays (recorded once per test process).
const fs::path& recorded_run() {
  static const fs::path dir = [] {
    const fs::path d = hil::test::fresh_dir("hil-replay-play", "recorded");
    const auto r = hil::test::run_hil("fly tilt-hex --manoeuvre hover --duration 1 --quiet --run-dir " + d.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return d;
  }();
  return dir;
}

// A real hil-ground-station on `domain`, recording a replay into its own run directory. Its
// wiring (HIL with the ground station, a replay) makes it take every topic a run can have.
class GroundStation {
 public:
  GroundStation(const std::string& name, int domain) : dir_(hil::test::fresh_dir("hil-replay-play", name)) {
    fs::create_directories(dir_);
    std::ifstream in(recorded_run() / "config.yaml");
    std::ofstream cfg(dir_ / "config.yaml");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("run_dir:", 0) == 0) line = "run_dir: " + dir_.string();
      if (line.rfind("domain_id:", 0) == 0) line = "domain_id: " + std::to_string(domain);
      if (line.rfind("wiring:", 0) == 0) line = "wiring: hil";
      cfg << line << "\n";
    }
    cfg << "replay: true\n";  // records what is played, from whoever plays it
    cfg.close();
    const std::string bin = fs::path(HIL_BINARY).parent_path() / "hil-ground-station";
    const std::string config = (dir_ / "config.yaml").string(), log = (dir_ / "ground_station.log").string();
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execl(bin.c_str(), bin.c_str(), "--run-config", config.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    // Up when its log file exists (opened before its readers); the replay waits for the readers.
    for (int i = 0; i < 500 && !fs::exists(dir_ / "run.hlog"); ++i) std::this_thread::sleep_for(10ms);
  }
  ~GroundStation() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // SIGTERM, as the launcher stops it; its exit status (-1: had to be killed).
  int stop() {
    kill(pid_, SIGTERM);
    for (int i = 0; i < 1500; ++i) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  fs::path log() const { return dir_ / "run.hlog"; }
  std::string node_log() const { return hil::test::node_logs(dir_); }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
};

std::string node_of(const Sample& s) {
  hil::msg::NodeStatePubSubType type;
  hil::msg::NodeState state;
  return hil::logs::deserialize_sample(type, s.bytes, state) ? std::string(state.node()) : std::string("?");
}

// The recorded node states in order within the new log's, the rest the new ground
// station's own (it records the node state it publishes too).
void expect_node_states(const std::vector<Sample>& recorded, const std::vector<Sample>& replayed) {
  std::size_t k = 0;
  for (const Sample& s : replayed) {
    if (k < recorded.size() && s == recorded[k]) {
      ++k;
    } else {
      EXPECT_EQ(node_of(s), "ground_station") << "a node state sample the recording does not have";
    }
  }
  EXPECT_EQ(k, recorded.size()) << "recorded node states missing from the replay";
}

std::uint64_t number_after(const std::string& text, const std::string& regex) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(regex))) return UINT64_MAX;
  return std::stoull(m[1]);
}

}  // namespace

TEST(ReplayPlay, GroundStationRecordsEverySampleByteForByte) {
  const Samples recorded = read_samples(recorded_run() / "run.hlog");
  ASSERT_GT(count(recorded), 2000u);  // 1 s at 500 Hz on five topics
  GroundStation gs("gs-full", kDomainFull);
  const auto r =
      hil::test::run_hil("replay " + recorded_run().string() + " --rate 0 --quiet --domain " + std::to_string(kDomainFull));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(gs.stop(), 0) << gs.node_log();
  EXPECT_EQ(number_after(r.out, R"(: (\d+) samples in)"), count(recorded)) << r.out;

  // Played in simulated-time order, equal times in file order (node states of different
  // nodes are recorded out of time order).
  Samples expected = recorded;
  for (auto& [topic, samples] : expected) {
    std::stable_sort(samples.begin(), samples.end(),
                     [](const Sample& a, const Sample& b) { return a.source_time_ns < b.source_time_ns; });
  }
  const Samples replayed = read_samples(gs.log());
  for (const auto& [topic, samples] : expected) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(replayed.count(topic)) << "nothing of " << topic << " reached the ground station";
    if (topic == "hil/node_state") {
      expect_node_states(samples, replayed.at(topic));
      continue;
    }
    ASSERT_EQ(replayed.at(topic).size(), samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) ASSERT_EQ(replayed.at(topic)[i], samples[i]) << "sample " << i;
  }
  for (const auto& [topic, samples] : replayed) EXPECT_TRUE(recorded.count(topic)) << "unrecorded topic " << topic;
}

TEST(ReplayPlay, TopicsAndTimeWindowSelectWhatIsPlayed) {
  const Samples recorded = read_samples(recorded_run() / "run.hlog");
  std::vector<Sample> expected;
  for (const Sample& s : recorded.at("hil/vehicle_state")) {
    if (s.source_time_ns >= 200'000'000 && s.source_time_ns <= 400'000'000) expected.push_back(s);
  }
  ASSERT_GT(expected.size(), 50u);
  GroundStation gs("gs-filtered", kDomainFiltered);
  const auto r = hil::test::run_hil("replay " + (recorded_run() / "run.hlog").string() +
                                    " --rate 0 --quiet --topics hil/vehicle_state --from 0.2 --to 0.4 --domain " +
                                    std::to_string(kDomainFiltered));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(gs.stop(), 0) << gs.node_log();
  // What was not played is counted, not dropped silently.
  EXPECT_EQ(number_after(r.out, R"(skipped: (\d+) not in --topics)"), count(recorded) - recorded.at("hil/vehicle_state").size())
      << r.out;
  EXPECT_EQ(number_after(r.out, R"(not in --topics, (\d+) outside)"), recorded.at("hil/vehicle_state").size() - expected.size())
      << r.out;

  const Samples replayed = read_samples(gs.log());
  ASSERT_TRUE(replayed.count("hil/vehicle_state"));
  EXPECT_EQ(replayed.at("hil/vehicle_state"), expected);
  for (const auto& [topic, samples] : replayed) {
    if (topic == "hil/vehicle_state") continue;
    ASSERT_EQ(topic, "hil/node_state") << "a topic outside --topics was played";
    for (const Sample& s : samples) EXPECT_EQ(node_of(s), "ground_station");  // its own, not replayed
  }
}

TEST(ReplayPlay, UnknownTopicIsRefusedWithTheRecordedOnes) {
  const auto r = hil::test::run_hil("replay " + recorded_run().string() + " --topics hil/vehicle_state,hil/nope --domain 232");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no topic 'hil/nope'"), std::string::npos) << r.out;
  for (const auto& [topic, samples] : read_samples(recorded_run() / "run.hlog")) {
    EXPECT_NE(r.out.find(topic), std::string::npos) << "the message lists the recorded topics: " << r.out;
  }
}

TEST(ReplayPlay, TruncatedLogPlaysItsIntactRecordsAndSaysWhatItSkipped) {
  const fs::path cut = hil::test::scratch_dir("hil-replay-play") / "cut.hlog";
  fs::copy_file(recorded_run() / "run.hlog", cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(cut) * 6 / 10 + 7);  // mid-record, and no index any more
  hil::logs::ReadStats stats;
  const Samples intact = read_samples(cut, &stats);
  ASSERT_GE(stats.damaged_region_count, 1u);
  // Format 1.2: what stays intact is the chunks before the cut, and the recorder seals a chunk
  // at its 100 ms flushes (wall time), so how many records that is varies from run to run
  // (412 to over 1000 seen); what matters is that the replay plays exactly those.
  ASSERT_GT(count(intact), 100u);
  // No reader: the replay waits its few seconds for discovery, then plays to nobody.
  const auto r = hil::test::run_hil("replay " + cut.string() + " --rate 0 --quiet --domain " + std::to_string(kDomainFiltered));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(number_after(r.out, R"(: (\d+) samples in)"), count(intact)) << r.out;
  EXPECT_EQ(number_after(r.out, R"(damaged regions: (\d+))"), stats.damaged_region_count) << r.out;
  EXPECT_NE(r.out.find(stats.damaged.front().reason), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("offset " + std::to_string(stats.damaged.front().offset) + ":"), std::string::npos) << r.out;
}

// A user's tool: typed readers in this process decode the played samples, and the clock
// follows simulated time at --rate 1, every 10 ms at least, and says when the play ended.
TEST(ReplayPlay, TypedReadersDecodeThePlayAndTheClockFollowsIt) {
  const Samples recorded = read_samples(recorded_run() / "run.hlog");
  hil::dds::Participant p(kDomainFull, "replay_test");
  hil::dds::Reader<hil::msg::ClockPubSubType> clock(p, hil::dds::topics::kClock, hil::dds::Delivery::kEverySample);
  hil::dds::Reader<hil::msg::VehicleStatePubSubType> states(p, hil::dds::topics::kVehicleState, hil::dds::Delivery::kEverySample);
  auto play = std::async(std::launch::async, [] {
    return hil::test::run_hil("replay " + recorded_run().string() + " --rate 1 --quiet --topics hil/vehicle_state --domain " +
                              std::to_string(kDomainFull));
  });
  std::vector<hil::msg::Clock> ticks;
  std::vector<std::int64_t> state_times;
  hil::msg::Clock tick;
  hil::msg::VehicleState state;
  const auto give_up = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < give_up && (ticks.empty() || ticks.back().playing())) {
    clock.wait(10ms);
    while (clock.take(tick)) ticks.push_back(tick);
    while (states.take(state)) state_times.push_back(static_cast<std::int64_t>(state.sim_time_ns()));
  }
  const auto r = play.get();
  ASSERT_EQ(r.exit_code, 0) << r.out;
  while (states.take(state)) state_times.push_back(static_cast<std::int64_t>(state.sim_time_ns()));

  std::vector<std::int64_t> expected;
  for (const Sample& s : recorded.at("hil/vehicle_state")) expected.push_back(s.source_time_ns);
  std::stable_sort(expected.begin(), expected.end());
  EXPECT_EQ(state_times, expected);

  ASSERT_GT(ticks.size(), 50u);  // 1 s of simulated time: at least 100 ticks (reliable, keep-last 1 here)
  EXPECT_FALSE(ticks.back().playing());
  EXPECT_EQ(static_cast<std::int64_t>(ticks.back().sim_time_ns()), expected.back());
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    EXPECT_GE(ticks[i].sim_time_ns(), ticks[i - 1].sim_time_ns()) << "tick " << i;
    EXPECT_EQ(ticks[i].rate(), 1.0);
  }
}

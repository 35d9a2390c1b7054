#include "session.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <thread>

#include "hil/core/analysis.hpp"
#include "process.hpp"
#include "run_summary.hpp"

namespace hil::cli {

std::atomic<bool> g_interrupted{false};

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Forwards the plant's progress lines to the terminal, keeps them in plant.log and tracks
// the simulation time (which times the drill's process faults).
class Progress {
 public:
  Progress(bool quiet, const std::string& log_path) : quiet_(quiet), tty_(isatty(STDERR_FILENO)), log_(log_path, std::ios::app) {}
  void pump(int fd) {
    char buf[4096];
    ssize_t got = 0;
    while ((got = read(fd, buf, sizeof buf)) > 0) {
      pending_.append(buf, static_cast<size_t>(got));
      size_t nl = 0;
      while ((nl = pending_.find('\n')) != std::string::npos) {
        line(pending_.substr(0, nl));
        pending_.erase(0, nl + 1);
      }
    }
  }
  void finish() {
    if (tty_ && shown_) std::cerr << "\n";
  }
  double sim_s() const { return sim_s_; }

 private:
  void line(const std::string& l) {
    log_ << l << "\n";
    log_.flush();
    if (l.rfind("progress ", 0) != 0) return;
    double sim = 0, wall = 0, total = 0;
    if (std::sscanf(l.c_str(), "progress sim_s=%lf wall_s=%lf of %lf", &sim, &wall, &total) != 3) return;
    sim_s_ = sim;
    const auto now = Clock::now();
    if (quiet_ || now - last_ < std::chrono::milliseconds(tty_ ? 200 : 5000)) return;
    last_ = now;
    char buf[160];
    std::snprintf(buf, sizeof buf, "  sim %6.2f / %.2f s  wall %6.2f s  real-time factor %5.2f", sim, total, wall,
                  wall > 0 ? sim / wall : 0.0);
    std::cerr << (tty_ ? "\r" : "") << buf << (tty_ ? "" : "\n") << std::flush;
    shown_ = true;
  }
  bool quiet_, tty_, shown_ = false;
  std::ofstream log_;
  std::string pending_;
  Clock::time_point last_{};
  double sim_s_ = 0.0;
};

// A process fault in progress: restart or resume due at a simulated or a wall time.
struct Pending {
  double due_sim_s;         // < 0: wall time
  Clock::time_point due_wall;
  std::string node;
  bool resume;  // SIGCONT (freeze) rather than restart (kill)
};

// In lockstep the plant's clock stops while the controller or the bridge is down (it waits
// for them), so their outage is timed in wall seconds. Without an ESC or the ground station
// the vehicle flies on, so theirs is simulated time, like every other fault's.
bool stops_the_clock(const std::string& node) { return node == "controller" || node == "can_bridge"; }

}  // namespace

std::string cannot_hover(const config::AirframeFile& af, const std::string& given_as) {
  const core::AirframeAnalysis analysis = core::analyze_airframe(af.airframe, {}, false);
  const auto& h = analysis.hover;
  if (h.statically_hoverable) return "";
  const std::string why = !h.rank_F2_full      ? "rank F2 = " + std::to_string(analysis.actuation.rank_F2) + " < 3 (11)"
                          : !h.positive_kernel ? "no u > 0 in ker F2 (26), hover margin " + std::to_string(h.hover_margin)
                                               : "no u >= 0 in ker F2 with F1 u != 0 (28)";
  return af.airframe.name + " is not statically hoverable: " + why + " (see: hil analyze " + given_as + ")";
}

std::string make_run_dir(const std::string& requested, const std::string& root, const std::string& stem, std::string& run_dir) {
  std::error_code ec;
  if (requested.empty()) {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&t));
    const std::string base = (fs::path(root) / (std::string(buf) + "-" + stem)).string();
    run_dir = base;
    for (int i = 2; fs::exists(run_dir); ++i) run_dir = base + "-" + std::to_string(i);
  } else if (fs::exists(requested) && !fs::is_empty(requested, ec)) {
    return "--run-dir " + requested + " exists and is not empty";
  } else {
    run_dir = requested;
  }
  fs::create_directories(run_dir, ec);
  if (ec) return "cannot create " + run_dir + ": " + ec.message();
  run_dir = fs::absolute(run_dir).string();
  return "";
}

namespace {

// Fast DDS shared-memory files (Fast DDS 2.9 on Linux, as `fastdds shm clean` knows them):
// a participant's segment fastrtps_<16 chars> with its lock fastrtps_<16 chars>_el, held (flock)
// while the segment is open; a port fastrtps_port<N> with fastrtps_port<N>_el / _sl locks held
// by its listeners, and its mutex sem.fastrtps_port<N>_mutex. A lock file nobody holds belongs
// to a process that died without closing (SIGKILL): the files are stale.
constexpr const char* kShmDir = "/dev/shm";
constexpr std::uint32_t kFirstDomain = 1, kLastDomain = 200;

bool is_segment_lock(const std::string& name) {
  if (name.size() != 9 + 16 + 3 || name.rfind("fastrtps_", 0) != 0 || !name.ends_with("_el")) return false;
  for (std::size_t i = 9; i < 25; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(name[i])) && !std::islower(static_cast<unsigned char>(name[i]))) return false;
  }
  return true;
}

// The port number of fastrtps_port<N>[_el|_sl] or sem.fastrtps_port<N>_mutex, or -1.
long port_of(std::string name) {
  if (name.rfind("sem.", 0) == 0 && name.ends_with("_mutex")) name = name.substr(4, name.size() - 4 - 6);
  if (name.rfind("fastrtps_port", 0) != 0) return -1;
  std::string rest = name.substr(13);
  if (rest.ends_with("_el") || rest.ends_with("_sl")) rest.resize(rest.size() - 3);
  if (rest.empty() || rest.size() > 5 || rest.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(rest);
}

// DDS domain of an RTPS port (well-known ports: PB 7400, DG 250 per domain).
long domain_of_port(long port) { return port < 7400 ? -1 : (port - 7400) / 250; }

// True when some process holds a lock on `path` (or it cannot be opened to find out).
bool lock_held(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno != ENOENT;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0;
  close(fd);
  return held;
}

// Younger than 5 s (or gone): possibly a participant setting up right now.
bool young(const std::string& path) {
  std::error_code ec;
  const auto t = fs::last_write_time(path, ec);
  return ec || fs::file_time_type::clock::now() - t < std::chrono::seconds(5);
}

// Ports with files in /dev/shm, of `domain` (of every domain when domain < 0).
std::set<long> ports_in_shm(long domain) {
  std::set<long> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(kShmDir, ec)) {
    const long port = port_of(e.path().filename().string());
    if (port >= 0 && (domain < 0 || domain_of_port(port) == domain)) out.insert(port);
  }
  return out;
}

// Removes a stale port (its segment, both locks, its mutex) unless a listener holds one of
// its locks. A port segment without lock files has no listener left (a sender that died
// kept it from being removed); young ones are spared. Returns true when nothing of it is left.
bool remove_port_if_stale(long port, int& removed) {
  const std::string base = std::string(kShmDir) + "/fastrtps_port" + std::to_string(port);
  const std::string mutex = std::string(kShmDir) + "/sem.fastrtps_port" + std::to_string(port) + "_mutex";
  bool any_lock = false;
  for (const char* l : {"_el", "_sl"}) {
    if (lock_held(base + l)) return false;
    any_lock = any_lock || fs::exists(base + l);
  }
  if (!any_lock && ((fs::exists(base) && young(base)) || (fs::exists(mutex) && young(mutex)))) return false;
  bool gone = true;
  for (const std::string& f : {base, base + "_el", base + "_sl", mutex}) {
    if (unlink(f.c_str()) == 0) ++removed;
    else if (errno != ENOENT) gone = false;  // another user's file in sticky /dev/shm
  }
  return gone;
}

// Cleans the stale ports of `domain`; true when the domain has no port files left (none in
// use by a live participant, none stale that this user may not remove).
bool domain_ports_free(std::uint32_t domain, int& removed) {
  bool free = true;
  for (const long port : ports_in_shm(domain)) free = remove_port_if_stale(port, removed) && free;
  return free;
}

// Every /dev/shm file some process (that this user may inspect) has mapped.
std::set<std::string> mapped_shm_names() {
  std::set<std::string> names;
  std::error_code ec;
  const std::string prefix = std::string(kShmDir) + "/";
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps(e.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const auto at = line.find(prefix);
      if (at == std::string::npos) continue;
      std::string name = line.substr(at + prefix.size());
      if (const auto sp = name.find(' '); sp != std::string::npos) name.resize(sp);  // " (deleted)"
      names.insert(name);
    }
  }
  return names;
}

std::string domain_lock_dir() {
  // Fixed, not $TMPDIR: DDS domains are machine-wide, so every user must claim in one place.
  if (const char* d = std::getenv("HIL_DOMAIN_LOCK_DIR"); d != nullptr && *d != '\0') return d;
  return "/tmp/hil-dds-domains";
}

// Opens (creating when missing) the lock file of one domain id; -1 with errno set.
int open_domain_lock(const std::string& path) {
  // O_RDONLY is enough for flock, so a lock file another user created can be locked too.
  int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0 || errno != ENOENT) return fd;
  fd = open(path.c_str(), O_RDONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0 && errno == EEXIST) return open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) fchmod(fd, 0666);  // whatever the umask: readable by every user
  return fd;
}

}  // namespace

int clean_stale_shm() {
  int removed = 0;
  // Segments: the _el lock is taken right after the segment is created; skip young ones so
  // that a participant starting this instant is never caught between the two.
  std::error_code ec;
  std::vector<std::string> segment_locks;
  for (const auto& e : fs::directory_iterator(kShmDir, ec)) {
    const std::string name = e.path().filename().string();
    if (is_segment_lock(name)) segment_locks.push_back(name);
  }
  for (const std::string& name : segment_locks) {
    const std::string lock = std::string(kShmDir) + "/" + name;
    if (young(lock) || lock_held(lock)) continue;
    const std::string segment = lock.substr(0, lock.size() - 3);
    if (unlink(segment.c_str()) == 0) ++removed;
    if (unlink(lock.c_str()) == 0) ++removed;
  }
  // Data-sharing pools (fast_datasharing_<writer guid>) have no lock file: the writer and its
  // readers map them while they live, so a pool nobody maps is stale (`fastdds shm clean`
  // does not know them).
  std::vector<std::string> pools;
  for (const auto& e : fs::directory_iterator(kShmDir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fast_datasharing_", 0) == 0 && !young(e.path().string())) pools.push_back(name);
  }
  if (!pools.empty()) {
    const std::set<std::string> mapped = mapped_shm_names();
    for (const std::string& name : pools) {
      if (!mapped.count(name) && unlink((std::string(kShmDir) + "/" + name).c_str()) == 0) ++removed;
    }
  }
  // Ports belong to a domain: clean those of domains no hil run has claimed (holding the
  // claim while cleaning, so no run can start on that domain meanwhile).
  const std::string dir = domain_lock_dir();
  std::set<long> domains;
  for (const long port : ports_in_shm(-1)) domains.insert(domain_of_port(port));
  for (const long domain : domains) {
    if (domain < static_cast<long>(kFirstDomain) || domain > static_cast<long>(kLastDomain)) continue;
    const int fd = open_domain_lock(dir + "/" + std::to_string(domain) + ".lock");
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) domain_ports_free(static_cast<std::uint32_t>(domain), removed);
    close(fd);
  }
  return removed;
}

int claim_domain(std::uint32_t& domain, std::string& error) {
  const std::string dir = domain_lock_dir();
  // Shared by every user: world-writable and sticky like /tmp itself.
  if (mkdir(dir.c_str(), 01777) == 0) {
    chmod(dir.c_str(), 01777);  // mkdir's mode went through the umask
  } else if (errno != EEXIST) {
    error = "cannot create the DDS domain lock directory " + dir + ": " + std::strerror(errno);
    return -1;
  }
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    error = dir + " is not a directory";
    return -1;
  }
  // An older hil created it 0755: its owner opens it up to everybody.
  if ((st.st_mode & 07777) != 01777 && st.st_uid == geteuid()) chmod(dir.c_str(), 01777);

  const std::uint32_t n = kLastDomain - kFirstDomain + 1;
  const std::uint32_t start = static_cast<std::uint32_t>(getpid()) % n;
  int in_use = 0, busy_shm = 0, failed = 0;
  std::string first_failure;
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t id = kFirstDomain + (start + k) % n;
    const std::string path = dir + "/" + std::to_string(id) + ".lock";
    const int fd = open_domain_lock(path);
    if (fd < 0) {
      if (first_failure.empty()) first_failure = "cannot open " + path + ": " + std::strerror(errno);
      ++failed;
      continue;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK) {
        ++in_use;
      } else {
        if (first_failure.empty()) first_failure = "cannot lock " + path + ": " + std::strerror(errno);
        ++failed;
      }
      close(fd);
      continue;
    }
    // A domain some other DDS participant uses (not a hil run, or a run with --domain), or
    // whose stale ports belong to another user, is not free either.
    int removed = 0;
    if (!domain_ports_free(id, removed)) {
      ++busy_shm;
      close(fd);
      continue;
    }
    domain = id;
    return fd;
  }
  error = "no free DDS domain id in " + std::to_string(kFirstDomain) + "-" + std::to_string(kLastDomain) + ": " +
          std::to_string(in_use) + " in use by other hil runs, " + std::to_string(busy_shm) +
          " with Fast DDS ports in " + kShmDir + " in use or not yours to remove, " + std::to_string(failed) +
          " not claimable";
  if (!first_failure.empty()) error += " (first: " + first_failure + ")";
  if (failed > 0 && access(dir.c_str(), W_OK) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    error += "; you may not create lock files in " + dir + " (mode " + mode +
             ", owner uid " + std::to_string(st.st_uid) + "): its owner can run chmod 1777 " + dir +
             " (any hil run by its owner does)";
  }
  return -1;
}

SessionResult run_session(const config::RunConfig& rc, int n_rotors, bool quiet) {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_interrupted = true; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // What earlier runs killed with SIGKILL left in /dev/shm goes first.
  if (const int n = clean_stale_shm(); n > 0 && !quiet) std::cerr << "  removed " << n << " stale Fast DDS files from /dev/shm\n";

  const bool hil = rc.wiring == config::Wiring::kHil;
  const std::string bin = executable_dir();
  const std::string config_path = rc.run_dir + "/config.yaml";
  const std::vector<std::string> args = {"--run-config", config_path};
  // Every node but the plant, by name; started (and restarted) the same way.
  std::map<std::string, Child> nodes;
  auto start = [&](const std::string& name, bool restart = false) {
    if (name == "ground_station") {
      nodes[name] = spawn(name, bin + "/hil-ground-station", args, rc.run_dir + "/ground_station.log", false);
    } else if (name == "can_bridge") {
      nodes[name] = spawn(name, bin + "/hil-can-bridge", args, rc.run_dir + "/can_bridge.log", false);
    } else if (name == "controller") {
      nodes[name] = spawn(name, bin + "/hil-controller", args, rc.run_dir + "/controller.log", false);
    } else {  // escN, 1-based
      std::vector<std::string> a = args;
      a.insert(a.end(), {"--rotor", std::to_string(std::stoi(name.substr(3)) - 1)});
      if (restart) a.push_back("--restarted");
      nodes[name] = spawn(name, bin + "/hil-virtual-esc", a, rc.run_dir + "/" + name + ".log", false);
    }
  };
  const auto t0 = Clock::now();
  SessionResult result;
  Child plant, babbler;
  try {
    if (rc.ground_station) start("ground_station");
    if (hil) {
      for (int i = 0; i < n_rotors; ++i) start("esc" + std::to_string(i + 1));
      start("can_bridge");
    }
    start("controller");
    plant = spawn("plant", bin + "/hil-plant", args, rc.run_dir + "/plant.log", true);
  } catch (const std::exception& e) {
    for (auto& [name, c] : nodes) stop(c, std::chrono::milliseconds(2000));
    result.exit_reason = std::string("cannot start the nodes: ") + e.what();
    return result;
  }
  Progress progress(quiet, rc.run_dir + "/plant.log");

  std::size_t next_fault = 0;
  std::vector<Pending> pending;
  std::map<std::string, bool> down;  // killed or frozen on purpose
  double babble_until_sim_s = 0;
  auto due = [&](const config::Fault& f, bool resume) {
    const auto after = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.duration_s));
    return stops_the_clock(f.node) ? Pending{-1, Clock::now() + after, f.node, resume}
                                   : Pending{f.t_s + f.duration_s, {}, f.node, resume};
  };
  auto note = [&](const std::string& what) {
    result.executed.push_back({progress.sim_s(), what});
    if (!quiet) std::cerr << (isatty(STDERR_FILENO) ? "\r" : "") << "  t = " << progress.sim_s() << " s: " << what << "\n";
  };

  // Run until the plant is done, a node fails, or the user interrupts.
  while (true) {
    progress.pump(plant.stdout_fd);
    poll(plant);
    for (auto& [name, c] : nodes) poll(c);
    if (g_interrupted) {
      result.exit_reason = "interrupted";
      break;
    }
    // Drill faults carried out here, when the plant's clock reaches them.
    for (; next_fault < rc.faults.size() && rc.faults[next_fault].t_s <= progress.sim_s(); ++next_fault) {
      const config::Fault& f = rc.faults[next_fault];
      if (f.kind == config::FaultKind::kProcessKill && nodes.count(f.node)) {
        kill(nodes[f.node].pid, SIGKILL);
        down[f.node] = true;
        note("process_kill " + f.node +
             (f.duration_s > 0 ? ", restart in " + fmt("%g", f.duration_s) + (stops_the_clock(f.node) ? " s of wall time" : " s") : ""));
        if (f.duration_s > 0) pending.push_back(due(f, false));
      } else if (f.kind == config::FaultKind::kProcessFreeze && nodes.count(f.node)) {
        kill(nodes[f.node].pid, SIGSTOP);
        down[f.node] = true;
        note("process_freeze " + f.node + " for " + fmt("%g", f.duration_s) + (stops_the_clock(f.node) ? " s of wall time" : " s"));
        pending.push_back(due(f, true));
      } else if (f.kind == config::FaultKind::kCanBabble && hil) {
        // A foreign node floods the bus with random extended frames (can-utils' cangen).
        babbler = spawn("babbler", "/usr/bin/cangen", {rc.can_iface, "-e", "-g", "0", "-I", "r", "-L", "8", "-D", "r"},
                        rc.run_dir + "/babbler.log", false);
        babble_until_sim_s = f.duration_s > 0 ? f.t_s + f.duration_s : std::numeric_limits<double>::infinity();
        note("can_babble: cangen flooding " + rc.can_iface);
      }
    }
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->due_sim_s >= 0 ? progress.sim_s() < it->due_sim_s : Clock::now() < it->due_wall) {
        ++it;
        continue;
      }
      if (it->resume) {
        kill(nodes[it->node].pid, SIGCONT);
        note("resume " + it->node);
      } else {
        poll(nodes[it->node]);
        try {
          start(it->node, true);
          note("restart " + it->node);
        } catch (const std::exception& e) {
          note("restart " + it->node + " failed: " + e.what());
        }
      }
      down[it->node] = false;
      it = pending.erase(it);
    }
    if (babbler.running && progress.sim_s() >= babble_until_sim_s) {
      stop(babbler, std::chrono::milliseconds(500));
      note("can_babble ends");
    }

    if (!plant.running) {
      if (plant.signal != 0 || plant.exit_status != 0) result.exit_reason = "plant " + plant.describe();
      break;
    }
    bool died = false;
    for (auto& [name, c] : nodes) {
      if (c.running || down[name]) continue;
      // Only the controller and the ground station may end on their own (after the plant).
      if ((name == "controller" || name == "can_bridge") && c.signal == 0 && c.exit_status == 0) continue;
      result.exit_reason = name + " " + c.describe();
      died = true;
      break;
    }
    if (died) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (auto& p : pending) {
    if (p.resume) kill(nodes[p.node].pid, SIGCONT);
  }
  stop(babbler, std::chrono::milliseconds(500));
  // Stop order: plant and controller first (they wait for the recorder to acknowledge),
  // the ground station last so that it records everything they sent.
  const auto grace = std::chrono::milliseconds(result.exit_reason == "completed" ? 8000 : 3000);
  std::vector<Child*> order = {&plant};
  for (const char* name : {"controller", "can_bridge"}) {
    if (nodes.count(name)) order.push_back(&nodes[name]);
  }
  for (Child* c : order) {
    const auto deadline = Clock::now() + grace;
    while (c->running && Clock::now() < deadline && !g_interrupted) {
      poll(*c);
      progress.pump(plant.stdout_fd);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    stop(*c, std::chrono::milliseconds(2000));
  }
  if (result.exit_reason == "completed" && nodes.count("controller") && nodes["controller"].exit_status != 0 &&
      !down["controller"]) {
    result.exit_reason = "controller " + nodes["controller"].describe();
  }
  for (auto& [name, c] : nodes) {
    if (name.rfind("esc", 0) == 0) stop(c, std::chrono::milliseconds(2000));  // ESCs run until told
  }
  if (nodes.count("ground_station")) stop(nodes["ground_station"], std::chrono::milliseconds(10000));
  progress.pump(plant.stdout_fd);
  progress.finish();
  // What the nodes killed on purpose (drill faults) or after the grace left; the ports of
  // this run's domain too (its claim, still held, keeps clean_stale_shm away from them).
  clean_stale_shm();
  int removed = 0;
  domain_ports_free(rc.domain_id, removed);
  result.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace hil::cli

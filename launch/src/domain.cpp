#include "hil/launch/domain.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace hil::launch {

namespace fs = std::filesystem;

namespace {

// Fast DDS shared-memory files (Fast DDS 2.9 on Linux, as `fastdds shm clean` knows them):
// a participant's segment fastrtps_<16 chars> with its lock fastrtps_<16 chars>_el, held (flock)
// while the segment is open; a port fastrtps_port<N> with fastrtps_port<N>_el / _sl locks held
// by its listeners, and its mutex sem.fastrtps_port<N>_mutex. A lock file nobody holds, of
// files no process has open or mapped, belongs to a process that died without closing
// (SIGKILL): the files are stale.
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

// The name in /dev/shm of a path a process has open or mapped ("/dev/shm/NAME", maybe with
// " (deleted)"), or "".
std::string shm_name_of(const std::string& path) {
  const std::string prefix = std::string(kShmDir) + "/";
  if (path.rfind(prefix, 0) != 0) return "";
  std::string name = path.substr(prefix.size());
  if (const auto sp = name.find(' '); sp != std::string::npos) name.resize(sp);
  return name;
}

// Every /dev/shm file a process (that this user may inspect: all of them for root) has open
// or mapped, read from /proc once, on the first question.
class ShmInUse {
 public:
  bool has(const std::string& name) {
    if (!read_) read();
    return names_.count(name) != 0;
  }

 private:
  void read() {
    read_ = true;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/proc", ec)) {
      const std::string pid = e.path().filename().string();
      if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream maps(e.path() / "maps");
      for (std::string line; std::getline(maps, line);) {
        if (const auto at = line.find(std::string(kShmDir) + "/"); at != std::string::npos) add(line.substr(at));
      }
      std::error_code fd_ec;
      for (const auto& fd : fs::directory_iterator(e.path() / "fd", fd_ec)) {
        std::error_code link_ec;
        add(fs::read_symlink(fd.path(), link_ec).string());
      }
    }
  }
  void add(const std::string& path) {
    if (const std::string name = shm_name_of(path); !name.empty()) names_.insert(name);
  }
  bool read_ = false;
  std::set<std::string> names_;
};

// Removes a stale port (its segment, both locks, its mutex) unless a listener holds one of
// its locks or a process has one of its files open or mapped (a listener setting it up, or
// a sender). Returns true when nothing of it is left.
bool remove_port_if_stale(long port, ShmInUse& in_use, int& removed) {
  const std::string name = "fastrtps_port" + std::to_string(port);
  const std::string base = std::string(kShmDir) + "/" + name;
  const std::string mutex = std::string(kShmDir) + "/sem." + name + "_mutex";
  for (const char* l : {"_el", "_sl"}) {
    if (lock_held(base + l)) return false;
  }
  for (const std::string& f : {name, name + "_el", name + "_sl", "sem." + name + "_mutex"}) {
    if (in_use.has(f)) return false;
  }
  bool gone = true;
  for (const std::string& f : {base, base + "_el", base + "_sl", mutex}) {
    if (unlink(f.c_str()) == 0)
      ++removed;
    else if (errno != ENOENT)
      gone = false;  // another user's file in sticky /dev/shm
  }
  return gone;
}

// Cleans the stale ports of `domain`; true when the domain has no port files left (none in
// use by a live participant, none stale that this user may not remove).
bool domain_ports_free(std::uint32_t domain, ShmInUse& in_use, int& removed) {
  bool free = true;
  for (const long port : ports_in_shm(domain)) free = remove_port_if_stale(port, in_use, removed) && free;
  return free;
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

namespace {

// Segments: stale when nobody holds the lock and no process has the segment or its lock open
// or mapped (a participant starting this instant has the segment mapped, or the lock file
// open, before it takes the lock).
void clean_segments(ShmInUse& in_use, int& removed) {
  std::error_code ec;
  std::vector<std::string> segment_locks;
  for (const auto& e : fs::directory_iterator(kShmDir, ec)) {
    const std::string name = e.path().filename().string();
    if (is_segment_lock(name)) segment_locks.push_back(name);
  }
  for (const std::string& name : segment_locks) {
    const std::string segment_name = name.substr(0, name.size() - 3);
    const std::string lock = std::string(kShmDir) + "/" + name, segment = std::string(kShmDir) + "/" + segment_name;
    if (lock_held(lock) || in_use.has(name) || in_use.has(segment_name)) continue;
    if (unlink(segment.c_str()) == 0) ++removed;
    if (unlink(lock.c_str()) == 0) ++removed;
  }
}

// Data-sharing pools (fast_datasharing_<writer guid>) have no lock file: the writer and its
// readers map them while they live, so a pool nobody has open or mapped is stale (`fastdds
// shm clean` does not know them).
void clean_pools(ShmInUse& in_use, int& removed) {
  std::error_code ec;
  std::vector<std::string> pools;
  for (const auto& e : fs::directory_iterator(kShmDir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fast_datasharing_", 0) == 0) pools.push_back(name);
  }
  for (const std::string& name : pools) {
    if (!in_use.has(name) && unlink((std::string(kShmDir) + "/" + name).c_str()) == 0) ++removed;
  }
}

// Ports belong to a domain: clean those of domains no hil run has claimed (holding the claim
// while cleaning, so no run can start on that domain meanwhile). A port of a domain hil never
// claims (`hil node --domain 203`, another DDS program) is judged by its locks and its use
// alone, as `fastdds shm clean` does.
void clean_ports(ShmInUse& in_use, int& removed) {
  const std::string dir = domain_lock_dir();
  std::set<long> domains;
  for (const long port : ports_in_shm(-1)) {
    const long domain = domain_of_port(port);
    if (domain >= static_cast<long>(kFirstDomain) && domain <= static_cast<long>(kLastDomain))
      domains.insert(domain);
    else
      remove_port_if_stale(port, in_use, removed);
  }
  for (const long domain : domains) {
    const int fd = open_domain_lock(dir + "/" + std::to_string(domain) + ".lock");
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) domain_ports_free(static_cast<std::uint32_t>(domain), in_use, removed);
    close(fd);
  }
}

}  // namespace

int clean_stale_shm() {
  int removed = 0;
  ShmInUse in_use;
  clean_segments(in_use, removed);
  clean_pools(in_use, removed);
  clean_ports(in_use, removed);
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
  int claimed = 0, busy_shm = 0, failed = 0;
  std::string first_failure;
  ShmInUse in_use;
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
        ++claimed;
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
    if (!domain_ports_free(id, in_use, removed)) {
      ++busy_shm;
      close(fd);
      continue;
    }
    domain = id;
    return fd;
  }
  error = "no free DDS domain id in " + std::to_string(kFirstDomain) + "-" + std::to_string(kLastDomain) + ": " +
          std::to_string(claimed) + " in use by other hil runs, " + std::to_string(busy_shm) + " with Fast DDS ports in " +
          kShmDir + " in use or not yours to remove, " + std::to_string(failed) + " not claimable";
  if (!first_failure.empty()) error += " (first: " + first_failure + ")";
  if (failed > 0 && access(dir.c_str(), W_OK) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    error += "; you may not create lock files in " + dir + " (mode " + mode + ", owner uid " + std::to_string(st.st_uid) +
             "): its owner can run chmod 1777 " + dir + " (any hil run by its owner does)";
  }
  return -1;
}

int clean_domain_ports(std::uint32_t domain) {
  int removed = 0;
  ShmInUse in_use;
  domain_ports_free(domain, in_use, removed);
  return removed;
}

}  // namespace hil::launch

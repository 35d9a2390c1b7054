// One machine, several users, many runs: a second user runs a drill after root has run one
// (DDS domain claims work for every user), and runs leave nothing behind in /tmp or in
// /dev/shm, also a run killed with SIGKILL (its stale Fast DDS files are cleaned by the next).
//
// The "nothing left" checks run `hil` in a mount and network namespace of its own (unshare,
// as root): a private /tmp and /dev/shm (tmpfs) show exactly what the run leaves, and the
// private loopback keeps its DDS traffic apart from whatever else runs on the machine.
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "drill_util.hpp"
#include "required.hpp"

namespace fs = std::filesystem;

namespace {

using hil::test::read_json;
using hil::test::Result;

fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-machine", name); }

// `sh -c SCRIPT` with stdout and stderr.
Result sh(const std::string& script) {
  const std::string cmd = "sh -c '" + [&] {
    std::string q;
    for (char c : script) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q;
  }() + "' 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t got = 0;
  while ((got = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, got);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The lines of `out` between "BEGIN name" and "END name".
std::set<std::string> section(const std::string& out, const std::string& name) {
  std::set<std::string> lines;
  std::istringstream in(out);
  bool inside = false;
  for (std::string l; std::getline(in, l);) {
    if (l == "BEGIN " + name)
      inside = true;
    else if (l == "END " + name)
      inside = false;
    else if (inside && !l.empty())
      lines.insert(l);
  }
  return lines;
}

// Runs SCRIPT as root in new mount and network namespaces with /tmp and /dev/shm on fresh
// tmpfs and lo up; then lists what is left there (sections "tmp" and "shm").
Result in_private_namespace(const std::string& script) {
  return sh(
      "unshare --mount --net --propagation private sh -c '"
      "ip link set lo up && mount -t tmpfs -o mode=1777 tmpfs /tmp && mount -t tmpfs -o mode=1777 tmpfs /dev/shm "
      "|| { echo \"cannot set up the namespace\"; exit 99; }; "
      "( " +
      script +
      " ); echo \"script status $?\"; "
      "echo \"BEGIN tmp\"; ls -A /tmp; echo \"END tmp\"; echo \"BEGIN shm\"; ls -A /dev/shm; echo \"END shm\"'");
}

const std::string kHil = HIL_BINARY;

// Why the private namespace cannot be made here, or "" when it can. A build under /tmp or
// /dev/shm would be hidden by the namespace's fresh tmpfs ("hil: not found" otherwise).
std::string why_no_private_namespace() {
  for (const char* hidden : {"/tmp/", "/dev/shm/"}) {
    if (kHil.rfind(hidden, 0) == 0) {
      return "the build (" + kHil + ") is under " + hidden + ", which these checks cover with a fresh tmpfs: build elsewhere";
    }
  }
  if (geteuid() != 0 || sh("unshare --mount --net true").exit_code != 0) {
    return "needs root (unshare --mount --net) for a private /tmp and /dev/shm";
  }
  return "";
}

}  // namespace

TEST(NothingLeftBehind, SilDrillsLeaveNothingInTmpOrDevShm) {
  if (const std::string why = why_no_private_namespace(); !why.empty()) HIL_SKIP_UNLESS_REQUIRED("HIL_NETNS_REQUIRED", why);
  // The default drill, and one whose controller is killed (SIGKILL) and restarted.
  const Result r =
      in_private_namespace(kHil + " drill --sil --expect recovered --run-dir /tmp/run >/tmp/run.out 2>&1 && " + kHil +
                           " drill tilt-hex-controller-kill --sil --run-dir /tmp/run-kill >>/tmp/run.out 2>&1; "
                           "s=$?; cat /tmp/run.out; rm -f /tmp/run.out; exit $s");
  ASSERT_NE(r.out.find("script status 0"), std::string::npos) << r.out;
  // Left in /tmp: the run directories asked for and the DDS domain claims (one lock file per
  // domain id used, shared by every run and every user of the machine); nothing else.
  EXPECT_EQ(section(r.out, "tmp"), (std::set<std::string>{"run", "run-kill", "hil-dds-domains"})) << r.out;
  EXPECT_EQ(section(r.out, "shm"), std::set<std::string>{}) << r.out;
}

TEST(NothingLeftBehind, RunKilledWithSigkillLeavesNoStaleSegmentForTheNextRun) {
  if (const std::string why = why_no_private_namespace(); !why.empty()) HIL_SKIP_UNLESS_REQUIRED("HIL_NETNS_REQUIRED", why);
  // hil and its nodes (they die with it) killed with SIGKILL mid-flight, then a drill.
  const Result r = in_private_namespace(
      kHil +
      " fly tilt-hex --manoeuvre hover --duration 600 --quiet --run-dir /tmp/killed >/dev/null 2>&1 & pid=$!; "
      "sleep 8; kill -KILL $pid; wait $pid; sleep 1; "
      "echo \"BEGIN killed\"; ls -A /dev/shm; echo \"END killed\"; " +
      kHil +
      " drill --sil --expect recovered --run-dir /tmp/run >/tmp/run.out 2>&1; s=$?; cat /tmp/run.out; rm -f /tmp/run.out; exit "
      "$s");
  ASSERT_NE(r.out.find("script status 0"), std::string::npos) << r.out;
  // The kill did leave Fast DDS files (so the test tests something) ...
  const auto killed = section(r.out, "killed");
  EXPECT_GE(killed.size(), 2u) << r.out;
  // ... which the next run removed.
  EXPECT_NE(r.out.find("stale Fast DDS files from /dev/shm"), std::string::npos) << r.out;
  EXPECT_EQ(section(r.out, "shm"), std::set<std::string>{}) << r.out;
  EXPECT_EQ(section(r.out, "tmp"), (std::set<std::string>{"run", "killed", "hil-dds-domains"})) << r.out;
}

// Nodes started by hand (`hil node`, docs/multi-host.md) have no launcher to clean up after
// them. Three controllers, each SIGKILLed 2 s after it started: on the run's domain, on a
// domain hil never claims (--domain 203) and on another (--domain 204). Each next `hil node`,
// and then a drill, removes what the kill before it left as it starts, young as those files
// are, and the drill leaves /dev/shm empty.
TEST(NothingLeftBehind, HilNodesKilledWithSigkillLeaveNothingForTheNextNodeOrRun) {
  if (const std::string why = why_no_private_namespace(); !why.empty()) HIL_SKIP_UNLESS_REQUIRED("HIL_NETNS_REQUIRED", why);
  auto killed_after_2s = [&](const std::string& args, int n) {
    const std::string k = std::to_string(n);
    return kHil + " node controller --config /tmp/src/config.yaml" + args + " >/tmp/n.out 2>&1 & p=$!; sleep 2; kill -KILL $p; " +
           "wait $p; echo \"BEGIN out" + k + "\"; cat /tmp/n.out; echo \"END out" + k + "\"; echo \"BEGIN killed" + k +
           "\"; ls -A /dev/shm; echo \"END killed" + k + "\"; ";
  };
  const Result r = in_private_namespace(
      kHil + " fly tilt-hex --manoeuvre hover --duration 0.5 --quiet --run-dir /tmp/src >/dev/null 2>&1 || exit 98; " +
      killed_after_2s("", 1) + killed_after_2s(" --domain 203", 2) + killed_after_2s(" --domain 204", 3) + kHil +
      " drill --sil --expect recovered --run-dir /tmp/run >/tmp/run.out 2>&1; s=$?; echo \"BEGIN drill\"; cat /tmp/run.out; "
      "echo \"END drill\"; rm -f /tmp/run.out /tmp/n.out; exit $s");
  ASSERT_NE(r.out.find("script status 0"), std::string::npos) << r.out;
  const auto removed = [](std::size_t n) { return "removed " + std::to_string(n) + " stale Fast DDS files from /dev/shm"; };
  const auto has_line = [](const std::set<std::string>& lines, const std::string& text) {
    return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(text) != std::string::npos; });
  };
  for (int k = 1; k <= 3; ++k) {
    // Each kill left a segment, its lock and ports (so that the test tests something) ...
    const auto killed = section(r.out, "killed" + std::to_string(k));
    EXPECT_GE(killed.size(), 3u) << k << "\n" << r.out;
    // ... which the next node, or the drill, removed before it started.
    const std::string next = k < 3 ? "out" + std::to_string(k + 1) : "drill";
    EXPECT_TRUE(has_line(section(r.out, next), removed(killed.size()))) << next << " after kill " << k << "\n" << r.out;
  }
  const auto killed2 = section(r.out, "killed2");
  EXPECT_TRUE(std::any_of(killed2.begin(), killed2.end(), [](const std::string& f) {
    const std::string prefix = "fastrtps_port";  // RTPS ports of domain d: 7400 + 250 d + an offset below 250
    return f.rfind(prefix, 0) == 0 && (std::atol(f.c_str() + prefix.size()) - 7400) / 250 == 203;
  })) << r.out;
  EXPECT_EQ(section(r.out, "shm"), std::set<std::string>{}) << r.out;
  EXPECT_EQ(section(r.out, "tmp"), (std::set<std::string>{"src", "run", "hil-dds-domains"})) << r.out;
}

// A user account made for the test, removed with its files at the end.
class TestUser {
 public:
  explicit TestUser(const fs::path& home) : name_("hiltest" + std::to_string(getpid())), home_(home) {
    const Result r = sh("useradd --no-create-home --home-dir '" + home.string() + "' --shell /bin/sh --user-group " + name_);
    ok_ = r.exit_code == 0;
    error_ = r.out;
    if (!ok_) return;
    fs::create_directories(home);
    sh("chown " + name_ + ":" + name_ + " '" + home.string() + "' && chmod 700 '" + home.string() + "'");
  }
  ~TestUser() {
    if (!ok_) return;
    std::error_code ec;
    fs::remove_all(home_, ec);
    sh("userdel " + name_);
  }
  TestUser(const TestUser&) = delete;
  TestUser& operator=(const TestUser&) = delete;
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  const std::string& name() const { return name_; }
  // `sh -c SCRIPT` as this user, in its home, with an environment of its own.
  Result run(const std::string& script) const {
    return sh("cd '" + home_.string() + "' && runuser -u " + name_ + " -- env -i PATH=/usr/local/bin:/usr/bin:/bin HOME='" +
              home_.string() + "' USER=" + name_ + " LOGNAME=" + name_ + " sh -c \"" + script + "\"");
  }

 private:
  std::string name_;
  fs::path home_;
  bool ok_ = false;
  std::string error_;
};

namespace {

// A copy of root's build that another user may read, in `dir`: hil and its nodes (bin/, found
// beside hil) and the shipped data hil reads through $HIL_HOME. Root's own clone may be closed
// to others: the README's `git clone` as root puts it under /root (mode 0700).
fs::path readable_copy_of_the_build(const fs::path& dir) {
  fs::create_directories(dir / "bin");
  for (const auto& e : fs::directory_iterator(fs::path(kHil).parent_path())) {
    const std::string name = e.path().filename().string();
    if (name == "hil" || name.rfind("hil-", 0) == 0) fs::copy_file(e.path(), dir / "bin" / name);
  }
  for (const char* data : {"airframes", "drills", "dds", "idl"})
    fs::copy(fs::path(HIL_SOURCE_DIR) / data, dir / data, fs::copy_options::recursive);
  sh("chmod -R a+rX '" + dir.string() + "' && chmod a+x '" + dir.parent_path().string() + "'");
  return dir;
}

}  // namespace

TEST(MultiUser, SecondUserRunsASilDrillAfterRoot) {
  if (geteuid() != 0) {
    HIL_SKIP_UNLESS_REQUIRED("HIL_SECOND_USER_REQUIRED",
                             "needs root: creates a second user (useradd) and runs hil as that user (runuser)");
  }
  // Root first: this creates (or keeps) the shared DDS domain claims in /tmp.
  const fs::path root_run = fresh_dir("root-run");
  hil::test::run_drill("--sil --expect recovered", root_run);

  const fs::path dir = "/tmp/hil-dds-domains";
  struct stat st {};
  ASSERT_EQ(stat(dir.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 01777u) << "the DDS domain claims must be open to every user";
  for (const auto& e : fs::directory_iterator(dir)) {
    struct stat f {};
    ASSERT_EQ(stat(e.path().c_str(), &f), 0);
    EXPECT_EQ(f.st_mode & 0444, 0444u) << e.path() << ": every user must be able to open it to lock it";
  }

  // The second user: its own HOME and run directory; a build it may read (root's copied), and
  // root's DDS domain claims.
  const fs::path build = readable_copy_of_the_build(hil::test::scratch_dir("hil-machine") / "build");
  const TestUser user(hil::test::scratch_dir("hil-machine") / "home");
  ASSERT_TRUE(user.ok()) << user.error();
  const std::string hil = "HIL_HOME=" + build.string() + " " + (build / "bin" / "hil").string();
  const Result can_read = user.run("test -x " + (build / "bin" / "hil").string() + " && test -r " + build.string() +
                                   "/drills/tilt-hex-rotor1.yaml");
  ASSERT_EQ(can_read.exit_code, 0) << "the copy " << build << " of the build is not readable by " << user.name() << ": "
                                   << can_read.out;
  const Result r = user.run(hil + " drill --sil --expect recovered --run-dir run; echo status=\\$?");
  EXPECT_NE(r.out.find("status=0"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("no free DDS domain"), std::string::npos) << r.out;
  const fs::path home = hil::test::scratch_dir("hil-machine") / "home";
  const auto report = read_json(home / "run" / "report.json");
  EXPECT_EQ(report["verdict"], "recovered") << report.dump(2);
  // Run by the user: its files are its own.
  struct stat rs {};
  ASSERT_EQ(stat((home / "run" / "report.json").c_str(), &rs), 0);
  EXPECT_EQ(rs.st_uid, getpwnam(user.name().c_str())->pw_uid);
}

// A run spread over hosts (issue 16): three network namespaces joined by veth pairs on a
// bridge stand for a plant workstation (a: the launcher and the plant), a flight computer
// (b: the controller) and a ground-station PC (c), each with the shipped network profile
// (dds/network_profile.xml) edited as a user would, UDP only, so every sample crosses the
// links. The nodes on b and c are started by hand with `hil node`.
// Addresses: 10.201.0.1-3/24, inside these namespaces only.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "netns_util.hpp"
#include "scratch_dir.hpp"
#include "test_util.hpp"
#include "required.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hil::test::Netns;
using hil::test::Result;
using hil::test::run_hil;

namespace {

fs::path scratch() { return hil::test::scratch_dir("hil-multihost"); }
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-multihost", name); }

// The shipped template for host N (1-3): its own address where the template has 192.0.2.1,
// and the three hosts as the initial peers.
fs::path profile_for(int n) {
  std::string xml = hil::test::read_text(fs::path(HIL_SOURCE_DIR) / "dds" / "network_profile.xml");
  const auto peers_at = xml.find("<initialPeersList>"), peers_end = xml.find("</initialPeersList>");
  std::string head = xml.substr(0, peers_at), peers = xml.substr(peers_at, peers_end - peers_at), tail = xml.substr(peers_end);
  auto replace_all = [](std::string& s, const std::string& from, const std::string& to) {
    for (std::size_t at; (at = s.find(from)) != std::string::npos;) s.replace(at, from.size(), to);
  };
  replace_all(head, "192.0.2.1", "10.201.0." + std::to_string(n));
  for (int k = 1; k <= 3; ++k) replace_all(peers, "192.0.2." + std::to_string(k), "10.201.0." + std::to_string(k));
  const fs::path p = scratch() / ("host" + std::to_string(n) + ".xml");
  std::ofstream(p) << head << peers << tail;
  return p;
}

// Hosts a, b, c: a holds the bridge (and 10.201.0.1), b and c hang on it by a veth each.
struct Rig {
  Netns a{"a"}, b{"b"}, c{"c"};
  bool up = false;
  Rig() {
    up = a.ok() && b.ok() && c.ok() && a.run("link add br0 type bridge") == 0 && a.run("addr add 10.201.0.1/24 dev br0") == 0 &&
         a.run("link set br0 up") == 0;
    int n = 2;
    for (Netns* host : {&b, &c}) {
      const std::string end = "p" + std::to_string(n);
      up = up && a.run("link add " + end + " type veth peer name eth0 netns " + host->name()) == 0 &&
           a.run("link set " + end + " master br0") == 0 && a.run("link set " + end + " up") == 0 &&
           host->run("addr add 10.201.0." + std::to_string(n) + "/24 dev eth0") == 0 && host->run("link set eth0 up") == 0;
      ++n;
    }
  }
};

// Packets received so far on `iface` inside `host` (/proc/net/dev there).
long packets_received(const Netns& host, const std::string& iface) {
  FILE* p = popen(host.exec("cat /proc/net/dev").c_str(), "r");
  long packets = -1;
  char line[512];
  while (p != nullptr && std::fgets(line, sizeof line, p) != nullptr) {
    std::string l(line);
    const auto colon = l.find(':');
    if (colon == std::string::npos || l.substr(l.find_first_not_of(' '), colon - l.find_first_not_of(' ')) != iface) continue;
    long bytes = 0;
    std::sscanf(l.c_str() + colon + 1, "%ld %ld", &bytes, &packets);
  }
  if (p != nullptr) pclose(p);
  return packets;
}

// The hover spread over a, b and c; returns the run directory.
fs::path fly_spread(Rig& rig, const std::string& name, const std::string& extra) {
  const fs::path dir = fresh_dir(name);
  const std::string fly = rig.a.exec(std::string(HIL_BINARY) + " fly tilt-hex --manoeuvre hover --duration 10 --quiet --run-dir " +
                                     dir.string() + " --remote controller,ground_station --profile " + profile_for(1).string() +
                                     extra + " > " + dir.string() + ".out 2>&1");
  int fly_status = -1;
  std::thread launcher([&] { fly_status = std::system(fly.c_str()); });
  const auto end = std::chrono::steady_clock::now() + 30s;
  while (!fs::exists(dir / "config.yaml") && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(20ms);
  std::this_thread::sleep_for(100ms);  // written whole
  auto node = [&](const Netns& host, const char* node, int n) {
    return host.exec(std::string(HIL_BINARY) + " node " + node + " --config " + (dir / "config.yaml").string() +
                     " --profile " + profile_for(n).string() + " > " + (dir / (std::string(node) + ".out")).string() + " 2>&1");
  };
  int gs_status = -1, ctl_status = -1;
  std::thread gs([&] { gs_status = std::system(node(rig.c, "ground_station", 3).c_str()); });
  std::thread ctl([&] { ctl_status = std::system(node(rig.b, "controller", 2).c_str()); });
  launcher.join();
  ctl.join();
  gs.join();
  EXPECT_EQ(fly_status, 0) << hil::test::read_text(dir.string() + ".out");
  EXPECT_EQ(ctl_status, 0) << hil::test::read_text(dir / "controller.out");
  EXPECT_EQ(gs_status, 0) << hil::test::read_text(dir / "ground_station.out");
  return dir;
}

}  // namespace

TEST(MultiHost, PlantControllerAndGroundStationOnThreeHostsRecordTheSingleHostLog) {
  if (!Netns::available()) HIL_SKIP_UNLESS_REQUIRED("HIL_NETNS_REQUIRED", "no network namespaces here (needs root with CAP_SYS_ADMIN)");
  const fs::path single = fresh_dir("single");
  const Result s = run_hil("fly tilt-hex --manoeuvre hover --duration 10 --quiet --run-dir " + single.string());
  ASSERT_EQ(s.exit_code, 0) << s.out;
  Rig rig;
  ASSERT_TRUE(rig.up) << "could not make the three namespaces and their links";

  const long before = packets_received(rig.b, "eth0");
  const fs::path spread = fly_spread(rig, "spread", "");
  // The controller's traffic crossed its link: a sample every 2 ms at least, for 10 s.
  EXPECT_GT(packets_received(rig.b, "eth0") - before, 5000) << "the controller's host received almost nothing on eth0";
  // The security directory every host holds a copy of (here: the same files).
  const fs::path security = scratch() / "security";
  const Result init = run_hil("security init " + security.string() + " --days 2");
  ASSERT_EQ(init.exit_code, 0) << init.out;
  const fs::path secure = fly_spread(rig, "spread-secure", " --secure --security-dir " + security.string());

  for (const char* topic : {"hil/vehicle_state", "hil/rotor_command", "hil/state_measurement"}) {
    const std::string expected = hil::test::lockstep_records(single, topic);
    EXPECT_GT(expected.size(), 1000u) << topic;
    EXPECT_TRUE(hil::test::lockstep_records(spread, topic) == expected) << topic << ": the spread run differs from the single-host one";
    EXPECT_TRUE(hil::test::lockstep_records(secure, topic) == expected) << topic << ": the secure spread run differs from the single-host one";
  }
  EXPECT_NE(hil::test::read_text(spread / "controller.out").find("hil node: controller"), std::string::npos);
}

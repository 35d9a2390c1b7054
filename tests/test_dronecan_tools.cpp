// The bus open to the field's tools (issue 27): pydronecan (PyPI `dronecan`, pinned in
// tests/python-requirements.txt; the stack the DroneCAN GUI tool is built on), in the vcan
// sandbox, as a user's master beside the virtual ESCs in real time and as a node monitor on
// the bus of a lockstep HIL run. The scripts (tests/dronecan/) only observe and write JSON;
// what they saw is judged here against the DSDL and docs/dronecan.md.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "test_util.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
const std::string kScripts = std::string(HIL_SOURCE_DIR) + "/tests/dronecan";

fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-dronecan", name); }

// `sh -c INNER` in the vcan sandbox; its output, and its exit status in `rc`.
std::string in_sandbox(const std::string& inner, int& rc) {
  const std::string cmd = std::string(HIL_SOURCE_DIR) + "/sandbox/run-in-vcan-sandbox --timeout 300 -- sh -c '" + inner + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  if (p == nullptr) return out;
  char buf[4096];
  for (size_t got; (got = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, got);
  const int status = pclose(p);
  rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return json();
  return json::parse(in, nullptr, false);
}

bool have_pydronecan() { return fs::exists(HIL_PYTHON); }

// The six ESCs of the Tilt-Hex in one process, in real time, with no plant: what a user
// starts to try a flight controller (or a script) against them.
fs::path write_esc_config(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream c(dir / "config.yaml");
  c << "airframe: " << HIL_SOURCE_DIR << "/airframes/tilt-hex.yaml\n"
    << "run_dir: " << dir.string() << "\ndomain_id: 217\ntime_mode: realtime\nwiring: hil\nduration_s: 60\n";
  return dir / "config.yaml";
}
}  // namespace

TEST(PyDroneCan, MasterUsesTheVirtualEscsAsAnApPeriphEsc) {
  ASSERT_TRUE(have_pydronecan()) << HIL_PYTHON << " missing: `./hil test` makes build/pyenv with pydronecan";
  const fs::path dir = fresh_dir("master");
  const fs::path cfg = write_esc_config(dir);
  const std::string esc = (fs::path(HIL_BINARY).parent_path() / "hil-virtual-esc").string();
  const std::string inner = esc + " --all-rotors --run-config " + cfg.string() + " > " + (dir / "escs.log").string() +
                            " 2>&1 & e=$!; sleep 1; " + HIL_PYTHON + " " + kScripts + "/esc_master.py --iface vcan0 --node-id 100" +
                            " --escs 20 21 22 23 24 25 --out " + (dir / "master.json").string() +
                            "; rc=$?; kill -INT $e; wait $e; exit $rc";
  int rc = -1;
  const std::string out = in_sandbox(inner, rc);
  ASSERT_EQ(rc, 0) << out;
  const json r = read_json(dir / "master.json");
  ASSERT_TRUE(r.is_object()) << out;
  SCOPED_TRACE(r.dump(1));

  // The node monitor: every ESC with its node info; unique ids distinct, none all zero
  // (uavcan.protocol.HardwareVersion: "All zeros is not a valid UID").
  std::set<std::string> uids;
  for (int id = 20; id <= 25; ++id) {
    const json& n = r["nodes"][std::to_string(id)];
    ASSERT_TRUE(n.is_object()) << "node " << id << " not in the monitor";
    EXPECT_EQ(n["health"], 0) << id;
    EXPECT_EQ(n["mode"], "OPERATIONAL") << id;
    ASSERT_TRUE(n["name"].is_string()) << "no GetNodeInfo answer from node " << id;
    EXPECT_FALSE(n["name"].get<std::string>().empty());
    EXPECT_NE(n["unique_id"], std::string(32, '0')) << id;
    uids.insert(n["unique_id"].get<std::string>());
  }
  EXPECT_EQ(uids.size(), 6u) << "unique ids not distinct";

  // No command yet: an ESC outputs nothing until commanded (as AP_Periph); Status at 100 Hz
  // each, as the master counts them (in the sandbox about 97 Hz: a grid point the ESC's
  // process was not run for has no Status of its own, and the ESC counts those). The skipped
  // share bounds a broken grid, not the sandbox's scheduling: one stall of the ESCs' process
  // in a full suite beside another sandbox skipped 47 points of each ESC (3.5-5.4 %).
  for (int id = 20; id <= 25; ++id) {
    EXPECT_EQ(r["rpm_without_command"][std::to_string(id)], json::array({0})) << id;
    EXPECT_NEAR(r["status_rate_hz"][std::to_string(id)].get<double>(), 100.0, 6.0) << id;
    const json e = read_json(dir / ("esc" + std::to_string(id - 19) + "_stats.json"));
    ASSERT_TRUE(e.is_object()) << "no stats of the ESC of node " << id;
    const double sent = e["status_sent"].get<double>(), skipped = e["status_skipped"].get<double>();
    EXPECT_LT(skipped, 0.2 * sent) << "node " << id << ": " << e.dump();
    std::cout << "node " << id << ": " << sent << " Status sent, " << skipped << " grid points skipped, "
              << r["status_rate_hz"][std::to_string(id)] << " Hz seen by the master\n";
  }

  // The parameter list by index until the empty answer, as docs/dronecan.md lists it.
  const json& p = r["params"];
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(r["param_list_end"], "empty name");
  const char* names[] = {"esc_index", "node_id", "command_timeout_ms", "status_rate_hz", "status_extended_rate_hz"};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(p[i]["name"], names[i]);
  EXPECT_EQ(p[0]["value"], 0);  // node 20 is esc_index 0
  EXPECT_EQ(p[0]["type"], "integer_value");
  EXPECT_EQ(p[1]["value"], 20);
  EXPECT_EQ(p[2]["value"], 200);  // the 200 ms command timeout
  EXPECT_EQ(p[2]["default"], 200);
  EXPECT_EQ(p[3]["type"], "real_value");
  EXPECT_FLOAT_EQ(p[3]["value"].get<float>(), 100.0f);
  EXPECT_LE(p[3]["min"].get<double>(), 100.0);
  EXPECT_GE(p[3]["max"].get<double>(), 100.0);

  // One value changed, read back, and seen to take effect; a value out of range is refused
  // with the value unchanged in the answer.
  EXPECT_FLOAT_EQ(r["set_status_rate"]["value"].get<float>(), 50.0f);
  EXPECT_FLOAT_EQ(r["read_back_status_rate"]["value"].get<float>(), 50.0f);
  EXPECT_EQ(r["set_out_of_range"]["value"], 1);
  EXPECT_NEAR(r["status_rate_after_set_hz"]["21"].get<double>(), 50.0, 3.0);
  EXPECT_NEAR(r["status_rate_after_set_hz"]["20"].get<double>(), 100.0, 5.0);

  // Its RPMCommand followed within 2 %, and the stop by the command timeout.
  for (int id = 20; id <= 25; ++id) {
    const json& m = r["command"]["mean_rpm_last_s"][std::to_string(id)];
    ASSERT_TRUE(m.is_number()) << id;
    EXPECT_NEAR(m.get<double>(), 3000.0, 60.0) << id;
    EXPECT_LT(r["after_stop"][std::to_string(id)]["last_rpm"].get<int>(), 30) << id;
  }

  // Save, RestartNode (a wrong magic refused): INITIALIZATION with the uptime from 0, then
  // OPERATIONAL, the saved value kept.
  const json& s = r["restart"];
  EXPECT_EQ(s["set"]["value"], 500);
  EXPECT_EQ(s["save_ok"], true);
  EXPECT_EQ(s["wrong_magic_ok"], false);
  EXPECT_EQ(s["restart_ok"], true);
  const json& ns = s["node_status_after"];
  ASSERT_GE(ns.size(), 2u);
  EXPECT_EQ(ns[0]["mode"], "INITIALIZATION");
  EXPECT_EQ(ns[0]["uptime_sec"], 0);
  EXPECT_EQ(ns.back()["mode"], "OPERATIONAL");
  EXPECT_EQ(s["after_restart"]["value"], 500);
  EXPECT_EQ(r["receive_error_count"], 0);
  EXPECT_EQ(r["kernel_drops"], 0);  // the script's socket kept up (tests/dronecan/esc_master.py)
}

// The node list a user's GUI tool shows on the bus of a lockstep HIL flight: the bridge and
// every ESC, healthy, every Status decoded; the bridge names the extra node in its summary.
TEST(PyDroneCan, NodeMonitorOnALockstepHilRunSeesEveryNodeHealthy) {
  ASSERT_TRUE(have_pydronecan()) << HIL_PYTHON << " missing: `./hil test` makes build/pyenv with pydronecan";
  const fs::path dir = fresh_dir("monitor");
  fs::create_directories(dir);
  const fs::path ready = dir / "monitor.ready";
  const std::string inner = std::string(HIL_PYTHON) + " " + kScripts + "/bus_monitor.py --iface vcan0 --node-id 101 --seconds 240" +
                            " --quiet-s 3 --ready " + ready.string() + " --out " + (dir / "monitor.json").string() +
                            " & m=$!; while [ ! -f " + ready.string() + " ]; do sleep 0.2; done; " + HIL_BINARY +
                            " fly tilt-hex --manoeuvre hover --duration 3 --hil --quiet --run-dir " + (dir / "run").string() +
                            "; rc=$?; wait $m; exit $rc";
  int rc = -1;
  const std::string out = in_sandbox(inner, rc);
  ASSERT_EQ(rc, 0) << out;
  const json r = read_json(dir / "monitor.json");
  ASSERT_TRUE(r.is_object()) << out;
  SCOPED_TRACE(r.dump(1));
  for (int id : {10, 20, 21, 22, 23, 24, 25}) {
    const json& n = r["nodes"][std::to_string(id)];
    ASSERT_TRUE(n.is_object()) << "node " << id << " not seen";
    EXPECT_EQ(n["health"], 0) << id;
    EXPECT_TRUE(n["name"].is_string()) << "no node info from " << id;
    if (id != 10) {
      // 3 s at 100 Hz: 300 sent, and every one decoded. The bus runs faster than real time in
      // lockstep; the script's large receive queue keeps what it has not read yet.
      EXPECT_GE(r["status_transfers"][std::to_string(id)].get<int>(), 300) << id;
    }
  }
  EXPECT_EQ(r["receive_error_count"], 0);
  EXPECT_EQ(r["kernel_drops"], 0);
  const json s = read_json(dir / "run" / "summary.json");
  EXPECT_LT(s["final_position_error_m"].get<double>(), 0.05) << s.dump(1);
  bool named = false;
  for (const json& o : s["can"]["other_nodes"]) named |= o["node_id"] == 101 && o["request_frames"].get<int>() > 0;
  EXPECT_TRUE(named) << s["can"].dump(1);
}

namespace {
// The columns of `hil log export` CSV rows, by header name.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  if (!std::getline(in, line)) return rows;
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string cell; std::getline(s, cell, ',') && k < header.size(); ++k) row[header[k]] = cell;
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

// A real or foreign ESC on the bus (issue 27): rotor 1's ESC is a pydronecan script (its own
// motor, 20 ms time constant, reporting 16 V and 300 K where ours report the airframe's
// battery and 298.25 K); `--foreign-escs 1` starts no virtual ESC for it. Our bridge finds
// it by GetNodeInfo and commands it; the plant flies rotor 1 on the esc.Status it sends.
// Real time in the sandbox's one CPU is mostly not held (the run then ends "real time not
// held", exit status 3; Realtime.RealTimeHilInTheSandbox...): the flight is not the point,
// the protocol is.
TEST(PyDroneCan, ForeignEscIsCommandedByTheBridgeAndItsRotorFlownOnItsTelemetry) {
  ASSERT_TRUE(have_pydronecan()) << HIL_PYTHON << " missing: `./hil test` makes build/pyenv with pydronecan";
  const fs::path dir = fresh_dir("foreign-esc");
  fs::create_directories(dir);
  const fs::path ready = dir / "esc.ready", run = dir / "run";
  const std::string inner = std::string(HIL_PYTHON) + " " + kScripts + "/foreign_esc.py --iface vcan0 --node-id 20 --esc-index 0" +
                            " --ready " + ready.string() + " --out " + (dir / "esc.json").string() + " & m=$!; while [ ! -f " +
                            ready.string() + " ]; do sleep 0.2; done; " + HIL_BINARY +
                            " fly tilt-hex --manoeuvre hover --duration 3 --hil --realtime --realtime-anyway --foreign-escs 1" +
                            " --quiet --run-dir " + run.string() + "; rc=$?; wait $m; exit $rc";
  int rc = -1;
  const std::string out = in_sandbox(inner, rc);
  EXPECT_TRUE(rc == 0 || rc == 3) << out;  // 3: real time not held (the sandbox)
  const json e = read_json(dir / "esc.json");
  ASSERT_TRUE(e.is_object()) << out;
  SCOPED_TRACE(e.dump());
  // The bridge asked who it is, and commanded it: node 10 only, about hover speed (the
  // Tilt-Hex hovers near 3800 rpm).
  EXPECT_GE(e["node_info_requests"].get<int>(), 1);
  EXPECT_EQ(e["sources"], json::array({10}));
  EXPECT_GT(e["commands"].get<int>(), 10);
  EXPECT_GT(e["max_cmd_rpm"].get<double>(), 2000.0);
  // pydronecan reassembles every transfer it was sent; a frame its socket dropped (the
  // script unscheduled in the sandbox's one CPU) would show as a toggle-bit error here, so the
  // drops are counted apart: none with the script's 32 MiB receive queue.
  EXPECT_EQ(e["kernel_drops"], 0);
  EXPECT_TRUE(e["errors"].empty());
  // No virtual ESC of ours stood in for it: the group served the other five.
  EXPECT_FALSE(fs::exists(run / "esc1_stats.json"));
  EXPECT_EQ(read_json(run / "escs_stats.json")["escs"], 5);
  // The plant flew rotor 1 on its reports.
  const json plant = read_json(run / "plant_stats.json");
  ASSERT_TRUE(plant["rotors_on_telemetry"].is_array()) << plant.dump(1) << hil::test::node_logs(run);
  EXPECT_EQ(plant["rotors_on_telemetry"][0]["rotor"], 1);
  EXPECT_GT(plant["rotors_on_telemetry"][0]["reports"].get<int>(), 5);
  EXPECT_EQ(plant["motor_wiring"][0]["connects"], 0);
  // The bridge decoded its Status: in the recorded telemetry rotor 1 is node 20 at 16 V and
  // 300 K (the script's), spinning once commanded; rotor 2 is ours. (Spinning in time needs
  // the script to keep up with the bus: it lets in only its commands and services; reading
  // every ESC's Status it fell 2 s behind and reported 0 rpm through the whole flight.)
  ASSERT_EQ(hil::test::run_hil("log export " + (run / "run.hlog").string() + " --topic hil/esc_telemetry --out " +
                               (dir / "tel.csv").string())
                .exit_code,
            0);
  int foreign = 0;
  double max_omega = 0.0;
  for (const auto& row : read_csv(dir / "tel.csv")) {
    if (row.at("rotor0_status_age_us") == "4294967295") continue;  // not heard yet
    EXPECT_EQ(row.at("rotor0_node_id"), "20");
    foreign += std::stod(row.at("rotor0_voltage_V")) == 16.0 && std::stod(row.at("rotor0_temperature_K")) == 300.0;
    EXPECT_NE(std::stod(row.at("rotor1_temperature_K")), 300.0);
    max_omega = std::max(max_omega, std::stod(row.at("rotor0_omega_radps")));
  }
  EXPECT_GT(foreign, 5);
  EXPECT_GT(max_omega, 100.0);
}

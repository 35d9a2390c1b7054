// The run configuration: what hil fly writes, every node reads back exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"

using namespace hil::config;

namespace {
std::string temp_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("hil-rc-" + std::to_string(getpid()) + "-" + name)).string();
}

std::string error_of(const std::string& text) {
  const std::string path = temp_file("bad.yaml");
  std::ofstream(path) << text;
  try {
    load_run_config(path);
  } catch (const ConfigError& e) {
    std::filesystem::remove(path);
    return e.what();
  }
  std::filesystem::remove(path);
  return "";
}

const char* kMinimal = "airframe: a.yaml\nrun_dir: /tmp/x\ndomain_id: 5\ntime_mode: lockstep\nduration_s: 3\n";
}  // namespace

TEST(RunConfig, SaveThenLoadGivesTheSameRun) {
  RunConfig c;
  c.airframe_path = "/abs/airframes/tilt-hex.yaml";
  c.manoeuvre = "reorient";
  c.run_dir = "/tmp/run";
  c.domain_id = 42;
  c.time_mode = TimeMode::kRealtime;
  c.duration_s = 12.5;
  c.seed = 99;
  c.p0_W_m = {1, 2, 3};
  c.q0_WB = Eigen::Quaterniond(Eigen::AngleAxisd(1.5533, Eigen::Vector3d::UnitX()));
  c.p_ref_W_m = {15, 10, 20};
  c.sensor_noise_scale = 0.0;
  c.ground_station = false;
  c.discovery_announcement_s = 0.5;
  c.security_dir = "/etc/hil-security";
  c.remote_nodes = {"controller", "ground_station"};
  c.wiring = Wiring::kHil;
  c.unwired_rotors = {1, 2};  // rotors 2 and 3
  c.foreign_escs = {0};       // rotor 1
  const std::string path = temp_file("rc.yaml");
  save_run_config(c, path);
  const RunConfig r = load_run_config(path);
  std::filesystem::remove(path);
  EXPECT_EQ(r.airframe_path, c.airframe_path);
  EXPECT_EQ(r.manoeuvre, "reorient");
  EXPECT_EQ(r.domain_id, 42u);
  EXPECT_EQ(r.time_mode, TimeMode::kRealtime);
  EXPECT_EQ(r.duration_s, 12.5);
  EXPECT_EQ(r.seed, 99u);
  EXPECT_EQ(r.p0_W_m, c.p0_W_m);
  EXPECT_TRUE(r.q0_WB.isApprox(c.q0_WB, 1e-15));  // 17 digits: exact round trip
  EXPECT_EQ(r.p_ref_W_m, c.p_ref_W_m);
  EXPECT_EQ(r.sensor_noise_scale, 0.0);
  EXPECT_FALSE(r.ground_station);
  EXPECT_EQ(r.discovery_announcement_s, 0.5);
  EXPECT_EQ(r.security_dir, "/etc/hil-security");
  EXPECT_EQ(r.remote_nodes, c.remote_nodes);
  EXPECT_EQ(r.unwired_rotors, c.unwired_rotors);
  EXPECT_EQ(r.foreign_escs, c.foreign_escs);
  EXPECT_TRUE(r.on_telemetry(0) && r.on_telemetry(1) && r.on_telemetry(2));
  EXPECT_FALSE(r.on_telemetry(3));
}

// ESCs not wired to the plant: HIL only, rotors 1-based and once each; a foreign ESC (not
// ours) runs on its own clock and cannot be faulted by the run.
// A drill's failsafe overrides reach every node as config.yaml's stop_opposite and
// failsafe_allocation, written as the drill file spells them and absent when not overridden.
TEST(RunConfig, FailsafeOverridesAreWrittenByNameAndOverrideTheAirframes) {
  RunConfig c;
  c.airframe_path = "/a.yaml";
  c.run_dir = "/tmp/x";
  const std::string path = temp_file("failsafe.yaml");
  save_run_config(c, path);
  std::string text((std::istreambuf_iterator<char>(std::ifstream(path).rdbuf())), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("stop_opposite"), std::string::npos) << text;
  EXPECT_EQ(text.find("failsafe_allocation"), std::string::npos) << text;
  hil::core::FailsafeConfig airframe;
  airframe.stop_opposite = hil::core::StopOpposite::kAlways;
  airframe.allocation = hil::core::AllocationMethod::kLimits;
  const hil::core::FailsafeConfig kept = failsafe_for(airframe, load_run_config(path));
  EXPECT_EQ(kept.stop_opposite, hil::core::StopOpposite::kAlways);
  EXPECT_EQ(kept.allocation, hil::core::AllocationMethod::kLimits);

  c.stop_opposite = hil::core::StopOpposite::kNever;
  c.failsafe_allocation = hil::core::AllocationMethod::kThesis;
  save_run_config(c, path);
  text.assign((std::istreambuf_iterator<char>(std::ifstream(path).rdbuf())), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\nstop_opposite: never\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nfailsafe_allocation: thesis\n"), std::string::npos) << text;
  const RunConfig r = load_run_config(path);
  std::filesystem::remove(path);
  EXPECT_EQ(r.stop_opposite, hil::core::StopOpposite::kNever);
  EXPECT_EQ(r.failsafe_allocation, hil::core::AllocationMethod::kThesis);
  const hil::core::FailsafeConfig overridden = failsafe_for(airframe, r);
  EXPECT_EQ(overridden.stop_opposite, hil::core::StopOpposite::kNever);
  EXPECT_EQ(overridden.allocation, hil::core::AllocationMethod::kThesis);
  EXPECT_NE(error_of(std::string(kMinimal) + "failsafe_allocation: lp\n")
                .find(":6: field 'failsafe_allocation': expected thesis or limits, got 'lp'"),
            std::string::npos);
}

TEST(RunConfig, UnwiredAndForeignEscsAreCheckedAtLoad) {
  const std::string hil = std::string(kMinimal) + "wiring: hil\n";
  std::string realtime = hil;
  realtime.replace(realtime.find("lockstep"), 8, "realtime");
  EXPECT_EQ(error_of(hil + "unwired_rotors: [1, 6]\n"), "");
  EXPECT_EQ(error_of(realtime + "foreign_escs: [2]\n"), "");
  EXPECT_NE(error_of(std::string(kMinimal) + "unwired_rotors: [1]\n").find("field 'unwired_rotors': applies to HIL runs only"),
            std::string::npos);
  EXPECT_NE(error_of(hil + "unwired_rotors: [0]\n").find("field 'unwired_rotors': rotor 0 does not exist"), std::string::npos)
      << error_of(hil + "unwired_rotors: [0]\n");
  EXPECT_NE(error_of(hil + "unwired_rotors: [2, 2]\n").find("rotor 2 is listed twice"), std::string::npos);
  EXPECT_NE(error_of(hil + "foreign_escs: [2]\n").find("field 'foreign_escs': foreign ESCs run on their own clock"),
            std::string::npos)
      << error_of(hil + "foreign_escs: [2]\n");
  const std::string fault = "faults:\n  - {at_s: 1, kind: rotor_fail, rotors: [2]}\n";
  EXPECT_NE(error_of(realtime + "foreign_escs: [2]\n" + fault)
                .find("rotor_fail on rotor 2: its ESC is foreign (foreign_escs): the run cannot carry the fault out"),
            std::string::npos)
      << error_of(realtime + "foreign_escs: [2]\n" + fault);
  EXPECT_EQ(error_of(realtime + "foreign_escs: [3]\n" + fault), "");
}

TEST(RunConfig, BadValuesNameTheFieldAndLine) {
  EXPECT_EQ(error_of(kMinimal), "");
  EXPECT_NE(error_of(std::string(kMinimal) + "control_rate_hz: 500\nphysics_rate_hz: 1200\n")
                .find("field 'physics_rate_hz': must be >= 1000 Hz and a whole multiple of control_rate_hz, got 1200"),
            std::string::npos);
  std::string text = kMinimal;
  text.replace(text.find("lockstep"), 8, "fast");
  EXPECT_NE(error_of(text).find(":4: field 'time_mode': expected lockstep or realtime, got 'fast'"), std::string::npos);
  text = kMinimal;
  text.replace(text.find("domain_id: 5"), 12, "domain_id: 300");
  EXPECT_NE(error_of(text).find("field 'domain_id': DDS domain id must be a whole number 0-232, got 300"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "q0_WB: [2, 0, 0, 0]\n").find("unit norm"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "colour: red\n").find("field 'colour': unknown key"), std::string::npos);
  EXPECT_NE(error_of("airframe: [\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "discovery_announcement_s: 0\n")
                .find(":6: field 'discovery_announcement_s': must be in [0.05, 60] s"),
            std::string::npos)
      << error_of(std::string(kMinimal) + "discovery_announcement_s: 0\n");
  EXPECT_EQ(error_of(std::string(kMinimal) + "motor_wiring: tcp:10.200.0.1:7390\n"), "");
  for (const char* bad : {"tcp:10.200.0.1:0", "tcp:10.200.0.1:70000", "unix", "tcp:host:7390"}) {
    EXPECT_NE(error_of(std::string(kMinimal) + "motor_wiring: " + bad + "\n")
                  .find("field 'motor_wiring': must be tcp:ADDR:PORT (an IPv4 address, port 1-65535), or absent for the "
                        "run's Unix socket, got '" + std::string(bad) + "'"),
              std::string::npos)
        << error_of(std::string(kMinimal) + "motor_wiring: " + bad + "\n");
  }
  EXPECT_NE(error_of(std::string(kMinimal) + "security_dir: hil-security\n")
                .find("field 'security_dir': must be an absolute path (a directory made by `hil security init`)"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "remote_nodes: [controller, plant]\n")
                .find("field 'remote_nodes': entry 2: 'plant' is not controller, can_bridge or ground_station"),
            std::string::npos)
      << error_of(std::string(kMinimal) + "remote_nodes: [controller, plant]\n");
}

TEST(RunConfig, ControllerSectionOfTheAirframeFile) {
  const auto af = load_airframe_text(R"(mass_kg: 1.5
inertia_kgm2: [0.02, 0.02, 0.04]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}
generator: {type: hexarotor, alpha_deg: 10, beta_deg: 20, arm_length_m: 0.3}
controller: {k_p: 2.0, k_R: [1, 2, 3], law: static_hover}
)",
                                     "c.yaml");
  EXPECT_EQ(af.controller.gains.k_p, Eigen::Vector3d::Constant(2.0));
  EXPECT_EQ(af.controller.gains.k_R, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(af.controller.law, hil::core::ControlLawChoice::kStaticHover);
  EXPECT_GT(af.controller.gains.k_v.x(), 0.0);  // defaults for what is not given
  EXPECT_THROW(load_airframe_text(R"(mass_kg: 1.5
inertia_kgm2: [0.02, 0.02, 0.04]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}
generator: {type: hexarotor, arm_length_m: 0.3}
controller: {k_p: -1}
)",
                                  "c.yaml"),
               ConfigError);
}

// The fault table (fault_kind.hpp) drives the YAML: every kind is read with exactly its keys
// and written back the same, whatever its position in the table; a rotor fault names what it
// does to the motor, and the failure flag raised reports it back (HIL's fault events).
TEST(FaultTable, EveryKindIsReadWithItsKeysAndWrittenBack) {
  for (const FaultKindInfo& k : kFaultKinds) {
    std::string fault = std::string("  - {at_s: 1.5, kind: ") + k.name;
    if (k.rotors) fault += ", rotors: [2]";
    if (k.node) fault += ", node: controller";
    if (k.value_key) fault += std::string(", ") + k.value_key + ": 0.25";
    if (k.duration_key) fault += std::string(", ") + k.duration_key + ": 2";
    const std::string text = std::string(kMinimal) + "wiring: hil\nfaults:\n" + fault + "}\n";
    ASSERT_EQ(error_of(text), "") << text;
    const std::string path = temp_file("fault.yaml");
    std::ofstream(path) << text;
    const RunConfig c = load_run_config(path);
    ASSERT_EQ(c.faults.size(), 1u);
    const Fault& f = c.faults[0];
    EXPECT_EQ(f.kind, k.kind);
    EXPECT_EQ(std::string(to_string(f.kind)), k.name);
    EXPECT_EQ(f.rotors, k.rotors ? std::vector<int>{1} : std::vector<int>{});
    EXPECT_EQ(f.value, k.value_key ? 0.25 : 0.0) << k.name;
    EXPECT_EQ(f.duration_s, k.duration_key ? 2.0 : 0.0) << k.name;
    save_run_config(c, path);
    EXPECT_EQ(load_run_config(path).faults[0].kind, k.kind);
    std::filesystem::remove(path);
    // A key of another kind is refused, naming the field.
    if (!k.value_key) {
      EXPECT_NE(error_of(std::string(kMinimal) + "wiring: hil\nfaults:\n" + fault + ", rate: 0.5}\n").find("field 'faults[0].rate'"),
                std::string::npos)
          << k.name << ": " << error_of(std::string(kMinimal) + "wiring: hil\nfaults:\n" + fault + ", rate: 0.5}\n");
    }
    EXPECT_EQ(k.motor.has_value(), k.cls == FaultClass::kRotor) << k.name;
  }
  using namespace hil::core::esc_flags;
  EXPECT_EQ(rotor_fault_of_flags(0, kMotorFailed), FaultKind::kRotorFail);
  EXPECT_EQ(rotor_fault_of_flags(0, kDegraded), FaultKind::kRotorDegrade);
  EXPECT_EQ(rotor_fault_of_flags(kDegraded, kDegraded | kStuck), FaultKind::kRotorStuck);
  EXPECT_EQ(rotor_fault_of_flags(kMotorFailed, 0), FaultKind::kRotorRestore);
  Fault restart;
  restart.kind = FaultKind::kEscRestart;
  EXPECT_TRUE(restart.needs_can_bus());
  Fault kill;
  kill.kind = FaultKind::kProcessKill;
  kill.node = "controller";
  EXPECT_FALSE(kill.needs_can_bus());
  kill.node = "esc2";
  EXPECT_TRUE(kill.needs_can_bus());
  kill.duration_s = 2;
  EXPECT_EQ(fault_text(kill), "process_kill esc2 for 2 s");
}

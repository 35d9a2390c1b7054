// DDS Security as a user runs it (issue 16): `hil security init`, runs with --secure, and
// what a participant without the run's certificates, or with another node's identity, can
// do to them; a capture of the traffic. Real processes, real Fast DDS with its builtin
// plugins; the in-process checks of the files are launch/tests/test_security_dir.cpp.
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
using hil::test::Result;
using hil::test::run_hil;

namespace {

fs::path scratch() { return hil::test::scratch_dir("hil-secure"); }
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-secure", name); }
std::string bin(const std::string& exe) { return (fs::path(HIL_BINARY).parent_path() / exe).string(); }

// One security directory for this test process, made by the CLI as a user would.
const fs::path& security_dir() {
  static const fs::path d = [] {
    const fs::path dir = scratch() / "security";
    const Result r = run_hil("security init " + dir.string() + " --days 2");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return dir;
  }();
  return d;
}

void wait_for(const fs::path& file, const std::string& what, std::chrono::seconds within) {
  const auto end = std::chrono::steady_clock::now() + within;
  while (hil::test::read_text(file).find(what) == std::string::npos && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(20ms);
}

// A copy of the run's config.yaml with `security_dir` replaced (or removed when "").
fs::path config_with_security(const fs::path& run_dir, const std::string& security, const std::string& name) {
  std::istringstream in(hil::test::read_text(run_dir / "config.yaml"));
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("security_dir:", 0) == 0) {
      if (!security.empty()) out << "security_dir: " << security << "\n";
    } else {
      out << line << "\n";
    }
  }
  const fs::path p = run_dir / (name + "-config.yaml");
  std::ofstream(p) << out.str();
  return p;
}

constexpr const char* kHover = "fly tilt-hex --manoeuvre hover --duration 20 --quiet --secure --security-dir ";

}  // namespace

// A secure run with two intruders on its domain, one without certificates and one with the
// ground station's identity posing as a controller, records the same lockstep log as the
// same run alone: neither can match it, read it or write to it. (The same rogue without
// DDS Security stops an insecure run: test_fly's ASecondControllerOnTheRunsDomain...)
TEST(Secure, IntrudersCannotDisturbASecureRun) {
  const fs::path alone = fresh_dir("alone"), intruded = fresh_dir("intruded");
  const Result a = run_hil(kHover + security_dir().string() + " --run-dir " + alone.string());
  ASSERT_EQ(a.exit_code, 0) << a.out;

  // The ground station's certificate, key and permissions where a controller looks for its own.
  const fs::path stolen = scratch() / "stolen";
  fs::remove_all(stolen);
  fs::copy(security_dir(), stolen, fs::copy_options::recursive);
  for (const char* f : {".cert.pem", ".key.pem", ".permissions.p7s"})
    fs::copy_file(stolen / (std::string("ground_station") + f), stolen / (std::string("controller") + f), fs::copy_options::overwrite_existing);

  Result b;
  std::thread flight([&] { b = run_hil(kHover + security_dir().string() + " --run-dir " + intruded.string()); });
  wait_for(intruded / "plant.log", "ready after", 60s);
  const std::string no_certificates = "timeout 20 '" + bin("hil-controller") + "' --run-config '" +
                                      config_with_security(intruded, "", "rogue").string() + "' > '" +
                                      (intruded / "rogue.log").string() + "' 2>&1";
  const std::string posing = "timeout 20 '" + bin("hil-controller") + "' --run-config '" +
                             config_with_security(intruded, stolen.string(), "posing").string() + "' > '" +
                             (intruded / "posing.log").string() + "' 2>&1";
  std::thread rogue([&] { std::system(no_certificates.c_str()); });
  const int posing_status = std::system(posing.c_str());
  flight.join();
  rogue.join();

  EXPECT_EQ(b.exit_code, 0) << b.out << hil::test::read_text(intruded / "plant.log");
  // The one with a valid identity was refused the writer its node needs.
  EXPECT_NE(WEXITSTATUS(posing_status), 0);
  EXPECT_NE(hil::test::read_text(intruded / "posing.log").find("cannot create a DDS writer for topic 'hil/"), std::string::npos)
      << hil::test::read_text(intruded / "posing.log");
  // The one without certificates ran until its timeout, and never found a peer.
  EXPECT_NE(hil::test::read_text(intruded / "rogue.log").find("controller: 0 cycles"), std::string::npos) << hil::test::read_text(intruded / "rogue.log");
  EXPECT_EQ(hil::test::read_text(intruded / "rogue.log").find("ready after"), std::string::npos) << hil::test::read_text(intruded / "rogue.log");
  EXPECT_EQ(hil::test::read_text(intruded / "plant.log").find("intruder"), std::string::npos);
  for (const char* topic : {"hil/vehicle_state", "hil/rotor_command", "hil/state_measurement"}) {
    const std::string expected = hil::test::lockstep_records(alone, topic);
    EXPECT_GT(expected.size(), 1000u) << topic;
    EXPECT_TRUE(hil::test::lockstep_records(intruded, topic) == expected) << topic << " differs from the undisturbed secure run";
  }
}

// A broken security file stops a secure run before anything starts, naming the file.
TEST(Secure, ATamperedDocumentStopsTheRunAndIsNamed) {
  const fs::path broken = scratch() / "tampered";
  fs::remove_all(broken);
  fs::copy(security_dir(), broken, fs::copy_options::recursive);
  std::string doc = hil::test::read_text(broken / "governance.p7s");
  doc.replace(doc.find("ENCRYPT"), 7, "NONE\n\n\n");
  std::ofstream(broken / "governance.p7s") << doc;
  const fs::path dir = fresh_dir("tampered-run");
  const Result r = run_hil(kHover + broken.string() + " --run-dir " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find((broken / "governance.p7s").string() + ": its signature does not verify"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir)) << "the run started";
  const Result none = run_hil(kHover + (scratch() / "nowhere").string() + " --run-dir " + dir.string());
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.out.find("hil security init"), std::string::npos) << none.out;
}

// What a capture of the DDS traffic sees (UDP only, so every sample crosses the wire): the recorded samples' bytes and the endpoints' type names in an
// insecure run, neither in a secure one. The runs are in a network namespace of the test's own.
TEST(Secure, ACaptureOfASecureRunHoldsNoPlaintextSample) {
  if (!hil::test::Netns::available()) HIL_SKIP_UNLESS_REQUIRED("HIL_NETNS_REQUIRED", "no network namespaces here (needs root with CAP_SYS_ADMIN)");
  hil::test::Netns ns("capture");
  ASSERT_TRUE(ns.ok());
  const fs::path profile = scratch() / "udp-only.xml";
  std::string xml = hil::test::read_text(fs::path(HIL_SOURCE_DIR) / "dds" / "loopback_profile.xml");
  const std::string shm = "          <transport_id>hil_shm</transport_id>\n";  // the participant's, not the descriptor's
  ASSERT_NE(xml.find(shm), std::string::npos);
  xml.erase(xml.find(shm), shm.size());
  std::ofstream(profile) << xml;
  const std::string env = "FASTRTPS_DEFAULT_PROFILES_FILE=" + profile.string() + " ";

  // Samples of the run, as the ground station recorded them (payload hex, past the 4-byte
  // encapsulation), searched for in the capture.
  auto sample_bytes = [&](const fs::path& run_dir) {
    std::vector<std::string> out;
    std::istringstream in(hil::test::lockstep_records(run_dir, "hil/vehicle_state"));
    int row = 0;
    for (std::string line; std::getline(in, line); ++row) {
      if (row % 500 != 250) continue;
      const std::string hex = line.substr(line.rfind(',') + 1);
      std::string bytes;
      for (std::size_t i = 8; i + 1 < hex.size(); i += 2) bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
      out.push_back(bytes);
    }
    return out;
  };
  auto fly_captured = [&](const std::string& name, const std::string& secure, std::string& captured) {
    const fs::path dir = fresh_dir(name);
    hil::test::PacketCapture cap(ns, "lo");
    EXPECT_TRUE(cap.ok());
    const std::string cmd = ns.exec(env + HIL_BINARY + " fly tilt-hex --manoeuvre hover --duration 4 --quiet --run-dir " +
                                    dir.string() + secure + " > " + dir.string() + ".out 2>&1");
    EXPECT_EQ(std::system(cmd.c_str()), 0) << hil::test::read_text(dir.string() + ".out");
    captured = cap.stop();
    EXPECT_GT(cap.packets(), 1000) << name;
    return dir;
  };
  std::string plain, secret;
  const fs::path insecure_run = fly_captured("capture-insecure", "", plain);
  const fs::path secure_run = fly_captured("capture-secure", " --secure --security-dir " + security_dir().string(), secret);

  const auto insecure_samples = sample_bytes(insecure_run), secure_samples = sample_bytes(secure_run);
  ASSERT_GE(secure_samples.size(), 3u);
  for (const std::string& s : insecure_samples) EXPECT_NE(plain.find(s), std::string::npos) << "the insecure capture lacks a sample";
  for (const std::string& s : secure_samples) EXPECT_EQ(secret.find(s), std::string::npos) << "a plaintext sample in the secure capture";
  // Discovery of the endpoints (their topics' type names) is encrypted too. (The topic names
  // themselves do cross in plaintext, in the permissions documents of the authentication
  // handshake: signed, not secret, as DDS Security specifies.)
  for (const char* type : {"hil::msg::RotorCommand", "hil::msg::VehicleState"}) {
    EXPECT_NE(plain.find(type), std::string::npos) << type << " not in the insecure capture";
    EXPECT_EQ(secret.find(type), std::string::npos) << type << " in the secure capture";
  }
}

// A campaign hands --secure to each of its drills: its --list commands carry it (a job
// runner's drills are secure too), and a campaign without the files does not start.
TEST(Secure, ACampaignHandsSecureToEveryDrill) {
  const fs::path dir = fresh_dir("campaign");
  const std::string campaign = (fs::path(HIL_SOURCE_DIR) / "campaigns" / "hexarotors-single.yaml").string();
  const Result list = run_hil("campaign " + campaign + " --list --secure --security-dir " + security_dir().string() + " --run-dir " +
                              dir.string());
  ASSERT_EQ(list.exit_code, 0) << list.out;
  std::istringstream lines(list.out);
  int drills = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("hil campaign:", 0) == 0) continue;  // the summary line, on stderr
    ++drills;
    EXPECT_NE(line.find(" drill "), std::string::npos) << line;
    EXPECT_NE(line.find("'--secure' '--security-dir' '" + security_dir().string() + "'"), std::string::npos) << line;
  }
  EXPECT_GT(drills, 10);
  const Result none = run_hil("campaign " + campaign + " --secure --security-dir " + (scratch() / "nowhere").string() +
                              " --run-dir " + fresh_dir("campaign-none").string());
  EXPECT_EQ(none.exit_code, 2) << none.out;
  EXPECT_NE(none.out.find("is not a directory (make it with `hil security init"), std::string::npos) << none.out;
}

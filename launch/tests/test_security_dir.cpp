// DDS Security in milliseconds: the security directory `hil security init` makes (OpenSSL),
// each broken file named, and Fast DDS's builtin plugins enforcing it between participants
// of this process. The runs with --secure are test_fly's part.
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "../../tests/scratch_dir.hpp"
#include "NodeStatePubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "hil/dds/dds.hpp"
#include "hil/dds/security.hpp"
#include "hil/dds/topics.hpp"
#include "hil/launch/security_dir.hpp"

namespace fs = std::filesystem;
using hil::launch::SecurityError;
namespace launch = hil::launch;
namespace msg = hil::msg;
using namespace std::chrono_literals;

namespace {

// One security directory for the whole test process (init takes about a second).
const fs::path& security_dir() {
  static const fs::path dir = [] {
    const fs::path d = hil::test::scratch_dir("hil-security") / "made";
    std::ostringstream out;
    launch::init_security_dir(d.string(), 30, out);
    return d;
  }();
  return dir;
}

// A copy of it to break.
fs::path copy_of_security_dir(const std::string& name) {
  const fs::path d = hil::test::scratch_dir("hil-security") / name;
  fs::remove_all(d);
  fs::copy(security_dir(), d, fs::copy_options::recursive);
  // The copy's CA configuration names its own database.
  std::ifstream in(d / "ca" / "openssl.cnf");
  std::string cnf((std::istreambuf_iterator<char>(in)), {});
  for (std::size_t at; (at = cnf.find(security_dir().string())) != std::string::npos;)
    cnf.replace(at, security_dir().string().size(), d.string());
  std::ofstream(d / "ca" / "openssl.cnf") << cnf;
  return d;
}

std::string check_error(const fs::path& dir, const std::string& identity) {
  try {
    hil::dds::check_security_files(hil::dds::security_files(dir.string(), identity));
  } catch (const hil::dds::Error& e) {
    return e.what();
  }
  return "";
}

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

std::set<std::string> publishers_of(const std::string& topic) {
  std::set<std::string> out;
  for (const std::string& id : launch::security_identities()) {
    for (const std::string& t : launch::grant_of(id).publish) {
      if (t == topic || t == "hil/*") out.insert(id);
    }
  }
  return out;
}

}  // namespace

// Each topic with one owner is published by the identities of that owner only (the issue's
// list: only the controller publishes rotor commands, ...); the replay player plays them all.
TEST(SecurityDir, OnlyTheOwnerOfATopicMayPublishIt) {
  using S = std::set<std::string>;
  EXPECT_EQ(publishers_of("hil/rotor_command"), (S{"controller", "replay"}));
  EXPECT_EQ(publishers_of("hil/controller_status"), (S{"controller", "replay"}));
  EXPECT_EQ(publishers_of("hil/vehicle_state"), (S{"plant-sil", "plant-hil", "replay"}));
  EXPECT_EQ(publishers_of("hil/state_measurement"), (S{"plant-sil", "plant-hil", "replay"}));
  // In SIL the plant runs the ESC models; in HIL only the bridge reports the ESCs.
  EXPECT_EQ(publishers_of("hil/esc_telemetry"), (S{"plant-sil", "can_bridge", "replay"}));
  EXPECT_EQ(publishers_of("hil/can_frames"), (S{"can_bridge", "replay"}));
  EXPECT_EQ(launch::grant_of("ground_station").publish, std::vector<std::string>{"hil/node_state"});
  EXPECT_THROW(launch::grant_of("rogue"), SecurityError);
}

// What init makes is what a node accepts; the documents verify with OpenSSL itself, and the
// keys are readable by their owner only.
TEST(SecurityDir, InitMakesFilesThatEveryIdentityAccepts) {
  const fs::path& d = security_dir();
  std::ostringstream out;
  EXPECT_TRUE(launch::check_security_dir(d.string(), out)) << out.str();
  for (const std::string& id : launch::security_identities()) {
    EXPECT_EQ(check_error(d, id), "") << id;
    EXPECT_EQ(sh("openssl smime -verify -in '" + (d / (id + ".permissions.p7s")).string() + "' -CAfile '" +
                 (d / "ca.cert.pem").string() + "'"),
              0)
        << id;
    EXPECT_EQ(sh("openssl verify -CAfile '" + (d / "ca.cert.pem").string() + "' '" + (d / (id + ".cert.pem")).string() + "'"), 0);
    struct stat st {};
    ASSERT_EQ(stat((d / (id + ".key.pem")).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 077, 0u) << id << ".key.pem is readable by others";
  }
  EXPECT_EQ(sh("openssl smime -verify -in '" + (d / "governance.p7s").string() + "' -CAfile '" + (d / "ca.cert.pem").string() + "'"), 0);
  std::ostringstream again;
  EXPECT_THROW(launch::init_security_dir(d.string(), 30, again), SecurityError) << "a second CA over the first";
}

// Every broken file stops the node with its name and what is wrong with it.
TEST(SecurityDir, AMissingExpiredRevokedOrAlteredFileIsNamed) {
  {
    const fs::path d = copy_of_security_dir("missing");
    fs::remove(d / "controller.key.pem");
    const std::string e = check_error(d, "controller");
    EXPECT_NE(e.find((d / "controller.key.pem").string() + ": missing"), std::string::npos) << e;
  }
  {
    const fs::path d = copy_of_security_dir("altered");
    const fs::path p = d / "controller.permissions.p7s";
    std::ifstream in(p);
    std::string doc((std::istreambuf_iterator<char>(in)), {});
    in.close();
    const auto at = doc.find("<topic>hil/rotor_command</topic>");
    ASSERT_NE(at, std::string::npos);
    doc.replace(at, 32, "<topic>hil/vehicle_state</topic>");
    std::ofstream(p) << doc;
    const std::string e = check_error(d, "controller");
    EXPECT_NE(e.find(p.string() + ": its signature does not verify"), std::string::npos) << e;
  }
  {
    const fs::path d = copy_of_security_dir("other-key");
    fs::copy_file(d / "plant-sil.key.pem", d / "controller.key.pem", fs::copy_options::overwrite_existing);
    const std::string e = check_error(d, "controller");
    EXPECT_NE(e.find((d / "controller.key.pem").string() + ": is not the key of"), std::string::npos) << e;
  }
  {
    const fs::path d = copy_of_security_dir("other-grant");
    fs::copy_file(d / "ground_station.permissions.p7s", d / "controller.permissions.p7s", fs::copy_options::overwrite_existing);
    const std::string e = check_error(d, "controller");
    EXPECT_NE(e.find("grants 'CN=ground_station,O=hil', not the certificate's subject"), std::string::npos) << e;
  }
  {
    // A certificate that expired yesterday, signed by the right CA (openssl ca, its own dates).
    const fs::path d = copy_of_security_dir("expired");
    const std::string cnf = (d / "ca" / "openssl.cnf").string();
    ASSERT_EQ(sh("openssl ca -batch -config '" + cnf + "' -extensions identity -startdate 20200101000000Z -enddate " +
                 "20200102000000Z -notext -in '" + (d / "ca" / "controller.csr").string() + "' -out '" +
                 (d / "controller.cert.pem").string() + "'"),
              0);
    const std::string e = check_error(d, "controller");
    EXPECT_NE(e.find((d / "controller.cert.pem").string() + ": certificate has expired"), std::string::npos) << e;
  }
  {
    const fs::path d = copy_of_security_dir("revoked");
    std::ostringstream out;
    launch::revoke_identity(d.string(), "controller", out);
    const std::string e = check_error(d, "controller");
    EXPECT_NE(e.find((d / "controller.cert.pem").string() + ": certificate revoked"), std::string::npos) << e;
    EXPECT_EQ(check_error(d, "plant-sil"), "") << "the others stay valid";
    // Rotation: a new certificate for the revoked identity is accepted again.
    launch::issue_identity(d.string(), "controller", 30, {}, out);
    EXPECT_EQ(check_error(d, "controller"), "");
  }
}

// Fast DDS with the builtin plugins: authenticated participants exchange samples; one without
// certificates never matches either way; a valid identity without the permission cannot
// make the writer. Domains 180-182 are this test's (unit tests use 100-199).
namespace {
std::optional<hil::dds::SecurityFiles> as(const std::string& identity) { return hil::dds::security_files(security_dir().string(), identity); }
template <class R, class W>
bool delivered(R& reader, W& writer, std::chrono::milliseconds within) {
  const auto end = std::chrono::steady_clock::now() + within;
  msg::RotorCommand m;
  m.seq(42);
  while (std::chrono::steady_clock::now() < end) {
    if (reader.matched_writers() > 0 && writer.matched_readers() > 0) {
      writer.write(m);
      if (reader.wait(200ms) && reader.take(m)) return m.seq() == 42;
    }
    std::this_thread::sleep_for(20ms);
  }
  return false;
}
}  // namespace

TEST(SecureDds, AuthenticatedParticipantsExchangeSamples) {
  hil::dds::Participant controller(180, "controller", 100ms, as("controller"));
  hil::dds::Participant plant(180, "plant", 100ms, as("plant-sil"));
  EXPECT_TRUE(controller.secure());
  hil::dds::Writer<msg::RotorCommandPubSubType> w(controller, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample);
  hil::dds::Reader<msg::RotorCommandPubSubType> r(plant, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample);
  EXPECT_TRUE(delivered(r, w, 10s));
}

TEST(SecureDds, AParticipantWithoutCertificatesNeverMatches) {
  hil::dds::Participant plant(181, "plant", 100ms, as("plant-sil"));
  hil::dds::Participant controller(181, "controller", 100ms, as("controller"));
  hil::dds::Participant rogue(181, "controller", 100ms);  // no certificates
  hil::dds::Reader<msg::RotorCommandPubSubType> r(plant, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample);
  hil::dds::Writer<msg::NodeStatePubSubType> state(controller, hil::dds::topics::kNodeState, hil::dds::Delivery::kState);
  // The rogue writes what the plant reads, and reads what the controller writes.
  hil::dds::Writer<msg::RotorCommandPubSubType> rogue_w(rogue, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample);
  hil::dds::Reader<msg::NodeStatePubSubType> rogue_r(rogue, hil::dds::topics::kNodeState, hil::dds::Delivery::kState);
  hil::dds::Writer<msg::RotorCommandPubSubType> w(controller, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample);
  // The secure pair matches (so discovery ran), the rogue never does.
  EXPECT_TRUE(delivered(r, w, 10s));
  msg::NodeState s;
  s.node("controller");
  state.write(s);
  std::this_thread::sleep_for(2s);
  EXPECT_EQ(r.matched_writers(), 1) << "the rogue's writer matched the plant";
  EXPECT_EQ(rogue_w.matched_readers(), 0);
  EXPECT_EQ(rogue_r.matched_writers(), 0);
  EXPECT_FALSE(rogue_r.take(s)) << "the rogue read a secure sample";
}

TEST(SecureDds, AValidIdentityWithoutThePermissionCannotPublishIt) {
  hil::dds::Participant gs(182, "ground_station", 100ms, as("ground_station"));
  try {
    hil::dds::Writer<msg::RotorCommandPubSubType> w(gs, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample);
    ADD_FAILURE() << "the ground station's identity made a rotor-command writer";
  } catch (const hil::dds::Error& e) {
    EXPECT_NE(std::string(e.what()).find("ground_station.permissions.p7s"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(hil::dds::Writer<msg::NodeStatePubSubType>(gs, hil::dds::topics::kNodeState, hil::dds::Delivery::kState));
  EXPECT_NO_THROW(hil::dds::Reader<msg::RotorCommandPubSubType>(gs, hil::dds::topics::kRotorCommand, hil::dds::Delivery::kEverySample));
}

#include "hil/launch/security_dir.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "hil/dds/security.hpp"
#include "hil/launch/process.hpp"
#include "hil/node/wiring.hpp"

namespace hil::launch {

namespace fs = std::filesystem;

namespace {

constexpr const char* kOrganisation = "hil";
constexpr const char* kOpenssl = "/usr/bin/openssl";  // Debian's openssl, which ./hil installs

std::string subject_of(const std::string& name) { return "CN=" + name + ",O=" + kOrganisation; }

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) throw SecurityError("cannot write " + p.string());
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// `openssl ARGS`, its output appended to DIR/ca/openssl.log; throws with that output's tail
// when it fails.
void openssl(const fs::path& dir, const std::vector<std::string>& args) {
  const fs::path log = dir / "ca" / "openssl.log";
  const auto before = fs::exists(log) ? fs::file_size(log) : 0;
  Child c = spawn("openssl", kOpenssl, args, log.string(), false);
  while (!poll(c)) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  if (c.signal == 0 && c.exit_status == 0) return;
  std::string cmd = kOpenssl;
  for (const auto& a : args) cmd += " " + a;
  throw SecurityError(cmd + " " + c.describe() + ":\n" + read_text(log).substr(before) + "(whole log: " + log.string() + ")");
}

// The CA's OpenSSL configuration: its database (for revocation), the identities' profile.
std::string ca_config(const fs::path& dir, int days) {
  const std::string ca = (dir / "ca").string();
  std::ostringstream c;
  c << "# The hil security CA (hil security init): openssl ca -config " << ca << "/openssl.cnf\n"
    << "[ ca ]\ndefault_ca = hil_ca\n\n"
    << "[ hil_ca ]\ndatabase = " << ca << "/index.txt\nnew_certs_dir = " << ca << "/issued\nserial = " << ca
    << "/serial\ncrlnumber = " << ca << "/crlnumber\ncertificate = " << (dir / "ca.cert.pem").string()
    << "\nprivate_key = " << ca << "/ca.key.pem\ndefault_md = sha256\ndefault_days = " << days
    << "\ndefault_crl_days = " << days << "\npolicy = hil_policy\nunique_subject = no\nemail_in_dn = no\n\n"
    << "[ hil_policy ]\norganizationName = supplied\ncommonName = supplied\n\n"
    << "[ req ]\ndistinguished_name = req_dn\n\n[ req_dn ]\n\n"
    << "[ v3_ca ]\nbasicConstraints = critical, CA:true\nkeyUsage = critical, keyCertSign, cRLSign, digitalSignature\n"
    << "subjectKeyIdentifier = hash\n\n"
    << "[ identity ]\nbasicConstraints = CA:false\nkeyUsage = critical, digitalSignature, keyAgreement\n"
    << "subjectKeyIdentifier = hash\nauthorityKeyIdentifier = keyid\n";
  return c.str();
}

std::string cnf(const fs::path& dir) { return (dir / "ca" / "openssl.cnf").string(); }

void sign(const fs::path& dir, const fs::path& xml, const fs::path& p7s) {
  openssl(dir, {"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer", (dir / "ca.cert.pem").string(),
                "-inkey", (dir / "ca" / "ca.key.pem").string()});
}

void gencrl(const fs::path& dir) { openssl(dir, {"ca", "-config", cnf(dir), "-gencrl", "-out", (dir / "crl.pem").string()}); }

void require_ca(const fs::path& dir) {
  if (!fs::exists(dir / "ca" / "openssl.cnf") || !fs::exists(dir / "ca" / "ca.key.pem"))
    throw SecurityError(dir.string() + ": no CA here (its key and database are in ca/; make one with `hil security init " +
                        dir.string() + "`)");
}

}  // namespace

std::vector<std::string> security_identities() {
  std::vector<std::string> out = node::node_identities();
  out.push_back("replay");
  return out;
}

Grant grant_of(const std::string& identity) {
  if (identity == "replay") return {{"hil/*"}, {}};
  if (const auto g = node::grant_of_identity(identity)) return *g;
  std::string known;
  for (const auto& i : security_identities()) known += (known.empty() ? "" : ", ") + i;
  throw SecurityError("'" + identity + "' is not an identity of a run (" + known + "); give its topics with --publish and --subscribe");
}

std::string governance_xml() {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- hil DDS Security governance (hil security init; docs/security.md): on every domain only
     authenticated participants join, and everything they send is encrypted. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string permissions_xml(const std::string& subject, const Grant& g, const std::string& not_before_utc,
                            const std::string& not_after_utc) {
  std::ostringstream x;
  auto topics = [&](const char* what, const std::vector<std::string>& list) {
    if (list.empty()) return;
    x << "        <" << what << ">\n          <topics>\n";
    for (const auto& t : list) x << "            <topic>" << t << "</topic>\n";
    x << "          </topics>\n        </" << what << ">\n";
  };
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- hil DDS Security permissions (hil security init; docs/security.md) -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
    << "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n    <grant name=\"" << subject.substr(3, subject.find(',') - 3) << "\">\n"
    << "      <subject_name>" << subject << "</subject_name>\n"
    << "      <validity>\n        <not_before>" << not_before_utc << "</not_before>\n        <not_after>" << not_after_utc
    << "</not_after>\n      </validity>\n"
    << "      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n";
  topics("publish", g.publish);
  topics("subscribe", g.subscribe);
  x << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x.str();
}

void issue_identity(const std::string& dir_text, const std::string& name, int days, const Grant& given, std::ostream& out) {
  const fs::path dir = fs::absolute(dir_text);
  require_ca(dir);
  if (name.empty() || name.find_first_of("/,=+ ") != std::string::npos)
    throw SecurityError("identity name '" + name + "': use letters, digits, '_' and '-'");
  if (days < 1) throw SecurityError("--days " + std::to_string(days) + ": must be at least 1");
  const Grant g = given.publish.empty() && given.subscribe.empty() ? grant_of(name) : given;
  const fs::path key = dir / (name + ".key.pem"), csr = dir / "ca" / (name + ".csr");
  openssl(dir, {"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key.string()});
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write);
  openssl(dir, {"req", "-config", cnf(dir), "-new", "-key", key.string(), "-subj",
                std::string("/O=") + kOrganisation + "/CN=" + name, "-out", csr.string()});
  openssl(dir, {"ca", "-batch", "-config", cnf(dir), "-extensions", "identity", "-days", std::to_string(days), "-notext", "-in",
                csr.string(), "-out", (dir / (name + ".cert.pem")).string()});
  const std::time_t now = std::time(nullptr);
  const fs::path xml = dir / (name + ".permissions.xml");
  write_text(xml, permissions_xml(subject_of(name), g, dds::permissions_time(now), dds::permissions_time(now + static_cast<std::time_t>(days) * 86400)));
  sign(dir, xml, dir / (name + ".permissions.p7s"));
  out << "  " << name << ": " << name << ".cert.pem, " << name << ".key.pem, " << name << ".permissions.p7s (publishes "
      << g.publish.size() << " topics, subscribes " << g.subscribe.size() << ")\n";
}

void init_security_dir(const std::string& dir_text, int days, std::ostream& out) {
  const fs::path dir = fs::absolute(dir_text);
  if (fs::exists(dir / "ca" / "ca.key.pem") || fs::exists(dir / "ca.cert.pem"))
    throw SecurityError(dir.string() + " already holds a CA; to rotate it make a new directory, to renew one identity use "
                        "`hil security issue " + dir.string() + " NAME`");
  if (days < 1) throw SecurityError("--days " + std::to_string(days) + ": must be at least 1");
  std::error_code ec;
  fs::create_directories(dir / "ca" / "issued", ec);
  if (ec) throw SecurityError("cannot create " + (dir / "ca").string() + ": " + ec.message());
  fs::permissions(dir / "ca", fs::perms::owner_all);
  write_text(dir / "ca" / "openssl.cnf", ca_config(dir, days));
  write_text(dir / "ca" / "index.txt", "");
  write_text(dir / "ca" / "serial", "1000\n");
  write_text(dir / "ca" / "crlnumber", "1000\n");
  const fs::path ca_key = dir / "ca" / "ca.key.pem";
  openssl(dir, {"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", ca_key.string()});
  fs::permissions(ca_key, fs::perms::owner_read | fs::perms::owner_write);
  openssl(dir, {"req", "-config", cnf(dir), "-new", "-x509", "-sha256", "-key", ca_key.string(), "-days", std::to_string(days),
                "-subj", std::string("/O=") + kOrganisation + "/CN=hil security CA", "-extensions", "v3_ca", "-out",
                (dir / "ca.cert.pem").string()});
  out << "hil security: CA ca.cert.pem (its key: ca/ca.key.pem, keep it off the test hosts)\n";
  write_text(dir / "governance.xml", governance_xml());
  sign(dir, dir / "governance.xml", dir / "governance.p7s");
  out << "hil security: governance.p7s (authenticated participants only, everything encrypted)\n";
  for (const std::string& name : security_identities()) issue_identity(dir.string(), name, days, {}, out);
  gencrl(dir);
  out << "hil security: crl.pem (no identity revoked); valid " << days << " days; in " << dir.string() << "\n";
}

void revoke_identity(const std::string& dir_text, const std::string& name, std::ostream& out) {
  const fs::path dir = fs::absolute(dir_text);
  require_ca(dir);
  const fs::path cert = dir / (name + ".cert.pem");
  if (!fs::exists(cert)) throw SecurityError(cert.string() + ": missing: no identity '" + name + "' to revoke");
  openssl(dir, {"ca", "-config", cnf(dir), "-revoke", cert.string()});
  gencrl(dir);
  out << "hil security: " << name << "'s certificate revoked; crl.pem rewritten: copy it to every host of the rig\n";
}

bool check_security_dir(const std::string& dir, std::ostream& out) {
  bool ok = true;
  for (const std::string& name : security_identities()) {
    try {
      dds::check_security_files(dds::security_files(dir, name));
      out << "  " << name << ": ok\n";
    } catch (const std::exception& e) {
      out << "  " << name << ": " << e.what() << "\n";
      ok = false;
    }
  }
  return ok;
}

std::string run_security_problem(const config::RunConfig& rc) {
  if (rc.security_dir.empty()) return "";
  const node::Wiring w = node::Wiring::of(rc);
  for (int k = 0; k < node::kNodeNames; ++k) {
    const auto n = static_cast<node::NodeName>(k);
    if (!w.has(n)) continue;
    try {
      dds::check_security_files(dds::security_files(rc.security_dir, node::security_identity(n, rc.wiring)));
    } catch (const std::exception& e) {
      return std::string(node::to_string(n)) + ": " + e.what();
    }
  }
  return "";
}

}  // namespace hil::launch

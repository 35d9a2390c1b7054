#include "hil/dds/security.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "hil/dds/dds.hpp"

namespace hil::dds {

namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using CrlPtr = std::unique_ptr<X509_CRL, Deleter<X509_CRL, X509_CRL_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& file, const std::string& why) {
  ERR_clear_error();
  throw Error("DDS Security: " + file + ": " + why);
}

Bio open(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(file, "missing (make the directory with `hil security init`)");
  Bio b(BIO_new_file(file.c_str(), "r"));
  if (!b) fail(file, "cannot be read");
  return b;
}

X509Ptr read_certificate(const std::string& file) {
  X509Ptr c(PEM_read_bio_X509(open(file).get(), nullptr, nullptr, nullptr));
  if (!c) fail(file, "not a PEM certificate");
  return c;
}

// "CN=controller,O=hil" and "/O=hil/CN=controller" name the same subject: compared as the
// set of their attributes, as Fast DDS does (rfc2253_string_compare).
std::vector<std::string> attributes(std::string name) {
  std::vector<std::string> out;
  const char sep = !name.empty() && name[0] == '/' ? '/' : ',';
  std::string cur;
  auto flush = [&] {
    const auto b = cur.find_first_not_of(' '), e = cur.find_last_not_of(' ');
    if (b != std::string::npos) out.push_back(cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char ch : name) (ch == sep) ? flush() : cur.push_back(ch);
  flush();
  for (auto& a : out) {
    if (const auto eq = a.find('='); eq != std::string::npos) {
      std::string key = a.substr(0, eq);
      while (!key.empty() && key.back() == ' ') key.pop_back();
      std::string value = a.substr(eq + 1);
      value.erase(0, value.find_first_not_of(' '));
      a = key + "=" + value;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string subject_of(X509* c) {
  char* s = X509_NAME_oneline(X509_get_subject_name(c), nullptr, 0);
  std::string out = s != nullptr ? s : "";
  OPENSSL_free(s);
  return out;
}

// The text between <tag> and </tag>, "" when absent.
std::string element(const std::string& xml, const std::string& tag) {
  const auto b = xml.find("<" + tag + ">");
  if (b == std::string::npos) return "";
  const auto from = b + tag.size() + 2;
  const auto e = xml.find("</" + tag + ">", from);
  return e == std::string::npos ? "" : xml.substr(from, e - from);
}

// The signed document's content, verified against the CA; fails when it was altered or
// signed by another CA.
std::string verified_document(const std::string& file, X509* ca) {
  Bio in = open(file);
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) fail(file, "not an S/MIME signed document");
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    fail(file, "its signature does not verify with the CA (altered, or signed by another CA)");
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace

std::string permissions_time(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", &tm);
  return b;
}

SecurityFiles security_files(const std::string& dir, const std::string& name) {
  const std::filesystem::path d(dir);
  return {(d / "ca.cert.pem").string(),   (d / (name + ".cert.pem")).string(),        (d / (name + ".key.pem")).string(),
          (d / "governance.p7s").string(), (d / (name + ".permissions.p7s")).string(), (d / "crl.pem").string()};
}

void check_security_files(const SecurityFiles& f) {
  const X509Ptr ca = read_certificate(f.identity_ca);
  const X509Ptr cert = read_certificate(f.certificate);
  CrlPtr crl(PEM_read_bio_X509_CRL(open(f.crl).get(), nullptr, nullptr, nullptr));
  if (!crl) fail(f.crl, "not a PEM certificate revocation list");

  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  X509_STORE_add_crl(store.get(), crl.get());
  X509_STORE_set_flags(store.get(), X509_V_FLAG_CRL_CHECK);
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
  if (X509_verify_cert(ctx.get()) != 1) {
    const int code = X509_STORE_CTX_get_error(ctx.get());
    const bool crl_problem = code == X509_V_ERR_CRL_HAS_EXPIRED || code == X509_V_ERR_CRL_SIGNATURE_FAILURE ||
                             code == X509_V_ERR_UNABLE_TO_GET_CRL || code == X509_V_ERR_CRL_NOT_YET_VALID;
    fail(crl_problem ? f.crl : f.certificate,
         std::string(X509_verify_cert_error_string(code)) + " (checked against " + f.identity_ca + ")");
  }

  KeyPtr key(PEM_read_bio_PrivateKey(open(f.private_key).get(), nullptr, nullptr, nullptr));
  if (!key) fail(f.private_key, "not a PEM private key (or it needs a pass phrase)");
  if (X509_check_private_key(cert.get(), key.get()) != 1) fail(f.private_key, "is not the key of " + f.certificate);

  const std::string governance = verified_document(f.governance, ca.get());
  if (governance.find("<domain_access_rules>") == std::string::npos) fail(f.governance, "has no <domain_access_rules>");

  const std::string permissions = verified_document(f.permissions, ca.get());
  const std::string subject = subject_of(cert.get());
  if (attributes(element(permissions, "subject_name")) != attributes(subject))
    fail(f.permissions, "grants '" + element(permissions, "subject_name") + "', not the certificate's subject '" + subject + "'");
  const std::string now = permissions_time(std::time(nullptr)), not_before = element(permissions, "not_before"), not_after = element(permissions, "not_after");
  if (now < not_before || now > not_after)
    fail(f.permissions, "valid from " + not_before + " to " + not_after + " (UTC), not now (" + now + ")");
}

void add_security_properties(const SecurityFiles& f, eprosima::fastrtps::rtps::PropertyPolicy& p) {
  auto& props = p.properties();
  auto add = [&](const char* name, const std::string& value) { props.emplace_back(name, value); };
  auto file = [](const std::string& path) { return "file://" + std::filesystem::absolute(path).string(); };
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", file(f.identity_ca));
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(f.certificate));
  add("dds.sec.auth.builtin.PKI-DH.identity_crl", file(f.crl));
  add("dds.sec.auth.builtin.PKI-DH.private_key", file(f.private_key));
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(f.identity_ca));
  add("dds.sec.access.builtin.Access-Permissions.governance", file(f.governance));
  add("dds.sec.access.builtin.Access-Permissions.permissions", file(f.permissions));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace hil::dds

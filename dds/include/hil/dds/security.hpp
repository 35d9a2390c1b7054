// DDS Security (OMG DDS Security 1.1, Fast DDS's builtin plugins: PKI-DH authentication,
// Access-Permissions access control, AES-GCM-GMAC cryptography) for one participant. The
// files come from a security directory made by `hil security init` (docs/security.md); this
// layer only finds them, checks them and hands them to Fast DDS.
#pragma once

#include <fastdds/rtps/attributes/PropertyPolicy.h>

#include <ctime>
#include <string>

namespace hil::dds {

// The files of one identity (a node name: "plant", "controller", ...) in a security directory.
struct SecurityFiles {
  std::string identity_ca;  // DIR/ca.cert.pem: signs the identities and the documents
  std::string certificate;  // DIR/NAME.cert.pem
  std::string private_key;  // DIR/NAME.key.pem
  std::string governance;   // DIR/governance.p7s (signed)
  std::string permissions;  // DIR/NAME.permissions.p7s (signed)
  std::string crl;          // DIR/crl.pem: the revoked identities
};
SecurityFiles security_files(const std::string& dir, const std::string& name);

// Checks, before Fast DDS does, what it would refuse, and says which file is wrong: each file
// present and readable; the certificate signed by the CA, inside its validity period and not
// revoked; the key the certificate's; both documents signed by the CA and unaltered; the
// permissions granted to the certificate's subject and valid now. Throws Error naming the file.
void check_security_files(const SecurityFiles& f);

// A time as the permissions documents write their validity: UTC, "2026-12-22T07:10:00".
std::string permissions_time(std::time_t t);

// The participant properties that turn the builtin plugins on with these files.
void add_security_properties(const SecurityFiles& f, eprosima::fastrtps::rtps::PropertyPolicy& p);

}  // namespace hil::dds

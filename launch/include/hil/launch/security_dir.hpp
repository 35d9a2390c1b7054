// A run's DDS Security directory (docs/security.md): a certificate authority, one identity
// per DDS participant of a run (its certificate, key and signed permissions), the signed
// governance document and the revocation list, made and kept with OpenSSL. The nodes only
// read it (dds/security.hpp).
#pragma once

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"
#include "hil/node/wiring.hpp"

namespace hil::launch {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The identities `hil security init` makes: every DDS node of a run (node::security_identity)
// and the replay player.
std::vector<std::string> security_identities();

// What one identity may publish and subscribe (topic names or fnmatch patterns).
using node::Grant;
// A node identity's grant from the wiring table (node::grant_of_identity): it publishes only
// the topics it owns. The replay player publishes every run topic. Throws SecurityError for
// a name that is none of security_identities().
Grant grant_of(const std::string& identity);

// The governance: on every domain, only authenticated participants join; discovery,
// liveliness, every topic's metadata and payload and the whole RTPS message are encrypted;
// reading and writing need a permission.
std::string governance_xml();
// One identity's permissions document: `subject` (e.g. "CN=controller,O=hil") may publish and
// subscribe what `g` lists, on every domain, between the two UTC times; the rest is denied.
std::string permissions_xml(const std::string& subject, const Grant& g, const std::string& not_before_utc,
                            const std::string& not_after_utc);

// Makes DIR (which must not hold a CA yet): the CA (its key in DIR/ca/, never needed by a
// node), every identity of security_identities(), the governance and an empty revocation
// list, each valid `days` days. Says what it made on `out`. Throws SecurityError.
void init_security_dir(const std::string& dir, int days, std::ostream& out);
// A new key, certificate and permissions for `name` (rotation; or an identity of your own,
// with the grant `g`; empty: grant_of(name)). The old certificate stays valid until revoked.
void issue_identity(const std::string& dir, const std::string& name, int days, const Grant& g, std::ostream& out);
// Revokes `name`'s current certificate and rewrites DIR/crl.pem.
void revoke_identity(const std::string& dir, const std::string& name, std::ostream& out);
// Every identity's files as a node checks them (dds::check_security_files); one line per
// identity on `out`. False when one fails.
bool check_security_dir(const std::string& dir, std::ostream& out);
// Before a secure run starts anything: what is wrong with the files of the run's nodes
// (rc.security_dir), naming the file; "" when each node's are good (or the run is not secure).
std::string run_security_problem(const config::RunConfig& rc);

}  // namespace hil::launch

// The DDS-Security files of one identity, as deploy/security/make-pki.sh lays them out, and the
// start-up checks of every secured program (fjm-plant, fjm-controller, fjm-memory, fjm-monitor).
//
// DDS implementations report a bad security file late and vaguely (Fast DDS 2.9: "Error
// creating participant" plus an OpenSSL error code in its log; Cyclone: a failed
// dds_create_participant). check() opens each file with OpenSSL first, in the order a user
// would fix them, and throws fjm::ExitError(kExitSecurity, one sentence) at the first problem.
#pragma once

#include <ctime>
#include <string>

namespace fjm::security {

// The highest DDS domain id of a secured participant. make-pki.sh's governance and permissions
// cover domains 0..230; Cyclone DDS 0.10 (fjm-monitor) refuses a governance naming 231 or 232,
// the two last ids Fast DDS's port mapping allows (the command line accepts 0..232 unsecured).
constexpr int kMaxSecuredDomain = 230;

// The files of one identity. Paths are absolute (DDS implementations take file: URIs).
struct Files {
  std::string dir;             // the identity's directory
  std::string role;            // the role asked for (plant, controller, memory, viewer, ...)
  std::string identity_ca;     // identity_ca.cert.pem
  std::string cert;            // cert.pem
  std::string key;             // key.pem
  std::string permissions_ca;  // permissions_ca.cert.pem
  std::string governance;      // governance.p7s
  std::string permissions;     // permissions.p7s
  // identity_crl.pem (the identity CA's certificate revocation list, make-pki.sh --revoke /
  // --rotate) when the directory holds one, else empty: then nothing is revoked.
  std::string crl;
};

// The identity of `role` under `dir`: dir/role when dir/role is a directory (the whole PKI that
// make-pki.sh made), otherwise dir itself (one identity's directory, e.g. a container's
// read-only mount). ExitError(kExitSecurity) if dir is not a directory.
Files locate(const std::string& dir, const std::string& role);

// What check() found, for the start-up log line.
struct Identity {
  std::string subject;    // of cert.pem, RFC 2253 ("CN=fjm-plant")
  std::string not_after;  // of cert.pem, "2027-12-15 15:57:55 UTC"
  // The identity CA's subject as X509_NAME_oneline prints it ("/O=fjm-ailc/OU=.../CN=..."): what
  // Fast DDS 2.9 announces of a participant's CA before the handshake ("dds.ca.sn").
  std::string ca_subject;
  // The first end of validity of the files (identity certificate, the two CA certificates, the
  // permissions): after it peers refuse new handshakes, and a running service stops itself
  // (fjm::app: exit 12). `expires_what` names the file ("the identity certificate '...'").
  std::time_t expires_at = 0;
  std::string expires_what;
  int revoked = 0;  // serial numbers the CRL revokes (0 without one)
};

// Every file readable; each certificate parses and is valid now (not expired, not before its
// start); the private key is readable by its owner only (as ssh requires: mode 0600 or 0400,
// else the chmod to run); the key matches cert.pem; cert.pem is signed by the identity CA and,
// with a CRL, the CRL is the identity CA's, current, and does not revoke cert.pem;
// governance.p7s and permissions.p7s verify against the permissions CA; the permissions are for
// cert.pem's subject and valid now; the certificate is the role's (plant, controller, memory:
// CN=fjm-ROLE; viewer: not one of those three); with `domain` >= 0, the domain is at most
// kMaxSecuredDomain and both the governance and the permissions cover it.
// ExitError(kExitSecurity, "security: ...") at the first failure.
Identity check(const Files& f, int domain = -1);

// Whether a governance's or permissions' XML covers `domain`: one of its <domains> blocks (inside
// <domain_rule> or <allow_rule>) names it (<id>N</id> or <id_range><min>A</min><max>B</max>,
// no <max>: unbounded).
bool domains_cover(const std::string& xml, const std::string& rule_tag, int domain);

// "file://" + path (absolute), the URI form both Fast DDS (PKIDH.cpp: "file://") and Cyclone
// ("file:" + a path) take.
std::string file_uri(const std::string& path);

// The role of an executable name: "fjm-plant" -> "plant" (the name without "fjm-").
std::string role_of(const std::string& program);

}  // namespace fjm::security

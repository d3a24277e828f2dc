// The DDS-Security files of one identity, as deploy/security/make-pki.sh lays them out, and the
// start-up checks of every secured program (fjm-plant, fjm-controller, fjm-memory, fjm-monitor).
//
// DDS implementations report a bad security file late and vaguely (Fast DDS 2.9: "Error
// creating participant" plus an OpenSSL error code in its log; Cyclone: a failed
// dds_create_participant). check() opens each file with OpenSSL first, in the order a user
// would fix them, and throws fjm::ExitError(kExitSecurity, one sentence) at the first problem.
#pragma once

#include <string>

namespace fjm::security {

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
};

// Every file readable; each certificate parses and is valid now (not expired, not before its
// start); the key matches cert.pem; cert.pem is signed by the identity CA; governance.p7s and
// permissions.p7s verify against the permissions CA; the permissions are for cert.pem's subject
// and valid now. ExitError(kExitSecurity, "security: ...") at the first failure.
Identity check(const Files& f);

// "file://" + path (absolute), the URI form both Fast DDS (PKIDH.cpp: "file://") and Cyclone
// ("file:" + a path) take.
std::string file_uri(const std::string& path);

// The role of an executable name: "fjm-plant" -> "plant" (the name without "fjm-").
std::string role_of(const std::string& program);

}  // namespace fjm::security

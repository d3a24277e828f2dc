// Shared by the service executables: the common flags (--domain, --run-id, --log-level,
// --profile, --udp-only, --security, --dds), logging set-up, QoS profile lookup and SIGINT/SIGTERM handling.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <string>

#include "fjm/security/security.hpp"
#include "fjm/transport/participant.hpp"

namespace fjm::app {

// The DDS vendor of a service (--dds, $FJM_DDS).
enum class Dds { FastDds, CycloneDds };
const char* to_string(Dds d);  // "fastdds", "cyclonedds"
// Whether this build has the Cyclone DDS backend (Cyclone DDS was installed at build time).
bool have_cyclonedds();

struct CommonOptions {
  int domain = -1;  // -1: FJM_DOMAIN, else 0
  std::string run_id = "default";
  std::string log_level = "info";
  std::string profile;     // empty: default lookup; "none": Fast DDS defaults
  std::string profile_name;
  bool udp_only = false;
  // DDS-Security: the directory of make-pki.sh (or of this service's identity); empty: off.
  std::string security;  // --security DIR, else $FJM_SECURITY
  // --dds fastdds|cyclonedds, else $FJM_DDS, else fastdds.
  Dds dds = Dds::FastDds;
};

void add_common_options(CLI::App& app, CommonOptions& o);

// After parsing: sets up spdlog (stderr, "[time] [name] [level] msg") for the named service.
void setup_logging(const std::string& service, const std::string& level);

// --profile if given; else $FJM_QOS_PROFILE; else the installed or source-tree
// deploy/qos/fjm_fastdds_profiles.xml; "" if none exists (Fast DDS defaults).
std::string resolve_profile(const CommonOptions& o);

// With --dds cyclonedds: the Cyclone configuration (what CYCLONEDDS_URI takes) of the
// participant: --profile FILE (a Cyclone XML file; 'none': Cyclone's defaults), else "" when
// $CYCLONEDDS_URI is set (Cyclone reads it itself), else the installed or source-tree
// deploy/cyclonedds_loopback.xml. A --profile file that does not exist: ExitError kExitUsage.
std::string resolve_cyclone_config(const CommonOptions& o);

// Domain id from the options (or FJM_DOMAIN, else 0) and the participant with the profile.
// With --security DIR: the role is `name` without "fjm-" ("fjm-plant" -> plant); its files are
// checked first (fjm::security::check: ExitError kExitSecurity with one sentence) and the
// participant runs with the DDS-Security plugins. Without it, a participant whose transports
// leave this host logs one warning that the domain is unauthenticated.
transport::Participant make_participant(const CommonOptions& o, const std::string& name);

// SIGINT / SIGTERM set the stop flag (installed once).
void install_signal_handlers();
// The stop flag; it is also set (once, with one error line) when a secured service's own
// DDS-Security files expire while it runs: DDS-Security checks validity only at a handshake, so
// an expired identity would otherwise stay connected (deploy/docs/security_identities.md).
// Secured, it also logs one warning when the identity's CRL file changed since the participant
// was created (looked at once a second at most): Fast DDS keeps the CRL it loaded.
bool stop_requested();
void request_stop();
// Secured: from now on stop_requested() watches the earliest end of validity of the identity's
// files (make_participant calls it; a later participant's identity replaces the earlier one).
void watch_expiry(const security::Identity& id);
// Whether the stop came from that expiry, its sentence, and the exit code of a service that
// stopped: kExitSecurity after the expiry, else `code`.
bool security_expired();
// Secured: whether the identity's CRL file changed since the participant was created (then
// logged once); make_participant loads the current one and clears it.
bool crl_changed();
std::string security_expired_message();
int exit_code(int code);

// Monotonic seconds, for logs and timing.
inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace fjm::app

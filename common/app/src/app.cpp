#include "fjm/app/app.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "fjm/cli/exit_codes.hpp"
#include "fjm/security/security.hpp"

namespace fjm::app {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

// The end of validity of this process's DDS-Security files (0: unsecured), what it is, and
// whether it has passed (then the service stops: security_expired()).
std::atomic<std::time_t> g_expires_at{0};
std::string g_expires_what;  // written once, before g_expires_at
std::atomic<bool> g_expired{false};

// The CRL the participant was created with (path and text; empty path: none), compared with the
// file at most once a second from stop_requested(): a change is logged once (Fast DDS keeps the
// CRL it loaded until the participant is created again).
std::mutex g_crl_m;
std::string g_crl_path, g_crl_text;
std::atomic<bool> g_crl_watched{false}, g_crl_changed{false};
std::atomic<long long> g_crl_next_check{0};  // steady-clock ns

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void check_crl_changed() {
  const long long now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::steady_clock::now().time_since_epoch())
                            .count();
  long long due = g_crl_next_check.load(std::memory_order_relaxed);
  if (now < due || !g_crl_next_check.compare_exchange_strong(due, now + 1000000000LL)) return;
  std::lock_guard<std::mutex> lk(g_crl_m);
  if (g_crl_path.empty() || file_text(g_crl_path) == g_crl_text) return;
  spdlog::warn("security: the certificate revocation list '{}' changed since this participant "
               "was created: it still uses the one it loaded until it is created again "
               "(fjm-controller does that between commits; restart fjm-plant and fjm-memory to "
               "apply it)",
               g_crl_path);
  g_crl_watched.store(false);  // once
  g_crl_changed.store(true);
}

std::string exe_dir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}
}  // namespace

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--domain", o.domain, "DDS domain id (default: $FJM_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--run-id", o.run_id, "Run id: every sample carries it (default 'default')");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error (default info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--profile", o.profile,
                 "Fast DDS XML profiles file (default: $FJM_QOS_PROFILE, else the installed "
                 "deploy/qos/fjm_fastdds_profiles.xml; 'none': Fast DDS defaults). With --dds "
                 "cyclonedds: a Cyclone DDS XML configuration (default: $CYCLONEDDS_URI, else the "
                 "installed deploy/cyclonedds_loopback.xml; 'none': Cyclone's defaults)");
  app.add_option("--profile-name", o.profile_name,
                 "Participant profile in that file (default: the is_default_profile one)");
  app.add_flag("--udp-only", o.udp_only, "UDPv4 only, no shared memory (containers, netns)");
  app.add_option("--dds", o.dds,
                 "DDS vendor: fastdds (default) or cyclonedds (default: $FJM_DDS, else fastdds)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, Dds>{{"fastdds", Dds::FastDds}, {"cyclonedds", Dds::CycloneDds}},
          CLI::ignore_case))
      ->envname("FJM_DDS");
  app.add_option("--security", o.security,
                 "DDS-Security: the directory made by deploy/security/make-pki.sh (this "
                 "program's identity is DIR/ROLE) or one identity's directory (default: "
                 "$FJM_SECURITY; 'none' or unset: unauthenticated)")
      ->envname("FJM_SECURITY");
}

const char* to_string(Dds d) { return d == Dds::CycloneDds ? "cyclonedds" : "fastdds"; }

bool have_cyclonedds() {
#ifdef FJM_HAVE_CYCLONEDDS
  return true;
#else
  return false;
#endif
}

void setup_logging(const std::string& service, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(service);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

std::string resolve_profile(const CommonOptions& o) {
  if (o.profile == "none") return "";
  if (!o.profile.empty()) return o.profile;  // missing file: the transport reports it
  if (const char* env = std::getenv("FJM_QOS_PROFILE"); env && *env) return env;
  const std::string candidates[] = {
      exe_dir() + "/../share/fjm-ailc/qos/fjm_fastdds_profiles.xml",
      FJM_INSTALL_QOS_PROFILE,
      FJM_SOURCE_QOS_PROFILE,
  };
  for (const auto& c : candidates)
    if (std::filesystem::exists(c)) return c;
  return "";
}

std::string resolve_cyclone_config(const CommonOptions& o) {
  // Cyclone reads no configuration when it is given an explicit empty one: its defaults.
  if (o.profile == "none") return "<CycloneDDS/>";
  auto uri = [](const std::string& path) {
    std::error_code ec;
    const auto abs = std::filesystem::absolute(path, ec);
    return "file://" + (ec ? path : abs.string());
  };
  if (!o.profile.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(o.profile, ec))
      throw ExitError(kExitUsage, "Cyclone DDS configuration file not found: '" + o.profile + "'");
    return uri(o.profile);
  }
  if (const char* env = std::getenv("CYCLONEDDS_URI"); env && *env) return "";
  const std::string candidates[] = {
      exe_dir() + "/../share/fjm-ailc/cyclonedds/cyclonedds_loopback.xml",
      FJM_INSTALL_CYCLONE_CONFIG,
      FJM_SOURCE_CYCLONE_CONFIG,
  };
  for (const auto& c : candidates)
    if (std::filesystem::exists(c)) return uri(c);
  return "";
}

transport::Participant make_participant(const CommonOptions& o, const std::string& name) {
  transport::ParticipantOptions po;
  po.domain_id = o.domain >= 0 ? o.domain : transport::domain_from_env_or(0);
  po.profile_file = resolve_profile(o);
  po.profile_name = o.profile_name;
  po.udp_only = o.udp_only;
  po.name = name;
  if (!o.security.empty() && o.security != "none") {
    const security::Files f = security::locate(o.security, security::role_of(name));
    const security::Identity id = security::check(f, po.domain_id);
    po.security.enabled = true;
    po.security.identity_ca = f.identity_ca;
    po.security.identity_ca_subject = id.ca_subject;
    po.security.certificate = f.cert;
    po.security.private_key = f.key;
    po.security.permissions_ca = f.permissions_ca;
    po.security.governance = f.governance;
    po.security.permissions = f.permissions;
    po.security.identity_crl = f.crl;
    spdlog::info("DDS-Security on: identity {} ({}, valid until {})", id.subject, f.dir,
                 id.not_after);
    if (!f.crl.empty())
      spdlog::info("DDS-Security: {} revoked certificate(s) in {}", id.revoked, f.crl);
    watch_expiry(id);
    {
      std::lock_guard<std::mutex> lk(g_crl_m);
      g_crl_path = f.crl;
      g_crl_text = f.crl.empty() ? std::string() : file_text(f.crl);
    }
    g_crl_watched.store(!f.crl.empty());
    g_crl_changed.store(false);
  }
  spdlog::info("domain {}, QoS profile {}{}", po.domain_id,
               po.profile_file.empty() ? "(Fast DDS defaults)" : po.profile_file,
               po.udp_only ? ", UDPv4 only" : "");
  try {
    transport::Participant p(po);
    if (!p.secured() && !p.loopback_only())
      spdlog::warn("DDS-Security is off and this participant's transport is not loopback-only: "
                   "any host on the network can join domain {} and command or impersonate the "
                   "services (run with --security DIR, see deploy/docs/security.md)",
                   po.domain_id);
    return p;
  } catch (const transport::TransportError& e) {
    if (po.security.enabled) throw ExitError(kExitSecurity, std::string("security: ") + e.what());
    throw;
  }
}

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
void watch_expiry(const security::Identity& id) {
  // the identity of the latest participant (fjm-controller creates one again after --rotate)
  g_expires_at.store(0);
  g_expires_what = id.expires_what;
  g_expires_at.store(id.expires_at);
}

bool stop_requested() {
  const std::time_t at = g_expires_at.load(std::memory_order_relaxed);
  if (at != 0 && !g_expired.load(std::memory_order_relaxed) && std::time(nullptr) >= at) {
    g_expired.store(true);
    g_stop.store(true);
    spdlog::error("{}", security_expired_message());
  }
  if (g_crl_watched.load(std::memory_order_relaxed)) check_crl_changed();
  return g_stop.load();
}

bool security_expired() { return g_expired.load(); }
bool crl_changed() { return g_crl_changed.load(); }

std::string security_expired_message() {
  char when[32] = "";
  const std::time_t at = g_expires_at.load();
  std::tm tm{};
  gmtime_r(&at, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return "security: " + g_expires_what + " expired at " + when +
         " while running: stopping (peers would refuse it at their next handshake; renew it: "
         "deploy/security/make-pki.sh DIR --rotate)";
}

int exit_code(int code) { return security_expired() ? kExitSecurity : code; }
void request_stop() { g_stop.store(true); }

}  // namespace fjm::app

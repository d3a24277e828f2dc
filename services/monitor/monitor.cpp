#include "monitor.hpp"

#include <dds/dds.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <type_traits>
#include <utility>

#include "fjm/cli/cli.hpp"
#include "fjm/core/tracking_sample.hpp"
#include "fjm/security/security.hpp"

namespace fjm::monitor {

namespace {

using Clock = std::chrono::steady_clock;

// DDS-Security with Cyclone's plugins (libdds_security_auth / _ac / _crypto; the Debian package
// installs them outside the loader's path, in FJM_CYCLONE_SECURITY_DIR).
void add_security(dds_qos_t* qos, const fjm::security::Files& f) {
  const std::string dir = std::getenv("FJM_CYCLONE_SECURITY_DIR") ? std::getenv("FJM_CYCLONE_SECURITY_DIR")
                                                                  : FJM_CYCLONE_SECURITY_DIR;
  auto lib = [&](const char* name) {
    return dir.empty() ? std::string(name) : dir + "/lib" + name + ".so";
  };
  auto uri = [](const std::string& path) { return fjm::security::file_uri(path); };
  const std::pair<const char*, std::string> props[] = {
      {"dds.sec.auth.library.path", lib("dds_security_auth")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", uri(f.identity_ca)},
      {"dds.sec.auth.identity_certificate", uri(f.cert)},
      {"dds.sec.auth.private_key", uri(f.key)},
      {"dds.sec.access.library.path", lib("dds_security_ac")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", uri(f.permissions_ca)},
      {"dds.sec.access.governance", uri(f.governance)},
      {"dds.sec.access.permissions", uri(f.permissions)},
      {"dds.sec.crypto.library.path", lib("dds_security_crypto")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& [name, value] : props) dds_qset_prop(qos, name, value.c_str());
  // Cyclone DDS 0.10's authentication plugin takes the identity CA's CRL under its own name
  // (dds_security_api_defs.h: ORG_ECLIPSE_CYCLONEDDS_SEC_AUTH_CRL)
  if (!f.crl.empty()) dds_qset_prop(qos, "org.eclipse.cyclonedds.sec.auth.crl", uri(f.crl).c_str());
}

// Exits with a message when a Cyclone call failed (negative return codes are errors).
dds_entity_t check(dds_entity_t rc, const char* what) {
  if (rc < 0) {
    std::fprintf(stderr, "fjm-monitor: %s failed: %s\n", what, dds_strretcode(rc));
    std::exit(fjm::kExitError);
  }
  return rc;
}

// The TrackingError fields in the order of FJM_TRACKING_FIELDS (fjm/core/tracking_sample.hpp, the one
// declaration of the record; idlc's C struct has members of the same names): f(name, value).
template <class F>
void for_each_field(const fjm_TrackingError& e, F&& f) {
#define FJM_MONITOR_VISIT(type, name, doc) f(#name, e.name);
  FJM_TRACKING_FIELDS(FJM_MONITOR_VISIT)
#undef FJM_MONITOR_VISIT
}
// The table's signal columns: every field but tick and t (printed in front).
bool is_signal(const char* name) { return std::strcmp(name, "tick") != 0 && std::strcmp(name, "t") != 0; }

// The participant (with the viewer identity when o.security names one); an exit code on
// failure.
std::pair<dds_entity_t, int> make_participant(const Options& o) {
  dds_qos_t* pqos = nullptr;
  if (!o.security.empty()) {
    try {
      const fjm::security::Files f = fjm::security::locate(o.security, "viewer");
      const fjm::security::Identity id = fjm::security::check(f, o.domain);
      pqos = dds_create_qos();
      add_security(pqos, f);
      std::fprintf(stderr, "fjm-monitor: DDS-Security on: identity %s (%s, valid until %s)\n",
                   id.subject.c_str(), f.dir.c_str(), id.not_after.c_str());
    } catch (const fjm::ExitError& e) {
      std::fprintf(stderr, "fjm-monitor: error: %s\n", e.what());
      return {-1, e.code()};
    }
  }
  const dds_entity_t participant = dds_create_participant(o.domain, pqos, nullptr);
  if (pqos) dds_delete_qos(pqos);
  if (participant < 0) {
    std::fprintf(stderr, "fjm-monitor: error: %s%s\n",
                 o.security.empty() ? "participant failed: " : "security: Cyclone DDS refused the "
                 "identity, governance or permissions files (its log says which): ",
                 dds_strretcode(participant));
    return {participant, o.security.empty() ? fjm::kExitError : fjm::kExitSecurity};
  }
  return {participant, fjm::kExitOk};
}

// The two topics (names and types as on the Fast DDS side), their readers (QoS: monitor.hpp)
// and a waitset that wakes up on data, on a new / lost writer and on a QoS mismatch.
struct Readers {
  dds_entity_t tracking, summary, waitset;
};

Readers make_readers(dds_entity_t participant) {
  const dds_entity_t track_topic =
      check(dds_create_topic(participant, &fjm_TrackingError_desc, fjm_TOPIC_TRACKING_ERROR,
                             nullptr, nullptr),
            "topic fjm/tracking_error");
  const dds_entity_t summary_topic =
      check(dds_create_topic(participant, &fjm_IterationSummary_desc, fjm_TOPIC_ITERATION_SUMMARY,
                             nullptr, nullptr),
            "topic fjm/iteration_summary");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  Readers r{};
  r.tracking =
      check(dds_create_reader(participant, track_topic, qos, nullptr), "reader fjm/tracking_error");
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 256);
  r.summary = check(dds_create_reader(participant, summary_topic, qos, nullptr),
                    "reader fjm/iteration_summary");
  dds_delete_qos(qos);
  r.waitset = check(dds_create_waitset(participant), "waitset");
  for (dds_entity_t reader : {r.tracking, r.summary}) {
    check(dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS |
                                          DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS),
          "status mask");
    check(dds_waitset_attach(r.waitset, reader, reader), "waitset attach");
  }
  return r;
}

// What the waitset loop takes and counts.
class Watcher {
 public:
  Watcher(const Options& o, const Readers& r) : o_(o), r_(r), out_(o.csv, stdout) {
    for (int i = 0; i < kBatch; ++i) {
      track_ptr_[i] = &track_buf_[i];
      summary_ptr_[i] = &summary_buf_[i];
    }
  }

  // Reports matched writers and incompatible QoS of both readers (getting a status resets it).
  void report_status() {
    report_status(r_.tracking, fjm_TOPIC_TRACKING_ERROR);
    report_status(r_.summary, fjm_TOPIC_ITERATION_SUMMARY);
  }
  // Takes and prints what arrived; the number of samples of the selected run(s).
  long take() {
    const long got = take_tracking() + take_summaries();
    std::fflush(stdout);
    return got;
  }
  int iterations_seen() const { return int(iterations_seen_.size()); }
  void print_counts() const {
    std::fprintf(stderr,
                 "fjm-monitor: tracking samples received %ld, printed %ld; summaries received %ld "
                 "(%zu distinct iterations); samples of other runs ignored %ld\n",
                 track_received_, track_printed_, summaries_, iterations_seen_.size(), other_runs_);
  }

 private:
  // The samples are flat structs (bounded strings are char arrays), so dds_take copies them
  // into these buffers: no loans, nothing to free.
  static constexpr int kBatch = 64;

  bool mine(const char* run) {
    if (o_.run_id.empty() || o_.run_id == run) return true;
    ++other_runs_;
    return false;
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  void report_status(dds_entity_t reader, const char* topic) {
    dds_subscription_matched_status_t m;
    if (dds_get_subscription_matched_status(reader, &m) == DDS_RETCODE_OK &&
        m.current_count_change != 0)
      std::fprintf(stderr, "fjm-monitor: [%.3f s] %s: %u writer(s) matched\n", elapsed(), topic,
                   m.current_count);
    dds_requested_incompatible_qos_status_t q;
    if (dds_get_requested_incompatible_qos_status(reader, &q) == DDS_RETCODE_OK &&
        q.total_count_change != 0)
      std::fprintf(stderr,
                   "fjm-monitor: [%.3f s] %s: a writer offers incompatible QoS (policy id %u)\n",
                   elapsed(), topic, q.last_policy_id);
  }
  long take_tracking() {
    long got = 0;
    int n;
    while ((n = dds_take(r_.tracking, track_ptr_, info_, kBatch, kBatch)) > 0) {
      for (int i = 0; i < n; ++i) {
        // !valid_data: no sample, only a change of state (e.g. the writer is gone).
        if (!info_[i].valid_data || !mine(track_buf_[i].run_id)) continue;
        ++track_received_;
        ++got;
        if (track_buf_[i].tick % o_.every == 0) {
          out_.tracking(track_buf_[i]);
          ++track_printed_;
        }
      }
    }
    return got;
  }
  long take_summaries() {
    long got = 0;
    int n;
    while ((n = dds_take(r_.summary, summary_ptr_, info_, kBatch, kBatch)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info_[i].valid_data || !mine(summary_buf_[i].run_id)) continue;
        ++summaries_;
        ++got;
        out_.summary(summary_buf_[i]);
        iterations_seen_.emplace(summary_buf_[i].run_id, summary_buf_[i].iteration);
      }
    }
    return got;
  }

  const Options& o_;
  const Readers r_;
  Printer out_;
  const Clock::time_point t0_ = Clock::now();
  long track_received_ = 0, track_printed_ = 0, summaries_ = 0, other_runs_ = 0;
  std::set<std::pair<std::string, int>> iterations_seen_;  // distinct (run, iteration) summaries
  fjm_TrackingError track_buf_[kBatch];
  fjm_IterationSummary summary_buf_[kBatch];
  void* track_ptr_[kBatch];
  void* summary_ptr_[kBatch];
  dds_sample_info_t info_[kBatch];
};

}  // namespace

std::optional<int> domain_from_env(const char* value) {
  if (!value || !*value) return 0;
  char* end = nullptr;
  const int domain = int(std::strtol(value, &end, 10));
  if (*end != '\0' || domain < 0 || domain > 232) return std::nullopt;
  return domain;
}

std::string num(double v, const char* fmt) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

Printer::Printer(bool csv, std::FILE* out) : csv_(csv), out_(out) {
  if (csv_) {  // one header per record kind, each starting with the kind
    std::fprintf(out_, "tracking,run_id,iteration");
    for (const char* name : fjm::kTrackingFieldNames) std::fprintf(out_, ",%s", name);
    std::fprintf(out_, "\n");
    std::fprintf(out_,
                 "summary,run_id,iteration,J,max_abs_e1_after_Ts,violated,abort_tick,delta_T,"
                 "wall_time_s,ticks\n");
  }
}

void Printer::tracking(const fjm_TrackingError& e) {
  if (csv_) {
    std::fprintf(out_, "tracking,%s,%d", e.run_id, e.iteration);
    for_each_field(e, [this](const char*, auto v) {
      if constexpr (std::is_integral_v<decltype(v)>)
        std::fprintf(out_, ",%d", int(v));
      else
        std::fprintf(out_, ",%s", num(v).c_str());
    });
    std::fprintf(out_, "\n");
    return;
  }
  if (!tracking_header_) {
    std::fprintf(out_, "%-12s %4s %6s %7s", "run", "k", "tick", "t");
    for (const char* h : fjm::kTrackingFieldNames)
      if (is_signal(h)) std::fprintf(out_, " %11s", h);
    std::fprintf(out_, "\n");
    tracking_header_ = true;
  }
  std::fprintf(out_, "%-12s %4d %6d %7s", e.run_id, e.iteration, e.tick, num(e.t, "%.4f").c_str());
  for_each_field(e, [this](const char* name, auto v) {
    if (is_signal(name)) std::fprintf(out_, " %11s", num(double(v), "%.4g").c_str());
  });
  std::fprintf(out_, "\n");
}

void Printer::summary(const fjm_IterationSummary& s) {
  if (csv_) {
    std::fprintf(out_, "summary,%s,%d,%s,%s,%d,%d,%s,%s,%d\n", s.run_id, s.iteration,
                 num(s.J).c_str(), num(s.max_abs_e1_after_Ts).c_str(), s.violated ? 1 : 0,
                 s.abort_tick, num(s.delta_T).c_str(), num(s.wall_time_s).c_str(), s.ticks);
    return;
  }
  std::fprintf(out_, "%-12s %4s %14s %14s %8s %10s %14s %10s %6s\n", "== summary", "k", "J",
               "max|e1|>=Ts", "violated", "abort_tick", "delta_T", "wall [s]", "ticks");
  std::fprintf(out_, "%-12s %4d %14s %14s %8s %10d %14s %10s %6d\n", s.run_id, s.iteration,
               num(s.J, "%.6e").c_str(), num(s.max_abs_e1_after_Ts, "%.6e").c_str(),
               s.violated ? "yes" : "no", s.abort_tick, num(s.delta_T, "%.6e").c_str(),
               num(s.wall_time_s, "%.3f").c_str(), s.ticks);
  tracking_header_ = false;
}

int run(const Options& o, const volatile std::sig_atomic_t& stop) {
  const auto [participant, rc_participant] = make_participant(o);
  if (rc_participant != fjm::kExitOk) return rc_participant;
  const Readers readers = make_readers(participant);
  std::fprintf(stderr, "fjm-monitor: domain %d, run %s, waiting for the controller's writers\n",
               o.domain, o.run_id.empty() ? "(all)" : o.run_id.c_str());

  Watcher watcher(o, readers);
  auto last_data = Clock::now();
  auto done_at = Clock::time_point::max();  // when --iterations was reached
  int rc = fjm::kExitOk;
  while (!stop) {
    dds_waitset_wait(readers.waitset, nullptr, 0, DDS_MSECS(100));
    watcher.report_status();
    const long got = watcher.take();
    const auto now = Clock::now();
    if (got > 0) last_data = now;
    if (o.iterations > 0 && watcher.iterations_seen() >= o.iterations &&
        done_at == Clock::time_point::max())
      done_at = now;
    // After the last summary, linger until 0.3 s of silence (at most 2 s): the tracking samples
    // of the last iteration come on another topic and may still be on their way.
    if (done_at != Clock::time_point::max() && (now - last_data > std::chrono::milliseconds(300) ||
                                                now - done_at > std::chrono::seconds(2)))
      break;
    if (o.timeout > 0 && now - last_data > std::chrono::duration<double>(o.timeout)) {
      std::fprintf(stderr, "fjm-monitor: nothing arrived for %g s on domain %d: giving up\n",
                   o.timeout, o.domain);
      rc = fjm::kExitError;
      break;
    }
  }
  if (stop && o.iterations > 0 && watcher.iterations_seen() < o.iterations)
    rc = fjm::kExitInterrupted;
  watcher.print_counts();
  dds_delete(participant);  // deletes the readers, topics and waitset with it
  return rc;
}

}  // namespace fjm::monitor

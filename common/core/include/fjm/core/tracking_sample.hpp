// The tracking record: one tick of the tracking signals, declared ONCE. Everything that carries
// it is derived from FJM_TRACKING_FIELDS: the struct below, the wire conversion (the IDL type
// TrackingError has accessors of the same names, fjm/protocol/protocol.hpp), the history database's
// traces columns, binds and reads (fjm/store/store.hpp), and the CSV of `fjm-sim --trace` and
// `fjm-history export --what trace` (tracking_csv_header / append_tracking_csv below), which
// therefore agree column for column. Adding a field here (and to idl/fjm.idl) adds it everywhere;
// the traces table of an existing database then needs a schema migration (store.cpp).
//
// String formatting only (no I/O).
#pragma once

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

// X(type, name, meaning): in wire, table and CSV order. type is int or double.
#define FJM_TRACKING_FIELDS(X)                                                   \
  X(int, tick, "tick index i (t = i dt)")                                        \
  X(double, t, "time [s]")                                                       \
  X(double, y_d, "reference y_d,k(t)")                                           \
  X(double, x1, "link angle")                                                    \
  X(double, e1, "tracking error e1 = x1 - y_d")                                  \
  X(double, e_r, "desired error trajectory (17)-(18)")                           \
  X(double, eps1, "constrained error eps1 = e1 - e_r (M1: |eps1| < kc)")         \
  X(double, s, "filtered error s of (25)")                                       \
  X(double, lower, "band y_d + e_r - kc (NaN without kc)")                       \
  X(double, upper, "band y_d + e_r + kc (NaN without kc)")                       \
  X(double, u, "computed torque (NaN at an abort tick: no control computed)")    \
  X(double, u_sat, "applied torque sat(u) (NaN at an abort tick)")

namespace fjm {

// One tick of the tracking signals, for traces and the tracking-error topic. (No default member
// initialisers: Controller::step sets every field, and zero-filling this on every tick costs a
// measurable share of the tick.)
struct TrackingSample {
#define FJM_TRACKING_MEMBER(type, name, doc) type name;
  FJM_TRACKING_FIELDS(FJM_TRACKING_MEMBER)
#undef FJM_TRACKING_MEMBER
};

#define FJM_TRACKING_COUNT(type, name, doc) +1
inline constexpr int kTrackingFields = 0 FJM_TRACKING_FIELDS(FJM_TRACKING_COUNT);
#undef FJM_TRACKING_COUNT

#define FJM_TRACKING_NAME(type, name, doc) #name,
inline constexpr const char* kTrackingFieldNames[kTrackingFields] = {
    FJM_TRACKING_FIELDS(FJM_TRACKING_NAME)};
#undef FJM_TRACKING_NAME

#define FJM_TRACKING_DOC(type, name, doc) doc,
inline constexpr const char* kTrackingFieldDocs[kTrackingFields] = {
    FJM_TRACKING_FIELDS(FJM_TRACKING_DOC)};
#undef FJM_TRACKING_DOC

// f(name, member) for every field in order; member is int& / double& (const for a const sample).
template <class Sample, class F>
void for_each_tracking_field(Sample& s, F&& f) {
#define FJM_TRACKING_VISIT(type, name, doc) f(#name, s.name);
  FJM_TRACKING_FIELDS(FJM_TRACKING_VISIT)
#undef FJM_TRACKING_VISIT
}

// A CSV number: %.17g (round-trips every double), "nan" for any NaN (never "-nan").
inline std::string csv_double(double x) {
  if (std::isnan(x)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The tracking CSV (fjm-sim --trace, fjm-history export --what trace): one row per stored tick,
// "iteration" then the fields of FJM_TRACKING_FIELDS.
inline std::string tracking_csv_header() {
  std::string h = "iteration";
  for (const char* name : kTrackingFieldNames) (h += ',') += name;
  return h;
}

// Appends "k,tick,t,...,u_sat\n" to line.
inline void append_tracking_csv(std::string& line, int iteration, const TrackingSample& s) {
  line += std::to_string(iteration);
  struct Put {
    std::string& out;
    void operator()(const char*, int v) const { (out += ',') += std::to_string(v); }
    void operator()(const char*, double v) const { (out += ',') += csv_double(v); }
  };
  for_each_tracking_field(s, Put{line});
  line += '\n';
}

// The decimation of the stored trace (fjm-controller --trace-every, fjm-sim --trace / --db): every
// every-th tick and the iteration's last one (n, or the abort tick). The last one is known only
// when the iteration ends, so it is held back until then:
//   begin(); for each tick: if (offer(s)) keep(s);   after the iteration: if (held()) keep(*held());
class TraceDecimator {
 public:
  explicit TraceDecimator(int every) : every_(every < 1 ? 1 : every) {}
  void begin() { held_.reset(); }
  // True: keep s now. False: s is held (it is kept at the end if no later tick comes).
  bool offer(const TrackingSample& s) {
    if (s.tick % every_ == 0) {
      held_.reset();
      return true;
    }
    held_ = s;
    return false;
  }
  // The iteration's last sample if offer() did not keep it.
  const std::optional<TrackingSample>& held() const { return held_; }

 private:
  int every_;
  std::optional<TrackingSample> held_;
};

}  // namespace fjm

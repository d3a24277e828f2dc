// The one sample filter of every node: why a received sample was not used, counted per reason,
// the first of each (reason, run) logged at the caller's level and the others at debug, and one
// summary line for the node's final log. The checks every node applies (run id, finite numbers,
// iteration/attempt of the active trial, tick order) are here once.
#pragma once

#include <spdlog/spdlog.h>

#include <array>
#include <cstdint>
#include <set>
#include <string>

namespace fjm::nodes {

enum class Reject : int {
  ForeignRun,   // another run id (another robot or task on the same domain)
  Stale,        // an iteration or attempt that is not the active trial (a late or dead sample)
  OutOfOrder,   // not the tick expected next
  NonFinite,    // NaN or infinity in a number
  Malformed,    // inconsistent sample (sizes, ranges): rejected
  UnknownRun,   // a run the memory does not know
  Committed,    // for an iteration that is already committed
  Duplicate,    // already received
  OutOfRange,   // a tick, time or iteration outside the run's range: rejected
  kCount
};

// "of other runs", "stale", ... (the words of the summary line).
const char* to_string(Reject r);

class SampleFilter {
 public:
  // Counts one rejected sample and logs "ignored: <reason> (run 'ID'[, detail])"; the first of
  // each (reason, run) at `level`, the others at debug.
  void reject(Reject r, const std::string& run_id, const std::string& detail = {},
              spdlog::level::level_enum level = spdlog::level::debug);

  // The shared checks: true if the sample passes; otherwise counted (and logged) as rejected.
  bool same_run(const std::string& sample_run, const std::string& mine);
  bool finite(bool all_finite, const std::string& run_id, const std::string& what);
  bool active_trial(bool active, int iteration, std::uint32_t attempt, int want_iteration,
                    std::uint32_t want_attempt, const std::string& run_id);
  bool in_order(int tick, int want_tick, const std::string& run_id);

  long count(Reject r) const { return counts_[std::size_t(r)]; }
  long total() const;
  // "12 of other runs, 0 stale, 1 out of order, 0 non-finite" (the four lockstep reasons always,
  // the others when nonzero).
  std::string summary() const;

 private:
  std::array<long, std::size_t(Reject::kCount)> counts_{};
  std::set<std::string> warned_;
};

}  // namespace fjm::nodes

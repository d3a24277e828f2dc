#include "fjm/nodes/sample_filter.hpp"

namespace fjm::nodes {

const char* to_string(Reject r) {
  switch (r) {
    case Reject::ForeignRun: return "of other runs";
    case Reject::Stale: return "stale";
    case Reject::OutOfOrder: return "out of order";
    case Reject::NonFinite: return "non-finite";
    case Reject::Malformed: return "malformed";
    case Reject::UnknownRun: return "of unknown runs";
    case Reject::Committed: return "of committed iterations";
    case Reject::Duplicate: return "duplicate";
    case Reject::OutOfRange: return "out of range";
    case Reject::kCount: break;
  }
  return "?";
}

void SampleFilter::reject(Reject r, const std::string& run_id, const std::string& detail,
                          spdlog::level::level_enum level) {
  ++counts_[std::size_t(r)];
  const bool first = warned_.insert(std::to_string(int(r)) + '\n' + run_id).second;
  if (!first) level = spdlog::level::debug;
  if (!spdlog::should_log(level)) return;
  spdlog::log(level, "ignored: {} sample (run '{}'{}{}){}", to_string(r), run_id,
              detail.empty() ? "" : ", ", detail,
              first && level > spdlog::level::debug ? " [further ones at debug level]" : "");
}

bool SampleFilter::same_run(const std::string& sample_run, const std::string& mine) {
  if (sample_run == mine) return true;
  reject(Reject::ForeignRun, sample_run);
  return false;
}

bool SampleFilter::finite(bool all_finite, const std::string& run_id, const std::string& what) {
  if (all_finite) return true;
  reject(Reject::NonFinite, run_id, what + " has a non-finite number: rejected", spdlog::level::err);
  return false;
}

bool SampleFilter::active_trial(bool active, int iteration, std::uint32_t attempt,
                                int want_iteration, std::uint32_t want_attempt,
                                const std::string& run_id) {
  if (active && iteration == want_iteration && attempt == want_attempt) return true;
  reject(Reject::Stale, run_id);
  return false;
}

bool SampleFilter::in_order(int tick, int want_tick, const std::string& run_id) {
  if (tick == want_tick) return true;
  reject(Reject::OutOfOrder, run_id);
  return false;
}

long SampleFilter::total() const {
  long t = 0;
  for (long c : counts_) t += c;
  return t;
}

std::string SampleFilter::summary() const {
  std::string out;
  for (int i = 0; i < int(Reject::kCount); ++i) {
    const auto r = Reject(i);
    if (i > int(Reject::NonFinite) && counts_[std::size_t(i)] == 0) continue;
    if (!out.empty()) out += ", ";
    out += std::to_string(counts_[std::size_t(i)]) + " " + to_string(r);
  }
  return out;
}

}  // namespace fjm::nodes

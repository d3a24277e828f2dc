#include "fjm/nodes/sole_writer.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

#include "internal.hpp"

namespace fjm::nodes {

namespace {
thread_local Source t_source;
}

std::string to_string(const Source& s) {
  if (!s.known) return "unknown";
  std::string out;
  char b[4];
  for (std::size_t i = 0; i < s.prefix.size(); ++i) {
    std::snprintf(b, sizeof b, i ? ".%02x" : "%02x", s.prefix[i]);
    out += b;
  }
  return out;
}

const Source& sample_source() { return t_source; }

SampleSourceScope::SampleSourceScope(const Source& s) : previous_(t_source) { t_source = s; }
SampleSourceScope::~SampleSourceScope() { t_source = previous_; }

bool SoleWriter::first_of_trial(std::uint64_t trial, const std::string& run_id, const char* what,
                                long n) {
  const Source& src = sample_source();
  if (!src.known) return true;
  if (trial != trial_) {
    trial_ = trial;
    owner_ = src;
    return true;
  }
  return src == owner_ || refuse(run_id, what, n);
}

bool SoleWriter::from_owner(const std::string& run_id, const char* what, long n) {
  const Source& src = sample_source();
  return !src.known || !owner_.known || src == owner_ || refuse(run_id, what, n);
}

bool SoleWriter::refuse(const std::string& run_id, const char* what, long n) {
  ++refused_;
  const Source& src = sample_source();
  if (warned_.size() < kMaxNamed && warned_.insert(src).second)
    spdlog::warn("{} {} of run '{}' from participant {} ignored: this trial's {} is participant {} "
                 "(a second {} on the run?); further samples of it are counted only",
                 what, n, detail::shown(run_id),
                 to_string(src), role_, to_string(owner_), role_);
  return false;
}

std::string SoleWriter::summary() const {
  if (refused_ == 0) return "";
  return std::to_string(refused_) + " samples of another participant than the trial's " + role_ +
         " (" + std::to_string(warned_.size()) + (warned_.size() >= kMaxNamed ? "+" : "") +
         " participant(s))";
}

}  // namespace fjm::nodes

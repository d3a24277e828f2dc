#include "fjm/core/learning_trajectory.hpp"

#include <cinttypes>
#include <cstdio>

namespace fjm {

std::uint64_t checksum(const LearningTrajectory& lt) {
  std::uint64_t h = 14695981039346656037ull;
  auto fnv = [&h](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  fnv(lt.theta.data(), lt.theta.size() * sizeof(double));
  fnv(lt.delta.data(), lt.delta.size() * sizeof(double));
  if (!lt.model.empty()) fnv(lt.model.data(), lt.model.size() * sizeof(double));
  return h;
}

void carry_model_after_abort(LearningTrajectory& prev, bool has_prev,
                             const LearningTrajectory& aborted) {
  if (!has_prev || prev.samples() != aborted.samples()) prev.resize(aborted.n);
  prev.iteration = aborted.iteration;
  prev.model = aborted.model;
}

std::string checksum_hex(std::uint64_t c) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, c);
  return buf;
}

}  // namespace fjm

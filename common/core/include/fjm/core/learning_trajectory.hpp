// The learned state of one iteration as it is stored, sent and restored: theta_hat(t_i) and
// delta_hat(t_i) for every tick, and the one checksum that proves two copies are the same bits
// (the controller computes it on what it sends, the learning memory on what it stored).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fjm/core/fuzzy.hpp"

namespace fjm {

// Per-tick learning samples of one iteration: theta_hat(t_i) (row-major, kRules per tick) and
// delta_hat(t_i) for i = 0..n.
struct LearningTrajectory {
  int iteration = -1;
  int n = 0;  // last tick index; n + 1 samples
  std::vector<double> theta;
  std::vector<double> delta;
  // The model identifier's state at the end of the iteration (a, b, P00, P01, P11;
  // fjm/core/identifier.hpp), carried to the next iteration; empty without controller.model_adaptation.
  std::vector<double> model;

  void resize(int n_ticks) {
    n = n_ticks;
    theta.assign(std::size_t(n + 1) * kRules, 0.0);
    delta.assign(std::size_t(n + 1), 0.0);
  }
  std::size_t samples() const { return delta.size(); }
  const double* theta_at(int i) const { return theta.data() + std::size_t(i) * kRules; }
  double* theta_at(int i) { return theta.data() + std::size_t(i) * kRules; }
};

// controller.on_abort: last_completed with controller.model_adaptation: after aborted
// iteration `aborted`, `prev` (the last completed iteration's learning; has_prev false: none)
// becomes what the next iteration learns from, and what is committed for the aborted one: the
// last completed theta_hat, delta_hat (zeros if none) with the aborted trial's model state (its
// identification data are valid; only the learning law's estimates are not), iteration =
// aborted.iteration. The in-process and distributed controllers call it alike.
void carry_model_after_abort(LearningTrajectory& prev, bool has_prev,
                             const LearningTrajectory& aborted);

// FNV-1a 64 over the bytes of theta then delta, then model if it is not empty (IEEE doubles,
// host order): the controller and the learning memory both compute it on what they hold, so a
// commit confirms every bit was stored.
// The only checksum of the project (LearningCommitted.checksum, iterations.checksum).
std::uint64_t checksum(const LearningTrajectory& lt);
// 16 lowercase hex digits, as stored in the history database.
std::string checksum_hex(std::uint64_t c);

}  // namespace fjm

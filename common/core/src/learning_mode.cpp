#include "fjm/core/learning_mode.hpp"

#include <cmath>

namespace fjm {

const char* to_string(LearningMode m) {
  switch (m) {
    case LearningMode::Learn:
      return "learn";
    case LearningMode::Freeze:
      return "freeze";
    case LearningMode::LearnUntil:
      return "learn_until";
  }
  return "learn";
}

void LearningSchedule::observe(int k, double J, bool aborted) {
  if (mode_ != LearningMode::LearnUntil || k <= last_k_) return;
  last_k_ = k;
  if (frozen_) {
    if (aborted || (resume_ > 0 && J > resume_)) {
      frozen_ = false;
      small_ = 0;
      last_J_ = aborted ? std::numeric_limits<double>::quiet_NaN() : J;
    }
    return;
  }
  if (aborted) {
    small_ = 0;
    last_J_ = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (std::isfinite(last_J_) && last_J_ > 0) {
    const double improvement = 100.0 * (last_J_ - J) / last_J_;
    small_ = improvement < x_ ? small_ + 1 : 0;
  }
  last_J_ = J;
  if (small_ >= m_) frozen_ = true;
}

}  // namespace fjm

// Learning modes (controller.learning_mode; an option beyond the paper, default learn = the
// contract): which iterations update the learned estimates.
//
//   learn        every iteration learns (the paper's law).
//   freeze       no iteration learns: iteration k plays back iteration k-1's learned trajectories,
//                theta_hat(t_i) = theta_prev(t_i), delta_hat(t_i) = delta_prev(t_i) at every tick
//                (no Euler step, no alignment; zero before the first iteration), and the model
//                identification (controller.model_adaptation) is held at the carried state.
//                What is committed for a frozen iteration is what it applied: prev, bit for bit.
//   learn_until  learns until J stops improving, then freezes. With x = learn_until_improvement
//                [%], m = learn_until_iterations and J_r = learn_until_resume, after each
//                iteration k that learned and did not abort, with J_p the J of the iteration
//                before it (if that one did not abort):
//                    improvement_k = 100 (J_p - J_k) / J_p;   c <- improvement_k < x ? c + 1 : 0
//                an abort sets c = 0; when c reaches m the following iterations are frozen. A
//                frozen iteration that aborts, or whose J exceeds J_r (J_r > 0), makes the next
//                one learn again (c = 0, J_p = its J).
//
// The schedule depends only on the sequence of (J, aborted) of the iterations run so far, so a
// resumed run rebuilds it by replaying the stored iterations (LearningSchedule::observe), and an
// iteration observed twice (a repeated attempt) counts once.
#pragma once

#include <limits>

#include "fjm/core/scenario.hpp"

namespace fjm {

// "learn", "freeze", "learn_until": the scenario key's names.
const char* to_string(LearningMode m);

class LearningSchedule {
 public:
  LearningSchedule() = default;
  explicit LearningSchedule(const ControllerParams& p)
      : mode_(p.learning_mode),
        x_(p.learn_until_improvement),
        m_(int(p.learn_until_iterations)),
        resume_(p.learn_until_resume) {}

  LearningMode mode() const { return mode_; }
  // Whether the next iteration learns.
  bool learns() const { return mode_ == LearningMode::Learn || (mode_ == LearningMode::LearnUntil && !frozen_); }
  // Iteration k that just ran (its J and whether it aborted); it learned iff learns() said so
  // before it. Iterations are observed in order; k not above the last one observed (a repeated
  // attempt of an iteration) is ignored.
  void observe(int k, double J, bool aborted);
  // learn_until: consecutive learning iterations with an improvement below x (c above).
  int small_improvements() const { return small_; }

 private:
  LearningMode mode_ = LearningMode::Learn;
  double x_ = 1.0;
  int m_ = 3;
  double resume_ = 0;
  int last_k_ = -1;
  bool frozen_ = false;
  int small_ = 0;
  double last_J_ = std::numeric_limits<double>::quiet_NaN();  // J_p (NaN: none, or an abort)
};

}  // namespace fjm

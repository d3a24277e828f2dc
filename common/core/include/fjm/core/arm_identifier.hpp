// Online identification of an arm's inertial parameters pi = (m_i, m_i lc_i, I_i) for the
// controller's transform (model adaptation for arms; controller.model_adaptation). The chain's
// dynamics are linear in pi (fjm/core/arm.hpp):
//
//     tau = K (theta - q) = Y(q, q', q'') pi.
//
// The link acceleration of tick i-1 is the central difference (q'_i - q'_{i-2}) / (2 dt) of the
// measured velocities (O(dt^2); the arm has no sensor model yet, its velocities are exact). Each
// column of Y and tau go through the same first-order low-pass (bandwidth w = filter_bandwidth,
// unit DC gain, started on its first value each iteration), so filtered Y and filtered tau obey
// the same linear relation. From tick W = ceil(10 / (w dt)) on, recursive least squares with one
// update per joint row (residual std s_j = accel_noise Mh_jj(0), forgetting per tick):
//
//     g = P phi,  r = s_j^2 + phi^T g,  pi <- pi + g (y - phi^T pi) / r,  P <- P - g g^T / r.
//
// Prior: pi = the nominal model's, P = diag((prior_std pi0)^2). Parameters the joint torques do
// not determine (link 1's mass, for one) keep their prior. The state (pi, P's upper triangle) is
// carried from iteration to iteration; the values the transform uses are clamped to
// [pi0 / 2, 2 pi0] (a guard). reanchor_time has no arm counterpart (validate() refuses it).
#pragma once

#include <vector>

#include "fjm/core/arm.hpp"
#include "fjm/core/scenario.hpp"

namespace fjm {

class ArmIdentifier {
 public:
  ArmIdentifier(const ModelAdaptation& p, const ArmParams& nominal, double dt);
  // Doubles of the carried state: 3 n parameters and the (3 n)(3 n + 1) / 2 of P's upper triangle.
  int state_dim() const { return np_ + np_ * (np_ + 1) / 2; }
  // carried: the previous iteration's state (state_dim() values), or nullptr / empty: the prior.
  void begin_iteration(const std::vector<double>* carried);
  // Tick i's measured state, ticks in order from 0.
  void observe(int tick, const ArmState& x);
  const std::vector<double>& estimate() const { return pi_; }
  // The clamped parameters the transform uses.
  const std::vector<double>& used() const { return used_; }
  void state_into(std::vector<double>& out) const;
  int warmup_ticks() const { return warmup_; }

 private:
  ArmDynamics dyn_;
  int n_, np_;
  double dt_, c_, lambda_;
  int warmup_;
  std::vector<double> pi0_, prior_var_, sigma2_, pi_, used_, P_, fY_, ft_;
  ArmState prev1_, prev2_;
  int last_tick_ = -1;
};

}  // namespace fjm

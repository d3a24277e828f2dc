// Online identification of the controller-side model coefficients a = K/I and b = MgL/I
// (model adaptation; scenario block controller.model_adaptation, fjm/core/scenario.hpp).
//
// The link equation (1)-(3), x1'' = -a (x1 - x3) - b sin x1, is linear in (a, b). Every signal
// v in {x1, d = x1 - x3, sigma = sin x1} goes through the same discrete state-variable filter H,
// two cascaded first-order low-passes (double pole at w = filter_bandwidth, unit DC gain):
//
//     c = 1 - exp(-w dt),   f1 <- f1 + c (v_i - f1),   f2 <- f2 + c (f1 - f2),   H[v]_i = f2,
//
// started at rest on v(0) in every iteration. H commutes with the second difference, so the
// filtered link acceleration at tick i-1 comes from the filtered angle alone (no velocity, whose
// noise a derivative would amplify):
//
//     A_{i-1} = (H[x1]_i - 2 H[x1]_{i-1} + H[x1]_{i-2}) / dt^2 = H[x1'']_{i-1} + O(dt^2)
//     y = -A_{i-1} = a H[d]_{i-1} + b H[sigma]_{i-1} = phi^T theta,   theta = (a, b).
//
// theta is estimated by recursive least squares (forgetting lambda, per tick), from tick
// W = ceil(10 / (w dt)) on (the start-up transient of H has decayed to (1 + 10) e^-10 = 5e-4):
//
//     g = P phi,  r = lambda + phi^T g,  theta <- theta + g (y - phi^T theta) / r,
//     P <- (P - g g^T / r) / lambda.
//
// Prior (fresh run): theta = (a0, b0) of the nominal model, P = diag((p a0)^2, (p b0)^2) / s^2
// (p = prior_std, s = accel_noise): RLS is then the Bayesian estimate with that prior and a
// residual of std s. The state (a, b, P00, P01, P11) is carried from iteration to iteration
// (LearningTrajectory::model: learned state, persisted and restored like theta_hat). The values
// the transform uses are clamped to [x0 / 2, 2 x0] of the nominal ones (a guard against a
// diverged estimate; no measured case comes near it).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "fjm/core/scenario.hpp"

namespace fjm {

// Doubles of the identifier's carried state: a, b, P00, P01, P11.
inline constexpr int kModelStateDim = 5;

class ModelIdentifier {
 public:
  ModelIdentifier() = default;
  // a0, b0: the nominal K/I and MgL/I.
  ModelIdentifier(const ModelAdaptation& p, double a0, double b0, double dt);

  // Starts an iteration: carried = the previous iteration's state (kModelStateDim values), or
  // empty/nullptr for the prior. The filters restart at the first observe().
  void begin_iteration(const std::vector<double>* carried);
  // Tick i's measured state (ticks in order from 0): updates the filters and, from tick W on,
  // the estimates. A non-finite state is ignored (the iteration is invalid anyway).
  void observe(int tick, double x1, double d, double sin_x1);

  double a_hat() const { return theta_[0]; }
  double b_hat() const { return theta_[1]; }
  // max(|a - a(0)| / a0, |b - b(0)| / b0): how far the estimates moved since begin_iteration.
  double moved() const {
    return std::max(std::fabs(theta_[0] - start_[0]) / a0_, std::fabs(theta_[1] - start_[1]) / b0_);
  }
  // The clamped values transform (10) uses.
  double a_used() const { return clamp(theta_[0], a0_); }
  double b_used() const { return clamp(theta_[1], b0_); }
  // (a, b, P00, P01, P11).
  std::vector<double> state() const;
  void state_into(std::vector<double>& out) const;
  int warmup_ticks() const { return warmup_; }

 private:
  static double clamp(double v, double v0) {
    return v < 0.5 * v0 ? 0.5 * v0 : (v > 2.0 * v0 ? 2.0 * v0 : v);
  }

  double a0_ = 0, b0_ = 0, dt_ = 0, c_ = 0, lambda_ = 1;
  double p00_0_ = 0, p11_0_ = 0;
  int warmup_ = 0;
  std::array<double, 2> theta_{}, start_{};
  double P00_ = 0, P01_ = 0, P11_ = 0;
  // Filter states (f1, f2) of x1, d, sigma; H[x1] at i-1, i-2; H[d], H[sigma] at i-1.
  std::array<double, 2> fx_{}, fd_{}, fs_{};
  double hx1_ = 0, hx2_ = 0, hd1_ = 0, hs1_ = 0;
};

}  // namespace fjm

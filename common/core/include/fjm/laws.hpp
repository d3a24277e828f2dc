// The three learning control laws behind one interface (Crocoddyl-style: one abstract base,
// concrete variants). Each law holds its estimates (theta_hat, delta_hat) and the previous
// iteration's trajectories theta_prev(t_i), delta_prev(t_i).
//
// M1 (proposed, (27) (34) (36) (37)), with rho = 1/(kc^2 - eps1^2):
//   u = -c1 s / rho - delta_hat sw(s rho) - theta_hat . phi
//   (1 - zeta) theta_hat' = -zeta theta_hat + zeta theta_prev(t) + eta s rho phi
//   (1 - alpha) delta_hat' = -alpha delta_hat + alpha delta_prev(t) + beta |s rho|
// M2 (fuzzy AILC without constraint (55)-(57)):
//   u = -c1 s - theta_hat . phi - delta_hat tanh(s/iota)
//   (1 - zeta) theta_hat' = -zeta theta_hat + zeta theta_prev(t) + eta s phi
//   (1 - alpha) delta_hat' = -alpha delta_hat + alpha delta_prev(t) + beta s tanh(s/iota)
// M3 (robust AILC (58)-(59)); f_hat is stored as delta_hat, theta stays zero:
//   u = -c1 s - f_hat sw(s)
//   (1 - zeta) f_hat' = -zeta f_hat + zeta f_prev(t) + eta |s|
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "fjm/fuzzy.hpp"
#include "fjm/learning_trajectory.hpp"
#include "fjm/scenario.hpp"

namespace fjm {

// What a law needs of one tick (no initialisers: built on every tick, every field set).
struct TickSignals {
  double eps1;
  double s;
  Basis phi;
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  virtual Method method() const = 0;

  // Starts an iteration: prev is the previous iteration's learning trajectory (nullptr: all zero,
  // the first iteration); it is read, not copied, and must stay alive until the iteration ends.
  // Estimates are aligned: theta_hat_k(0) = theta_hat_{k-1}(T).
  void begin_iteration(const LearningTrajectory* prev, int n);

  // u_i from the estimates at t_i.
  virtual double control(const TickSignals& sig) const = 0;
  // Explicit Euler step of the estimates from tick i to i + 1.
  virtual void advance(int tick, const TickSignals& sig, double dt) = 0;

  const Basis& theta() const { return theta_; }
  double delta() const { return delta_; }

 protected:
  explicit ControlLaw(const ControllerParams& p) : p_(p) {}
  double sw(double v) const;  // tanh(v/iota) or sign(v)
  double prev_delta(int i) const { return prev_ ? prev_->delta[std::size_t(i)] : 0.0; }
  const double* prev_theta(int i) const { return prev_ ? prev_->theta_at(i) : zeros_.data(); }

  ControllerParams p_;
  Basis theta_{};
  double delta_ = 0;
  const LearningTrajectory* prev_ = nullptr;
  Basis zeros_{};
};

std::unique_ptr<ControlLaw> make_law(const ControllerParams& p);

}  // namespace fjm

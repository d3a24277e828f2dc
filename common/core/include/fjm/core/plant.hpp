// Flexible-joint plant (eq. 1-3): a Model (parameters, no state) and a small simulator holding
// the state. The plant step is separate from the controller step so that a process boundary can
// sit between them.
#pragma once

#include <cmath>

#include "fjm/core/fastmath.hpp"
#include "fjm/core/scenario.hpp"

namespace fjm {

class PlantModel {
 public:
  explicit PlantModel(const PlantParams& p);

  double sat(double u) const { return u < u_min_ ? u_min_ : (u > u_max_ ? u_max_ : u); }
  // x' for a held (already saturated) torque.
  State derivative(const State& x, double u_sat) const;
  // One classic RK4 step over dt with sat(u) held (zero-order hold).
  State rk4_step(const State& x, double u_sat, double dt) const {
    return rk4_step(x, u_sat, dt, fm::sin(x[0]));
  }
  // The same with sin_x1 = fm::sin(x[0]) computed by the caller (the in-process simulator
  // shares the controller's: one sine less per tick, the same bits).
  State rk4_step(const State& x, double u_sat, double dt, double sin_x1) const {
    return rk4_step(x, u_sat, dt, rk4_sines(x, dt, sin_x1));
  }
  // The sines of the link angle at the four RK4 stages of a step from x. None depends on the
  // torque: the torque enters the motor's acceleration, which reaches the link's angle only in
  // the next step (stage angles x1, x1 + h/2 x2, x1 + h/2 k2[0], x1 + h k3[0], where k2[0] and
  // k3[0] are stage velocities of the link, driven by sin and the spring, not by u). rk4_step
  // computes them first, then the stages: the same operations as stage after stage (the same
  // bits), but measured the in-process tick is about 16 % faster so (BM_Tick/M1: the CPU
  // overlaps the two sine chains with the torque's arithmetic).
  struct Rk4Sines {
    double s1, s2, s3, s4;
  };
  Rk4Sines rk4_sines(const State& x, double dt, double sin_x1) const;
  // One RK4 step with those sines.
  State rk4_step(const State& x, double u_sat, double dt, const Rk4Sines& s) const;

 private:
  double K_over_I_, MgL_over_I_, K_over_J_, inv_J_;
  double u_min_, u_max_;
};

class PlantSimulator {
 public:
  PlantSimulator(const PlantParams& p, double dt) : model_(p), dt_(dt) {}
  void reset(const State& x0) { x_ = x0; }
  const State& state() const { return x_; }
  // Applies sat(u) for one tick; returns the applied (saturated) torque.
  double step(double u) { return step(u, fm::sin(x_[0])); }
  // The same with sin_x1 = fm::sin(state()[0]) computed by the caller.
  double step(double u, double sin_x1) {
    const double us = model_.sat(u);
    x_ = model_.rk4_step(x_, us, dt_, sin_x1);
    return us;
  }
  const PlantModel& model() const { return model_; }

 private:
  PlantModel model_;
  double dt_;
  State x_{};
};

// Initial state of iteration k: plant.initial_state plus, if configured, the seeded drift.
State initial_state_for_iteration(const PlantParams& p, int k);

}  // namespace fjm

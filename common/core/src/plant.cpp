#include "fjm/core/plant.hpp"

#include <cmath>

#include "fjm/core/fastmath.hpp"

namespace fjm {

PlantModel::PlantModel(const PlantParams& p)
    : K_over_I_(p.K_over_I()),
      MgL_over_I_(p.MgL_over_I()),
      K_over_J_(p.K / p.J),
      inv_J_(1.0 / p.J),
      u_min_(p.u_min),
      u_max_(p.u_max) {}

namespace {

// x' with sin(x[0]) given.
inline State derivative_sin(const State& x, double u_sat, double sin_x1, double K_over_I,
                            double MgL_over_I, double K_over_J, double inv_J) {
  const double d13 = x[0] - x[2];
  return {x[1], -K_over_I * d13 - MgL_over_I * sin_x1, x[3], K_over_J * d13 + u_sat * inv_J};
}

}  // namespace

State PlantModel::derivative(const State& x, double u_sat) const {
  return derivative_sin(x, u_sat, fm::sin(x[0]), K_over_I_, MgL_over_I_, K_over_J_, inv_J_);
}

// The stage angles below are computed exactly as rk4_step computes them (the same operations in
// the same order), so its derivatives see these sines' arguments bit for bit.
PlantModel::Rk4Sines PlantModel::rk4_sines(const State& x, double dt, double sin_x1) const {
  const double h2 = 0.5 * dt;
  const double k1_1 = -K_over_I_ * (x[0] - x[2]) - MgL_over_I_ * sin_x1;  // k1[1]
  const double x2_0 = x[0] + h2 * x[1], x2_1 = x[1] + h2 * k1_1, x2_2 = x[2] + h2 * x[3];
  const double s2 = fm::sin(x2_0);
  const double k2_1 = -K_over_I_ * (x2_0 - x2_2) - MgL_over_I_ * s2;  // k2[1]
  const double x3_0 = x[0] + h2 * x2_1;                               // k2[0] = x2_1
  const double x3_1 = x[1] + h2 * k2_1;
  const double s3 = fm::sin(x3_0);
  const double x4_0 = x[0] + dt * x3_1;  // k3[0] = x3_1
  return {sin_x1, s2, s3, fm::sin(x4_0)};
}

State PlantModel::rk4_step(const State& x, double u_sat, double dt, const Rk4Sines& s) const {
  const double h2 = 0.5 * dt;
  const auto d = [&](const State& y, double sin_y1) {
    return derivative_sin(y, u_sat, sin_y1, K_over_I_, MgL_over_I_, K_over_J_, inv_J_);
  };
  const State k1 = d(x, s.s1);
  State xt;
  for (int j = 0; j < 4; ++j) xt[j] = x[j] + h2 * k1[j];
  const State k2 = d(xt, s.s2);
  for (int j = 0; j < 4; ++j) xt[j] = x[j] + h2 * k2[j];
  const State k3 = d(xt, s.s3);
  for (int j = 0; j < 4; ++j) xt[j] = x[j] + dt * k3[j];
  const State k4 = d(xt, s.s4);
  State out;
  const double h6 = dt / 6.0;
  for (int j = 0; j < 4; ++j) out[j] = x[j] + h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  return out;
}

}  // namespace fjm

#include "fjm/plant.hpp"

#include <cmath>

#include "fjm/fastmath.hpp"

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

State PlantModel::rk4_step(const State& x, double u_sat, double dt, double sin_x1) const {
  const double h2 = 0.5 * dt;
  const State k1 = derivative_sin(x, u_sat, sin_x1, K_over_I_, MgL_over_I_, K_over_J_, inv_J_);
  State xt;
  for (int j = 0; j < 4; ++j) xt[j] = x[j] + h2 * k1[j];
  const State k2 = derivative(xt, u_sat);
  for (int j = 0; j < 4; ++j) xt[j] = x[j] + h2 * k2[j];
  const State k3 = derivative(xt, u_sat);
  for (int j = 0; j < 4; ++j) xt[j] = x[j] + dt * k3[j];
  const State k4 = derivative(xt, u_sat);
  State out;
  const double h6 = dt / 6.0;
  for (int j = 0; j < 4; ++j) out[j] = x[j] + h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  return out;
}

}  // namespace fjm

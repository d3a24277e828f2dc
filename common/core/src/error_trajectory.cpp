#include "fjm/core/error_trajectory.hpp"

namespace fjm {

ErrorTrajectory::ErrorTrajectory(const std::array<double, 4>& e0, double Ts) : Ts_(Ts) {
  const double g0 = e0[0], g1 = e0[1], g2 = e0[2] / 2.0, g3 = e0[3] / 6.0;
  const double T2 = Ts * Ts, T3 = T2 * Ts, T5 = T3 * T2, T6 = T5 * Ts, T7 = T6 * Ts, T8 = T7 * Ts,
               T9 = T8 * Ts;
  g_ = {g0,
        g1,
        g2,
        g3,
        0.0,
        -(126 * g0 + 70 * Ts * g1 + 35 * T2 * g2 + 15 * T3 * g3) / T5,
        (420 * g0 + 224 * Ts * g1 + 105 * T2 * g2 + 40 * T3 * g3) / T6,
        -(540 * g0 + 280 * Ts * g1 + 126 * T2 * g2 + 45 * T3 * g3) / T7,
        (315 * g0 + 160 * Ts * g1 + 70 * T2 * g2 + 24 * T3 * g3) / T8,
        -(70 * g0 + 35 * Ts * g1 + 15 * T2 * g2 + 5 * T3 * g3) / T9};
  for (int m = 0; m < 4; ++m) {
    for (int j = m; j < 10; ++j) {
      double f = 1.0;  // j! / (j-m)!
      for (int q = 0; q < m; ++q) f *= double(j - q);
      d_[m][j - m] = f * g_[j];
    }
  }
}

std::array<double, 4> ErrorTrajectory::at(double t) const {
  std::array<double, 4> r{0.0, 0.0, 0.0, 0.0};
  if (t > Ts_) return r;
  for (int m = 0; m < 4; ++m) {
    const auto& c = d_[m];
    double acc = c[9 - m];
    for (int j = 8 - m; j >= 0; --j) acc = acc * t + c[j];
    r[m] = acc;
  }
  return r;
}

double ErrorTrajectory::derivative(int m, double t) const {
  if (t > Ts_ || m < 0 || m > 9) return 0.0;
  double acc = 0.0;
  for (int j = 9; j >= m; --j) {
    double f = 1.0;
    for (int q = 0; q < m; ++q) f *= double(j - q);
    acc = acc * t + f * g_[j];
  }
  return acc;
}

}  // namespace fjm

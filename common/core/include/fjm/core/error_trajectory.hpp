// Desired error trajectory (17)-(18): a degree-9 polynomial on [0, Ts] that starts at the measured
// initial error (values and derivatives up to 3) and reaches zero with 4 vanishing derivatives at
// Ts; zero after Ts.
#pragma once

#include <array>

namespace fjm {

class ErrorTrajectory {
 public:
  ErrorTrajectory() = default;
  // e0 = [e1(0), e2(0), e3(0), e4(0)].
  ErrorTrajectory(const std::array<double, 4>& e0, double Ts);

  // [e_r, e_r', e_r'', e_r'''] at t (all 0 for t > Ts).
  std::array<double, 4> at(double t) const;
  // Derivative m = 0..9 at t, for tests (0 for t > Ts).
  double derivative(int m, double t) const;
  const std::array<double, 10>& gamma() const { return g_; }

 private:
  double Ts_ = 0;
  std::array<double, 10> g_{};
  // Coefficients of derivatives 0..3 (d_[m][j] multiplies t^j), for Horner evaluation.
  std::array<std::array<double, 10>, 4> d_{};
};

}  // namespace fjm

// Iteration-varying reference y_d,k(t) = offset + sum_j a_jk sin(w_jk t + phase_j), a_jk = A_j + dA_j k,
// w_jk = w_j + dw_j k, with its first three derivatives in closed form. With
// reference.ramp_iterations N > 0 (a ramped first trial, beyond the paper), r = min(1, (k + 1) / N):
//   y_d,k(t) = y_d,k(0) + r (sum_j a_jk (sin(w_jk t + phase_j) - sin phase_j)),
// i.e. amplitudes r a_jk and offset + (1 - r) sum_j a_jk sin phase_j (r = 1: the contract's bits).
#pragma once

#include <vector>

#include "fjm/core/scenario.hpp"

namespace fjm {

struct ReferenceSample {
  double y = 0, yd = 0, ydd = 0, yddd = 0;
};

class Reference {
 public:
  Reference(const ReferenceSpec& spec, int iteration);
  ReferenceSample at(double t) const;

  struct Term {
    double a, w, phase;
  };
  const std::vector<Term>& terms() const { return terms_; }
  double offset() const { return offset_; }

 private:
  double offset_;
  std::vector<Term> terms_;
};

// The reference at consecutive ticks t_i = i dt without a sin/cos per term and tick: the angle
// of each term is advanced by a rotation through w dt, and re-anchored with an exact sin/cos of
// (w t_i + phase) every kAnchor ticks (and on any tick that does not follow the previous one), so
// the rounding drift stays below about kAnchor ulps (measured: < 1e-14 relative, tests/core).
class ReferenceStepper {
 public:
  static constexpr int kAnchor = 32;
  ReferenceStepper() = default;
  ReferenceStepper(const Reference& ref, double dt);
  ReferenceSample at_tick(int i);

 private:
  struct Term {
    double a, w, phase, cw, sw;  // cw, sw = cos(w dt), sin(w dt)
    double aw, aw2, aw3;         // a w, a w^2, a w^3 (as Reference::at computes them)
    double sn, cs;               // sin, cos of the angle at the last tick
  };
  double offset_ = 0, dt_ = 0;
  std::vector<Term> terms_;
  int last_ = -2;
};

}  // namespace fjm

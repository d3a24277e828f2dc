// Fuzzy logic system (19)-(21) with memberships (60)-(62): N = 11 rules, rule l uses the l-th
// membership function on every input x1..x4.
//   mu_1(v)  = 1/(1 + exp(4(v + 5)))
//   mu_l(v)  = exp(-w (v + c_l)^2), l = 2..10, c = [4, 3, 2, 1, 0, -1, -2, -3, -4], w = 0.01
//   mu_11(v) = 1/(1 + exp(-6(v - 5)))
//   phi_l(x) = prod_i mu_l(x_i) / sum_l prod_i mu_l(x_i)
#pragma once

#include <array>

#include "fjm/core/scenario.hpp"

namespace fjm {

constexpr int kRules = 11;
using Basis = std::array<double, kRules>;

class FuzzyBasis {
 public:
  explicit FuzzyBasis(double width = 0.01);
  // Fast evaluation: the four Gaussian memberships of one rule multiply into one exponential,
  // exp(-w sum_i (x_i + c)^2) = exp(-w S2) * exp(-2 w S1)^c * exp(-4 w c^2) with S1 = sum x_i,
  // S2 = sum x_i^2, and the sigmoids share exp(2 x_i): 6 exponentials per call instead of 44,
  // evaluated in pairs (fm::exp_pair, the same bits as fm::exp).
  Basis operator()(const State& x) const;
  // Straightforward evaluation of the formulas above (44 exponentials), for tests.
  Basis reference(const State& x) const;
  double width() const { return w_; }

 private:
  double w_;
  std::array<double, 9> q_{};  // exp(-4 w c^2) for c = 4..-4
  double e20_, e30_;
};

}  // namespace fjm

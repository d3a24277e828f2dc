#include "fjm/core/fuzzy.hpp"

#include <cmath>

#include "fjm/core/fastmath.hpp"

namespace fjm {

namespace {
constexpr double center(int l) { return 5.0 - l; }  // rule index l = 1..9 (0-based) -> 4..-4
}  // namespace

FuzzyBasis::FuzzyBasis(double width) : w_(width), e20_(fm::exp(20.0)), e30_(fm::exp(30.0)) {
  for (int l = 1; l <= 9; ++l) {
    const double c = center(l);
    q_[l - 1] = fm::exp(-4.0 * w_ * c * c);
  }
}

Basis FuzzyBasis::operator()(const State& x) const {
  double s1 = 0.0, s2 = 0.0, den_lo = 1.0, num_hi = 1.0, den_hi = 1.0;
  const fm::ExpPairResult b01 = fm::exp_pair(2.0 * x[0], 2.0 * x[1]);
  const fm::ExpPairResult b23 = fm::exp_pair(2.0 * x[2], 2.0 * x[3]);
  const double bs[4] = {b01.a, b01.b, b23.a, b23.b};  // exp(2 x_i), fm::exp's bits
  for (int i = 0; i < 4; ++i) {
    const double v = x[i];
    s1 += v;
    s2 += v * v;
    const double b = bs[i];
    const double b3 = b * b * b;
    den_lo *= 1.0 + e20_ * (b * b);  // 1 + exp(4(v + 5))
    num_hi *= b3;                    // 1/(1 + exp(-6(v - 5))) = b^3 / (b^3 + e^30)
    den_hi *= b3 + e30_;
  }
  Basis p;
  p[0] = 1.0 / den_lo;
  p[10] = num_hi / den_hi;
  if (!(p[10] >= 0.0 && p[10] <= 1.0)) {  // inf/inf or 0/0 for |x_i| beyond ~50: per input
    p[10] = 1.0;
    for (int i = 0; i < 4; ++i) p[10] /= 1.0 + fm::exp(-6.0 * (x[i] - 5.0));
  }
  const fm::ExpPairResult e0r = fm::exp_pair(-w_ * s2, -2.0 * w_ * s1);
  const double e0 = e0r.a;
  const double r = e0r.b;  // factor per unit of c
  const double ri = 1.0 / r;
  // c = 0 is rule index 5; c > 0 (indices 4..1) use r^c, c < 0 (indices 6..9) use ri^|c|.
  p[5] = e0 * q_[4];
  double up = e0, dn = e0;
  for (int c = 1; c <= 4; ++c) {
    up *= r;
    dn *= ri;
    p[5 - c] = up * q_[4 - c];
    p[5 + c] = dn * q_[4 + c];
  }
  double sum = 0.0;
  for (double v : p) sum += v;
  const double inv = 1.0 / sum;
  for (double& v : p) v *= inv;
  return p;
}

Basis FuzzyBasis::reference(const State& x) const {
  Basis p;
  for (int l = 0; l < kRules; ++l) {
    double prod = 1.0;
    for (int i = 0; i < 4; ++i) {
      const double v = x[i];
      double mu;
      if (l == 0)
        mu = 1.0 / (1.0 + std::exp(4.0 * (v + 5.0)));
      else if (l == 10)
        mu = 1.0 / (1.0 + std::exp(-6.0 * (v - 5.0)));
      else
        mu = std::exp(-w_ * (v + center(l)) * (v + center(l)));
      prod *= mu;
    }
    p[l] = prod;
  }
  double sum = 0.0;
  for (double v : p) sum += v;
  for (double& v : p) v /= sum;
  return p;
}

}  // namespace fjm

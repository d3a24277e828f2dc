#include "fjm/core/identifier.hpp"

#include <cmath>

#include "fjm/core/fastmath.hpp"

namespace fjm {

ModelIdentifier::ModelIdentifier(const ModelAdaptation& p, double a0, double b0, double dt)
    : a0_(a0), b0_(b0), dt_(dt), c_(-fm::expm1(-p.filter_bandwidth * dt)), lambda_(p.forgetting) {
  const double s2 = p.accel_noise * p.accel_noise;
  p00_0_ = (p.prior_std * a0) * (p.prior_std * a0) / s2;
  p11_0_ = (p.prior_std * b0) * (p.prior_std * b0) / s2;
  warmup_ = int(std::ceil(10.0 / (p.filter_bandwidth * dt)));
  begin_iteration(nullptr);
}

void ModelIdentifier::begin_iteration(const std::vector<double>* carried) {
  if (carried && carried->size() == std::size_t(kModelStateDim)) {
    const std::vector<double>& c = *carried;
    theta_ = {c[0], c[1]};
    P00_ = c[2];
    P01_ = c[3];
    P11_ = c[4];
  } else {
    theta_ = {a0_, b0_};
    P00_ = p00_0_;
    P01_ = 0;
    P11_ = p11_0_;
  }
  start_ = theta_;
}

void ModelIdentifier::observe(int i, double x1, double d, double sx) {
  if (!(std::isfinite(x1) && std::isfinite(d) && std::isfinite(sx))) return;
  if (i == 0) {
    fx_ = {x1, x1};
    fd_ = {d, d};
    fs_ = {sx, sx};
    hx1_ = hx2_ = x1;
    hd1_ = d;
    hs1_ = sx;
    return;
  }
  auto step = [this](std::array<double, 2>& f, double v) {
    f[0] += c_ * (v - f[0]);
    f[1] += c_ * (f[0] - f[1]);
    return f[1];
  };
  const double hx = step(fx_, x1);
  const double hd = step(fd_, d);
  const double hs = step(fs_, sx);
  if (i >= warmup_) {
    // y = -A_{i-1} = a H[d]_{i-1} + b H[sigma]_{i-1}
    const double y = -(hx - 2.0 * hx1_ + hx2_) / (dt_ * dt_);
    const double p0 = hd1_, p1 = hs1_;
    const double g0 = P00_ * p0 + P01_ * p1;
    const double g1 = P01_ * p0 + P11_ * p1;
    const double r = lambda_ + p0 * g0 + p1 * g1;
    const double e = y - (p0 * theta_[0] + p1 * theta_[1]);
    theta_[0] += g0 * e / r;
    theta_[1] += g1 * e / r;
    const double il = 1.0 / lambda_;
    P00_ = (P00_ - g0 * g0 / r) * il;
    P01_ = (P01_ - g0 * g1 / r) * il;
    P11_ = (P11_ - g1 * g1 / r) * il;
  }
  hx2_ = hx1_;
  hx1_ = hx;
  hd1_ = hd;
  hs1_ = hs;
}

std::vector<double> ModelIdentifier::state() const {
  std::vector<double> v;
  state_into(v);
  return v;
}

void ModelIdentifier::state_into(std::vector<double>& out) const {
  out.assign({theta_[0], theta_[1], P00_, P01_, P11_});
}

}  // namespace fjm

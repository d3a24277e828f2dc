#include "fjm/laws.hpp"

#include <cmath>
#include <stdexcept>

namespace fjm {

void ControlLaw::begin_iteration(const LearningTrajectory* prev, int n) {
  if (prev) {
    if (prev->n != n || prev->samples() != std::size_t(n) + 1 ||
        prev->theta.size() != (std::size_t(n) + 1) * kRules)
      throw std::invalid_argument("previous learning trajectory has " +
                                  std::to_string(prev->samples()) + " samples, expected " +
                                  std::to_string(n + 1));
    prev_ = prev;
    const double* th = prev->theta_at(n);
    // M3 has no theta: its theta stays zero whatever the stored trajectory holds.
    for (int l = 0; l < kRules; ++l) theta_[l] = method() == Method::M3 ? 0.0 : th[l];
    delta_ = prev->delta[std::size_t(n)];
  } else {
    prev_ = nullptr;
    theta_.fill(0.0);
    delta_ = 0.0;
  }
}

double ControlLaw::sw(double v) const {
  if (p_.switching == Switching::Sign) return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
  return std::tanh(v / p_.iota);
}

namespace {

double dot(const Basis& a, const Basis& b) {
  double r = 0.0;
  for (int l = 0; l < kRules; ++l) r += a[l] * b[l];
  return r;
}

class LawM1 final : public ControlLaw {
 public:
  explicit LawM1(const ControllerParams& p) : ControlLaw(p), kc2_(*p.kc * *p.kc) {}
  Method method() const override { return Method::M1; }

  double control(const TickSignals& sig) const override {
    const double rho = 1.0 / (kc2_ - sig.eps1 * sig.eps1);
    const double sr = sig.s * rho;
    return -p_.c1 * sig.s / rho - delta_ * sw(sr) - dot(theta_, sig.phi);
  }

  void advance(int i, const TickSignals& sig, double dt) override {
    const double rho = 1.0 / (kc2_ - sig.eps1 * sig.eps1);
    const double sr = sig.s * rho;
    const double* tp = prev_theta(i);
    const double z = p_.zeta, a = p_.alpha;
    for (int l = 0; l < kRules; ++l) {
      const double d = (-z * theta_[l] + z * tp[l] + p_.eta * sr * sig.phi[l]) / (1.0 - z);
      theta_[l] += dt * d;
    }
    const double drive =
        p_.delta_law == DeltaLaw::Smooth ? sr * std::tanh(sr / p_.iota) : std::fabs(sr);
    const double dd = (-a * delta_ + a * prev_delta(i) + p_.beta * drive) / (1.0 - a);
    delta_ += dt * dd;
  }

 private:
  double kc2_;
};

class LawM2 final : public ControlLaw {
 public:
  explicit LawM2(const ControllerParams& p) : ControlLaw(p) {}
  Method method() const override { return Method::M2; }

  double control(const TickSignals& sig) const override {
    return -p_.c1 * sig.s - dot(theta_, sig.phi) - delta_ * std::tanh(sig.s / p_.iota);
  }

  void advance(int i, const TickSignals& sig, double dt) override {
    const double* tp = prev_theta(i);
    const double z = p_.zeta, a = p_.alpha;
    for (int l = 0; l < kRules; ++l) {
      const double d = (-z * theta_[l] + z * tp[l] + p_.eta * sig.s * sig.phi[l]) / (1.0 - z);
      theta_[l] += dt * d;
    }
    const double dd = (-a * delta_ + a * prev_delta(i) +
                       p_.beta * sig.s * std::tanh(sig.s / p_.iota)) /
                      (1.0 - a);
    delta_ += dt * dd;
  }
};

class LawM3 final : public ControlLaw {
 public:
  explicit LawM3(const ControllerParams& p) : ControlLaw(p) {}
  Method method() const override { return Method::M3; }

  double control(const TickSignals& sig) const override {
    return -p_.c1 * sig.s - delta_ * sw(sig.s);
  }

  void advance(int i, const TickSignals& sig, double dt) override {
    const double z = p_.zeta;
    const double d = (-z * delta_ + z * prev_delta(i) + p_.eta * std::fabs(sig.s)) / (1.0 - z);
    delta_ += dt * d;
  }
};

}  // namespace

std::unique_ptr<ControlLaw> make_law(const ControllerParams& p) {
  switch (p.method) {
    case Method::M1:
      if (!p.kc) throw std::invalid_argument("M1 needs kc");
      return std::make_unique<LawM1>(p);
    case Method::M2:
      return std::make_unique<LawM2>(p);
    case Method::M3:
      return std::make_unique<LawM3>(p);
  }
  throw std::invalid_argument("unknown method");
}

}  // namespace fjm

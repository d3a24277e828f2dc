// M1, the proposed error-tracking AILC with the constraint (27) (34) (36) (37); rho = 1/(kc^2 - eps1^2):
//   u = -c1 s / rho - delta_hat sw(s rho) - theta_hat . phi
//   (1 - zeta) theta_hat' = -zeta theta_hat + zeta theta_prev(t) + eta s rho phi
//   (1 - alpha) delta_hat' = -alpha delta_hat + alpha delta_prev(t) + beta |s rho|
//     (delta_law: smooth: beta s rho tanh(s rho / iota))
// It enforces |eps1| < kc: kc is required, a violation aborts the iteration by default.
#include <cmath>

#include "fjm/laws.hpp"

namespace fjm {
namespace {

class LawM1 final : public ControlLaw {
 public:
  explicit LawM1(const ControllerParams& p) : ControlLaw(p), kc2_(*p.kc * *p.kc) {}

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

}  // namespace

const LawSpec& law_m1() {
  static const LawSpec spec{
      "M1",
      LawSpec::Constraint::Enforced,
      {keys::c1(), keys::iota(), keys::zeta(), keys::eta(), keys::alpha(), keys::beta(),
       keys::switching(), keys::delta_law()},
      [](const ControllerParams& p) -> std::unique_ptr<ControlLaw> {
        return std::make_unique<LawM1>(p);
      }};
  return spec;
}

}  // namespace fjm

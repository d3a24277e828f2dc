// M2, the fuzzy AILC without constraint (55)-(57):
//   u = -c1 s - theta_hat . phi - delta_hat tanh(s/iota)
//   (1 - zeta) theta_hat' = -zeta theta_hat + zeta theta_prev(t) + eta s phi
//   (1 - alpha) delta_hat' = -alpha delta_hat + alpha delta_prev(t) + beta s tanh(s/iota)
// kc, when given, is only monitored. switching and delta_law are accepted and ignored (M2 always
// uses tanh and its own delta law).
#include <cmath>

#include "fjm/laws.hpp"

namespace fjm {
namespace {

class LawM2 final : public ControlLaw {
 public:
  explicit LawM2(const ControllerParams& p) : ControlLaw(p) {}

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

}  // namespace

const LawSpec& law_m2() {
  static const LawSpec spec{
      "M2",
      LawSpec::Constraint::Monitored,
      {keys::c1(), keys::iota(), keys::zeta(), keys::eta(), keys::alpha(), keys::beta(),
       keys::switching(), keys::delta_law()},
      [](const ControllerParams& p) -> std::unique_ptr<ControlLaw> {
        return std::make_unique<LawM2>(p);
      }};
  return spec;
}

}  // namespace fjm

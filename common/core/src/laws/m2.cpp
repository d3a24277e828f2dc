// M2, the fuzzy AILC without constraint (55)-(57):
//   u = -c1 s - theta_hat . phi - delta_hat tanh(s/iota)
//   (1 - zeta) theta_hat' = -zeta theta_hat + zeta theta_prev(t) + eta s phi
//   (1 - alpha) delta_hat' = -alpha delta_hat + alpha delta_prev(t) + beta s tanh(s/iota)
// Options beyond the paper, as M1's: delta_max, theta_max, theta_leakage, theta_leakage_perp, learning_form,
// q_filter_tau. kc, when given, is only monitored. switching and delta_law are accepted and ignored (M2 always
// uses tanh and its own delta law).
#include <cmath>
#include <cstring>
#include <limits>

#include "fjm/core/fastmath.hpp"
#include "fjm/core/laws.hpp"

namespace fjm {
namespace {

class LawM2 final : public ControlLaw {
 public:
  explicit LawM2(const ControllerParams& p) : ControlLaw(p) {}

  double control(const TickSignals& sig) const override {
    return -p_.c1 * sig.s - dot(theta_, sig.phi) - delta_ * smooth_sign(sig.s);
  }

  void advance(int i, const TickSignals& sig, double dt) override {
    advance_theta(i, p_.eta * sig.s, sig.phi, dt);
    advance_delta(i, p_.alpha, p_.beta * sig.s * smooth_sign(sig.s), dt);
  }

 private:
  // tanh(s/iota). The controller calls control() then advance() with the same signals: the
  // second call reuses the first's value (same bits in, same bits out), as M1 does its barrier.
  double smooth_sign(double s) const {
    if (std::memcmp(&s, &tanh_s_, sizeof s) != 0) {
      tanh_s_ = s;
      tanh_ = fm::tanh(s / p_.iota);
    }
    return tanh_;
  }
  mutable double tanh_s_ = std::numeric_limits<double>::quiet_NaN(),
                 tanh_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace

const LawSpec& law_m2() {
  static const LawSpec spec{
      "M2",
      LawSpec::Constraint::Monitored,
      {keys::c1(), keys::iota(), keys::zeta(), keys::eta(), keys::alpha(), keys::beta(),
       keys::switching(), keys::delta_law(), keys::delta_max(), keys::theta_max(),
       keys::theta_leakage(), keys::theta_leakage_perp(), keys::learning_form(), keys::q_filter_tau()},
      [](const ControllerParams& p) -> std::unique_ptr<ControlLaw> {
        return std::make_unique<LawM2>(p);
      }};
  return spec;
}

}  // namespace fjm

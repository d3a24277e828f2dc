// M3, the robust AILC (58)-(59); f_hat is stored as delta_hat, theta stays zero:
//   u = -c1 s - f_hat sw(s)
//   (1 - zeta) f_hat' = -zeta f_hat + zeta f_prev(t) + eta |s|
// Option beyond the paper: delta_max (f_hat projected onto [0, delta_max]).
// No alpha/beta (an error in its scenarios); kc, when given, is only monitored; delta_law is
// accepted and ignored.
#include <cmath>

#include "fjm/core/laws.hpp"

namespace fjm {
namespace {

class LawM3 final : public ControlLaw {
 public:
  explicit LawM3(const ControllerParams& p) : ControlLaw(p) {}

  double control(const TickSignals& sig) const override {
    return -p_.c1 * sig.s - delta_ * sw(sig.s);
  }

  void advance(int i, const TickSignals& sig, double dt) override {
    advance_delta(i, p_.zeta, p_.eta * std::fabs(sig.s), dt);
  }

  bool learns_theta() const override { return false; }
};

}  // namespace

const LawSpec& law_m3() {
  static const LawSpec spec{
      "M3",
      LawSpec::Constraint::Monitored,
      {keys::c1(), keys::iota(), keys::zeta(), keys::eta(), keys::switching(), keys::delta_law(),
       keys::delta_max()},
      [](const ControllerParams& p) -> std::unique_ptr<ControlLaw> {
        return std::make_unique<LawM3>(p);
      }};
  return spec;
}

}  // namespace fjm

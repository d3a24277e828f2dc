// M1, the proposed error-tracking AILC with the constraint (27) (34) (36) (37); rho = 1/(kc^2 - eps1^2):
//   u = -c1 s / rho - delta_hat sw(s rho) - theta_hat . phi
//   (1 - zeta) theta_hat' = -zeta theta_hat + zeta theta_prev(t) + eta s rho phi
//   (1 - alpha) delta_hat' = -alpha delta_hat + alpha delta_prev(t) + beta |s rho|
//     (delta_law: smooth: beta s rho tanh(s rho / iota))
// Options beyond the paper (ControlLaw::advance_theta / advance_delta): delta_max, theta_max,
// theta_leakage, learning_form, q_filter_tau.
// It enforces |eps1| < kc: kc is required, a violation aborts the iteration by default.
#include <cmath>
#include <cstring>
#include <limits>

#include "fjm/core/fastmath.hpp"
#include "fjm/core/laws.hpp"

namespace fjm {
namespace {

class LawM1 final : public ControlLaw {
 public:
  explicit LawM1(const ControllerParams& p) : ControlLaw(p), kc2_(*p.kc * *p.kc) {}

  double control(const TickSignals& sig) const override {
    const double rho = barrier(sig);
    const double sr = sig.s * rho;
    return -p_.c1 * sig.s / rho - delta_ * sw(sr) - dot(theta_, sig.phi);
  }

  void advance(int i, const TickSignals& sig, double dt) override {
    const double rho = barrier(sig);
    const double sr = sig.s * rho;
    advance_theta(i, p_.eta * sr, sig.phi, dt);
    const double drive =
        p_.delta_law == DeltaLaw::Smooth ? sr * fm::tanh(sr / p_.iota) : std::fabs(sr);
    advance_delta(i, p_.alpha, p_.beta * drive, dt);
  }

 private:
  // rho = 1/(kc^2 - eps1^2). The controller calls control() then advance() with the same
  // signals: the second call reuses the first's division (same bits in, same bits out).
  double barrier(const TickSignals& sig) const {
    if (!same_bits(sig.eps1, rho_eps1_)) {
      rho_eps1_ = sig.eps1;
      rho_ = 1.0 / (kc2_ - sig.eps1 * sig.eps1);
    }
    return rho_;
  }
  static bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

  double kc2_;
  mutable double rho_eps1_ = std::numeric_limits<double>::quiet_NaN(),
                 rho_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace

const LawSpec& law_m1() {
  static const LawSpec spec{
      "M1",
      LawSpec::Constraint::Enforced,
      {keys::c1(), keys::iota(), keys::zeta(), keys::eta(), keys::alpha(), keys::beta(),
       keys::switching(), keys::delta_law(), keys::delta_max(), keys::theta_max(),
       keys::theta_leakage(), keys::theta_leakage_perp(), keys::learning_form(), keys::q_filter_tau()},
      [](const ControllerParams& p) -> std::unique_ptr<ControlLaw> {
        return std::make_unique<LawM1>(p);
      }};
  return spec;
}

}  // namespace fjm

// The learning control laws behind one interface (Crocoddyl-style: one abstract base, concrete
// variants), and the registry of laws. A law is one file, src/laws/<name>.cpp, holding its class
// and its LawSpec (name, constraint handling, the controller keys it reads, a factory), listed
// once in src/laws.cpp (FJM_BUILTIN_LAWS) or, for a law outside the core (tests), registered with
// one `static const bool registered = fjm::register_law(spec);`. The scenario parser, validate()
// and the canonical dump read the spec; no other code has to name a law (Method::M1..M3 are
// conveniences for the built-in ones).
//
// Each law holds its estimates (theta_hat, delta_hat) and the previous iteration's trajectories
// theta_prev(t_i), delta_prev(t_i). The built-in laws, each formula in its file (and in
// deploy/docs/algorithm.md): src/laws/m1.cpp (M1, the proposed AILC with the constraint),
// src/laws/m2.cpp (M2, fuzzy AILC without constraint), src/laws/m3.cpp (M3, robust AILC).
//
// Registering from outside the core: the registrar must be in an object the executable links
// (a test file, a service's main): a registrar alone in a static library's object file is
// dropped by the linker, which is why the built-in laws are listed rather than self-registered.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fjm/core/fastmath.hpp"
#include "fjm/core/fuzzy.hpp"
#include "fjm/core/learning_trajectory.hpp"
#include "fjm/core/scenario.hpp"
#include "fjm/core/scenario_keys.hpp"

namespace fjm {

// What a law needs of one tick (no initialisers: built on every tick, every field set).
struct TickSignals {
  double eps1;
  double s;
  Basis phi;
};

struct LawSpec;

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  Method method() const { return method_; }
  // True for a law that enforces the constraint (LawSpec::Constraint::Enforced) when the
  // scenario's on_violation is abort: the controller stops the iteration at |eps1| >= kc.
  bool aborts_on_violation() const { return aborts_; }

  // Starts an iteration: prev is the previous iteration's learning trajectory (nullptr: all zero,
  // the first iteration); it is read, not copied, and must stay alive until the iteration ends.
  // Estimates are aligned: theta_hat_k(0) = theta_hat_{k-1}(T) (learning_form: direct:
  // theta_hat_k(0) = Q[theta_hat_{k-1}](0), Q computed here once over the whole of prev).
  // dt (the time step) is needed by learning_form: direct only.
  // learn false (controller.learning_mode freeze; fjm/core/learning_mode.hpp): the iteration
  // plays prev back, theta_hat(t_i) = theta_prev(t_i), delta_hat(t_i) = delta_prev(t_i) (zero
  // without prev); the controller calls hold(i) instead of advance().
  void begin_iteration(const LearningTrajectory* prev, int n, double dt = 0, bool learn = true);
  // Frozen iteration: the estimates at tick i are prev's (zero without prev; theta zero for a law
  // without theta).
  void hold(int i) {
    const double* tp = prev_theta(i);
    if (learns_theta())
      for (int l = 0; l < kRules; ++l) theta_[l] = tp[l];
    delta_ = prev_delta(i);
  }

  // u_i from the estimates at t_i.
  virtual double control(const TickSignals& sig) const = 0;
  // Explicit Euler step of the estimates from tick i to i + 1.
  virtual void advance(int tick, const TickSignals& sig, double dt) = 0;

  // False for a law without theta (M3): its theta stays zero whatever the stored trajectory holds.
  virtual bool learns_theta() const { return true; }

  const Basis& theta() const { return theta_; }
  double delta() const { return delta_; }

 protected:
  explicit ControlLaw(const ControllerParams& p) : p_(p) {}
  // tanh(v/iota) or sign(v). (Inline, like dot(): the laws live in their own files and call
  // these on every tick.)
  double sw(double v) const {
    if (p_.switching == Switching::Sign) return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
    return fm::tanh(v / p_.iota);
  }
  static double dot(const Basis& a, const Basis& b) {
    double r = 0.0;
    for (int l = 0; l < kRules; ++l) r += a[l] * b[l];
    return r;
  }
  double prev_delta(int i) const { return prev_ ? prev_->delta[std::size_t(i)] : 0.0; }
  const double* prev_theta(int i) const { return prev_ ? prev_->theta_at(i) : zeros_.data(); }

  // One Euler step of theta_hat from tick i to i + 1, g = eta s rho (M1) or eta s (M2), with the
  // options beyond the paper (ControllerParams: learning_form, theta_leakage (sigma),
  // theta_leakage_perp (sigma_p), theta_max (R)). With every option at its default this is the
  // paper's law, operation for operation:
  //   leak = sigma theta + sigma_p (theta - (theta.phi / phi.phi) phi)
  //   mixed:  (1 - zeta) theta' = -zeta theta + zeta theta_prev(t) + g phi - leak
  //   direct: theta(t) = Q[theta_prev](t) + D(t), (1 - zeta) D' = -zeta D + g phi - leak, D(0) = 0
  //   then, R > 0: theta <- theta R / ||theta||_2 when ||theta||_2 > R (direct: D = theta - Q)
  void advance_theta(int i, double g, const Basis& phi, double dt) {
    const double z = p_.zeta;
    if (plain_theta_) {
      const double* tp = prev_theta(i);
      for (int l = 0; l < kRules; ++l) {
        const double d = (-z * theta_[l] + z * tp[l] + g * phi[l]) / (1.0 - z);
        theta_[l] += dt * d;
      }
      return;
    }
    advance_theta_options(i, g, phi, dt);
  }
  // One Euler step of delta_hat (or M3's f_hat): (1 - w) delta' = -w delta + w delta_prev(t) +
  // drive (w = alpha; M3: zeta), then, delta_max > 0: delta <- min(max(delta, 0), delta_max).
  void advance_delta(int i, double w, double drive, double dt) {
    const double dd = (-w * delta_ + w * prev_delta(i) + drive) / (1.0 - w);
    delta_ += dt * dd;
    if (p_.delta_max > 0) delta_ = std::fmin(std::fmax(delta_, 0.0), p_.delta_max);
  }

  ControllerParams p_;
  Basis theta_{};
  double delta_ = 0;
  const LearningTrajectory* prev_ = nullptr;
  Basis zeros_{};

 private:
  friend std::unique_ptr<ControlLaw> make_law(const ControllerParams& p);
  void advance_theta_options(int i, double g, const Basis& phi, double dt);
  Method method_;
  bool aborts_ = false;
  // Every theta option at the paper's default (the plain law's path).
  bool plain_theta_ = true;
  // Direct form: Q[theta_prev](t_i), n + 1 rows of kRules (empty before an iteration), and D.
  std::vector<double> qprev_;
  Basis D_{};
};

// A registered control law: everything the scenario parser, validate(), the dump and the
// controller need to know about it.
struct LawSpec {
  // How the law treats the constraint |eps1| < kc.
  enum class Constraint {
    Enforced,   // kc required; a violation aborts the iteration unless on_violation: monitor (M1)
    Monitored,  // kc optional; a violation is only reported; on_violation may only be monitor
  };

  const char* name;  // controller.method and the stored runs.method: "M1" (at most 15 characters)
  Constraint constraint;
  // The controller keys the law reads besides the controller-level ones (method, lambda, kc,
  // on_violation, fuzzy_width): shared ones (fjm::keys::c1() ...) or its own (own_number(...)).
  // A key another law declares but this one does not is an error in its scenarios
  // ("controller.alpha: not used by method M3"), and is not written by the dump.
  std::vector<ControllerKey> keys;
  // Makes the law from validated parameters (p.method names this law).
  std::unique_ptr<ControlLaw> (*make)(const ControllerParams& p);
};

// Every registered law: the built-in ones (src/laws.cpp) first, then those registered with
// register_law, in registration order.
const std::vector<const LawSpec*>& registered_laws();
// The law named `name`, or nullptr.
const LawSpec* find_law(const std::string& name);
// The law of `m`; throws std::invalid_argument("unknown method 'M9'") when none is registered.
const LawSpec& law_spec(const Method& m);
// Adds a law (spec must outlive every use: a static). Call before main (a static registrar) or
// before any other thread uses the registry. Throws std::logic_error for a duplicate or too long
// name, or a key that clashes with a controller-level key or differs from another law's key of
// the same name. Returns true, for `static const bool registered = register_law(spec);`.
bool register_law(const LawSpec& spec);

// The controller section of a scenario whose method is `law`: method, the controller-level keys
// and law.keys, in canonical (rank) order.
std::vector<const ControllerKey*> controller_keys(const LawSpec& law);
// "M1, M2 or M3": the registered names, for messages.
std::string law_names(bool only_enforcing = false);

// The law of p.method, with its flags set from the spec and p.on_violation. Throws
// std::invalid_argument for an unregistered method or a missing kc of an enforcing law.
std::unique_ptr<ControlLaw> make_law(const ControllerParams& p);

}  // namespace fjm

// The ControlLaw base, the law registry and make_law. The laws themselves: src/laws/<name>.cpp.
#include "fjm/core/laws.hpp"

#include <algorithm>
#include "fjm/core/q_filter.hpp"
#include <cstring>
#include <stdexcept>

// The built-in laws, one line each: law_<name>() returns the LawSpec defined in src/laws/<name>.cpp.
#define FJM_BUILTIN_LAWS(X) \
  X(m1)                     \
  X(m2)                     \
  X(m3)

namespace fjm {

#define FJM_DECLARE_LAW(name) const LawSpec& law_##name();
FJM_BUILTIN_LAWS(FJM_DECLARE_LAW)
#undef FJM_DECLARE_LAW

void ControlLaw::begin_iteration(const LearningTrajectory* prev, int n, double dt, bool learn) {
  if (!learn) {  // playback: no alignment, no Q filter
    if (prev && (prev->n != n || prev->samples() != std::size_t(n) + 1 ||
                 prev->theta.size() != (std::size_t(n) + 1) * kRules))
      throw std::invalid_argument("previous learning trajectory has " +
                                  std::to_string(prev->samples()) + " samples, expected " +
                                  std::to_string(n + 1));
    prev_ = prev;
    theta_.fill(0.0);
    hold(0);
    return;
  }
  const bool direct = p_.learning_form == LearningForm::Direct && learns_theta();
  if (direct) {
    if (!(dt > 0))
      throw std::invalid_argument("begin_iteration: learning_form direct needs the time step dt");
    // theta_k(t) = Q[theta_{k-1}](t) + D_k(t), D_k(0) = 0: no alignment to theta_{k-1}(T); the
    // estimate at tick 0 is the filtered previous trajectory at tick 0.
    qprev_.assign((std::size_t(n) + 1) * kRules, 0.0);
    D_.fill(0.0);
  }
  if (prev) {
    if (prev->n != n || prev->samples() != std::size_t(n) + 1 ||
        prev->theta.size() != (std::size_t(n) + 1) * kRules)
      throw std::invalid_argument("previous learning trajectory has " +
                                  std::to_string(prev->samples()) + " samples, expected " +
                                  std::to_string(n + 1));
    prev_ = prev;
    const double* th = prev->theta_at(n);
    const bool theta = learns_theta();
    for (int l = 0; l < kRules; ++l) theta_[l] = theta ? th[l] : 0.0;
    delta_ = prev->delta[std::size_t(n)];
    if (direct) {
      zero_phase_lowpass(prev->theta.data(), qprev_.data(), std::size_t(n) + 1, kRules,
                         dt, p_.q_filter_tau);
      for (int l = 0; l < kRules; ++l) theta_[l] = qprev_[std::size_t(l)];
    }
  } else {
    prev_ = nullptr;
    theta_.fill(0.0);
    delta_ = 0.0;
  }
}

void ControlLaw::advance_theta_options(int i, double g, const Basis& phi, double dt) {
  const double z = p_.zeta, sigma = p_.theta_leakage, sp = p_.theta_leakage_perp;
  // The leakage: -sigma theta - sigma_perp theta_perp, theta_perp = theta - (theta.phi / phi.phi) phi
  // (the part of theta that does not reach u at this tick).
  Basis leak{};
  const double c = sp > 0 ? dot(theta_, phi) / dot(phi, phi) : 0.0;
  for (int l = 0; l < kRules; ++l)
    leak[l] = sigma * theta_[l] + (sp > 0 ? sp * (theta_[l] - c * phi[l]) : 0.0);
  if (p_.learning_form == LearningForm::Direct) {
    // (1 - zeta) D' = -zeta D + g phi - leak;  theta(t_{i+1}) = Q[theta_prev](t_{i+1}) + D
    const double* q = qprev_.data() + (std::size_t(i) + 1) * kRules;
    for (int l = 0; l < kRules; ++l) {
      const double d = (-z * D_[l] + g * phi[l] - leak[l]) / (1.0 - z);
      D_[l] += dt * d;
      theta_[l] = q[l] + D_[l];
    }
  } else {
    const double* tp = prev_theta(i);
    for (int l = 0; l < kRules; ++l) {
      const double d = (-z * theta_[l] + z * tp[l] + g * phi[l] - leak[l]) / (1.0 - z);
      theta_[l] += dt * d;
    }
  }
  if (p_.theta_max > 0) {
    double n2 = 0;
    for (int l = 0; l < kRules; ++l) n2 += theta_[l] * theta_[l];
    if (n2 > p_.theta_max * p_.theta_max) {
      const double f = p_.theta_max / std::sqrt(n2);
      for (int l = 0; l < kRules; ++l) theta_[l] *= f;
      if (p_.learning_form == LearningForm::Direct) {
        const double* q = qprev_.data() + (std::size_t(i) + 1) * kRules;
        for (int l = 0; l < kRules; ++l) D_[l] = theta_[l] - q[l];
      }
    }
  }
}

namespace {

void check_spec(const LawSpec& spec, const std::vector<const LawSpec*>& others) {
  const std::string name = spec.name ? spec.name : "";
  if (name.empty() || name.size() > 15)
    throw std::logic_error("register_law: the name '" + name + "' must have 1 to 15 characters");
  if (!spec.make) throw std::logic_error("register_law: law " + name + " has no factory");
  for (const LawSpec* o : others)
    if (name == o->name) throw std::logic_error("register_law: law " + name + " is already registered");
  for (const ControllerKey& k : spec.keys) {
    for (const ControllerKey& c : controller_level_keys())
      if (std::strcmp(k.key, c.key) == 0)
        throw std::logic_error("register_law: law " + name + " redeclares the controller key " +
                               k.key);
    // One key name, one meaning: the same storage and kind in every law that declares it.
    for (const LawSpec* o : others)
      for (const ControllerKey& ok : o->keys)
        if (std::strcmp(k.key, ok.key) == 0 &&
            (k.kind != ok.kind || k.field != ok.field || k.rank != ok.rank))
          throw std::logic_error("register_law: law " + name + " declares key " + k.key +
                                 " differently from law " + o->name);
  }
}

std::vector<const LawSpec*>& registry() {
  static std::vector<const LawSpec*> laws = [] {
    std::vector<const LawSpec*> v;
#define FJM_LIST_LAW(name) \
  check_spec(law_##name(), v); \
  v.push_back(&law_##name());
    FJM_BUILTIN_LAWS(FJM_LIST_LAW)
#undef FJM_LIST_LAW
    return v;
  }();
  return laws;
}

}  // namespace

const std::vector<const LawSpec*>& registered_laws() { return registry(); }

const LawSpec* find_law(const std::string& name) {
  for (const LawSpec* l : registry())
    if (name == l->name) return l;
  return nullptr;
}

const LawSpec& law_spec(const Method& m) {
  const LawSpec* l = find_law(m.name());
  if (!l) throw std::invalid_argument(std::string("unknown method '") + m.name() + "'");
  return *l;
}

bool register_law(const LawSpec& spec) {
  auto& laws = registry();
  check_spec(spec, laws);
  laws.push_back(&spec);
  return true;
}

std::vector<const ControllerKey*> controller_keys(const LawSpec& law) {
  std::vector<const ControllerKey*> out;
  for (const ControllerKey& k : controller_level_keys()) out.push_back(&k);
  for (const ControllerKey& k : law.keys) out.push_back(&k);
  std::stable_sort(out.begin(), out.end(),
                   [](const ControllerKey* a, const ControllerKey* b) { return a->rank < b->rank; });
  return out;
}

std::string law_names(bool only_enforcing) {
  std::vector<std::string> names;
  for (const LawSpec* l : registry())
    if (!only_enforcing || l->constraint == LawSpec::Constraint::Enforced) names.push_back(l->name);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ")) + names[i];
  return out;
}

std::unique_ptr<ControlLaw> make_law(const ControllerParams& p) {
  const LawSpec& spec = law_spec(p.method);
  const bool enforced = spec.constraint == LawSpec::Constraint::Enforced;
  if (enforced && !p.kc) throw std::invalid_argument(std::string(spec.name) + " needs kc");
  std::unique_ptr<ControlLaw> law = spec.make(p);
  law->method_ = Method(spec.name);
  law->aborts_ = enforced && p.on_violation == ViolationPolicy::Abort;
  law->plain_theta_ = p.learning_form == LearningForm::Mixed && p.theta_leakage == 0 &&
                      p.theta_leakage_perp == 0 && p.theta_max == 0;
  return law;
}

}  // namespace fjm

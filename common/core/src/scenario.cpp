// The scenario key declarations (fjm/core/scenario_keys.hpp), validate(), Timing::ticks() and
// to_string(Method). Part of the pure core (fjm_core): standard library only, no I/O.
#include "fjm/core/scenario.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>

#include "fjm/core/laws.hpp"
#include "fjm/core/scenario_keys.hpp"

namespace fjm {

int Timing::ticks() const { return static_cast<int>(std::llround(T / dt)); }

const char* to_string(const Method& m) { return m.name(); }

std::ostream& operator<<(std::ostream& os, const Method& m) { return os << m.name(); }

namespace {

// Shortest decimal text that reads back as the same double ("-0.001"); locale-independent.
std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// "384 GB", "1.9 GB", "5.8 MB" (decimal units) for the size messages.
std::string bytes_text(double b) {
  if (!std::isfinite(b)) return "more than any memory";
  static const char* const units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (b >= 1000 && u < 6) {
    b /= 1000;
    ++u;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, b >= 1000 ? "%.3g %s" : b < 10 && u > 0 ? "%.1f %s" : "%.0f %s",
                b, units[u]);
  return buf;
}

// " + 2 s^2" / " - 1": one signed polynomial term for messages.
std::string term(double coef, const char* power) {
  return (std::signbit(coef) ? " - " + num(-coef) : " + " + num(coef)) + power;
}

void finite(const std::string& key, double v) {
  if (!std::isfinite(v)) throw ScenarioError(key, "must be a finite number (got " + num(v) + ")");
}

}  // namespace

std::string indexed_key(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

void check_value(Check c, const std::string& key, double v) {
  switch (c) {
    case Check::None:
      return;
    case Check::Finite:
      finite(key, v);
      return;
    case Check::Positive:
      finite(key, v);
      if (!(v > 0)) throw ScenarioError(key, "must be > 0 (got " + num(v) + ")");
      return;
    case Check::NonNegative:
      finite(key, v);
      if (!(v >= 0)) throw ScenarioError(key, "must be >= 0 (got " + num(v) + ")");
      return;
    case Check::OpenUnit:
      finite(key, v);
      if (!(v > 0 && v < 1))
        throw ScenarioError(key, "must be in the open interval (0, 1) (got " + num(v) + ")");
      return;
    case Check::AtLeastOne:
      if (!(v >= 1))
        throw ScenarioError(key, "must be >= 1 (got " + std::to_string(static_cast<long long>(v)) + ")");
      return;
  }
}

// ---------------------------------------------------------------------------------------------
// The plain sections: one line per key.

const std::vector<Field<FlexibleJointParams>>& flexible_joint_fields() {
  using F = FlexibleJointParams;
  static const std::vector<Field<F>> f = {
      {"M", &F::M, true, 0, Check::Positive}, {"L", &F::L, true, 0, Check::Positive},
      {"K", &F::K, true, 0, Check::Positive}, {"I", &F::I, true, 0, Check::Positive},
      {"J", &F::J, true, 0, Check::Positive}, {"g", &F::g, true, 0, Check::Positive},
  };
  return f;
}

const std::vector<Field<PlantParams>>& plant_fields() {
  using P = PlantParams;
  static const std::vector<Field<P>> f = {
      {"u_min", &P::u_min, true, 0, Check::Finite},
      {"u_max", &P::u_max, true, 0, Check::Finite},
      {"initial_state", &P::initial_state, true, 0, Check::Finite},
  };
  return f;
}

const std::vector<Field<InitialDrift>>& drift_fields() {
  using D = InitialDrift;
  static const std::vector<Field<D>> f = {
      {"std", &D::std, true, 0, Check::NonNegative},
      {"seed", &D::seed, true, 0, Check::None},
  };
  return f;
}

// --- plant.measurement ---------------------------------------------------------------------
const std::vector<Field<Measurement>>& measurement_fields() {
  using M = Measurement;
  static const std::vector<Field<M>> f = {
      {"angle_resolution", &M::angle_resolution, false, 0.0, Check::NonNegative},
      {"noise_std", &M::noise_std, false, 0.0, Check::NonNegative},  // absent: [0, 0, 0, 0]
      {"seed", &M::seed, false, 0.0, Check::None},                   // absent: 0
  };
  return f;
}

const std::vector<const char*>& measurement_velocity_choices() {
  static const std::vector<const char*> c = {"measured", "difference"};  // VelocitySource's order
  return c;
}
// --- end of measurement ----------------------------------------------------------------------

// --- model adaptation: controller.model_adaptation ---
const std::vector<Field<ModelAdaptation>>& model_adaptation_fields() {
  using A = ModelAdaptation;
  static const std::vector<Field<A>> f = {
      {"filter_bandwidth", &A::filter_bandwidth, false, 100.0, Check::Positive},
      {"prior_std", &A::prior_std, false, 0.3, Check::Positive},
      {"accel_noise", &A::accel_noise, false, 0.05, Check::Positive},
      {"forgetting", &A::forgetting, false, 1.0, Check::Positive},
      {"reanchor_time", &A::reanchor_time, false, 0.0, Check::NonNegative},
      {"reanchor_threshold", &A::reanchor_threshold, false, 0.0, Check::NonNegative},
  };
  return f;
}

namespace {
void check_model_adaptation(const ModelAdaptation& a, const Timing& t) {
  const std::string p = "controller.model_adaptation";
  check_fields(model_adaptation_fields(), p, a);
  if (!(a.forgetting <= 1.0))
    throw ScenarioError(p + ".forgetting", "must be in (0, 1] (got " + num(a.forgetting) + ")");
  if (a.reanchor_time > 0 && !(a.reanchor_time < t.Ts))
    throw ScenarioError(p + ".reanchor_time",
                        "must be 0 (never) or < Ts = " + num(t.Ts) + " (got " + num(a.reanchor_time) + ")");
  if (!(a.filter_bandwidth * t.dt < 0.5))
    throw ScenarioError(p + ".filter_bandwidth",
                        "filter_bandwidth * dt must be < 0.5 (got " + num(a.filter_bandwidth * t.dt) + ")");
}
}  // namespace
// --- end of model adaptation ---

const std::vector<Field<ReferenceSpec>>& reference_fields() {
  static const std::vector<Field<ReferenceSpec>> f = {
      {"offset", &ReferenceSpec::offset, false, 0.0, Check::Finite},
      {"ramp_iterations", &ReferenceSpec::ramp_iterations, false, 0.0, Check::NonNegative},
  };
  return f;
}

const std::vector<Field<ReferenceTerm>>& term_fields() {
  using R = ReferenceTerm;
  static const std::vector<Field<R>> f = {
      {"amplitude", &R::amplitude, true, 0, Check::Finite},
      {"amplitude_per_iteration", &R::amplitude_per_iteration, false, 0.0, Check::Finite},
      {"frequency", &R::frequency, true, 0, Check::Finite},
      {"frequency_per_iteration", &R::frequency_per_iteration, false, 0.0, Check::Finite},
      {"phase", &R::phase, false, 0.0, Check::Finite},
  };
  return f;
}

const std::vector<Field<Timing>>& timing_fields() {
  using T = Timing;
  static const std::vector<Field<T>> f = {
      {"T", &T::T, true, 0, Check::Positive},
      {"dt", &T::dt, true, 0, Check::Positive},
      {"Ts", &T::Ts, true, 0, Check::Positive},
      {"iterations", &T::iterations, true, 0, Check::AtLeastOne},
  };
  return f;
}

// ---------------------------------------------------------------------------------------------
// The controller section.

namespace {

ControllerKey number_key(const char* key, int rank, double ControllerParams::*field, Check check) {
  ControllerKey k{key, KeyKind::Number, rank};
  k.field = field;
  k.check = check;
  return k;
}

}  // namespace

const std::vector<ControllerKey>& controller_level_keys() {
  static const std::vector<ControllerKey> k = [] {
    std::vector<ControllerKey> v;
    v.push_back({"method", KeyKind::Method, 0});
    v.push_back({"lambda", KeyKind::Lambda, 20});
    v.push_back({"kc", KeyKind::Kc, 80, nullptr, false, 0, Check::Positive});
    v.push_back({"on_violation", KeyKind::Violation, 110, nullptr, false, 0, Check::None,
                 {"abort", "monitor"}});
    ControllerKey fw = number_key("fuzzy_width", 120, &ControllerParams::fuzzy_width, Check::Positive);
    fw.required = false;
    fw.def = 0.01;
    v.push_back(fw);
    // Option beyond the paper (lasting learning): what an aborted iteration teaches.
    ControllerKey oa{"on_abort", KeyKind::Choice, 130};
    oa.choices = {"hold", "last_completed"};  // OnAbort's order
    oa.get = [](const ControllerParams& p) { return static_cast<int>(p.on_abort); };
    oa.set = [](ControllerParams& p, int x) { p.on_abort = static_cast<OnAbort>(x); };
    oa.dump_default = false;
    v.push_back(oa);
    // Option beyond the paper (fjm/core/learning_mode.hpp): which iterations learn.
    ControllerKey lm{"learning_mode", KeyKind::Choice, 190};
    lm.choices = {"learn", "freeze", "learn_until"};  // LearningMode's order
    lm.get = [](const ControllerParams& p) { return static_cast<int>(p.learning_mode); };
    lm.set = [](ControllerParams& p, int x) { p.learning_mode = static_cast<LearningMode>(x); };
    lm.dump_default = false;
    v.push_back(lm);
    for (ControllerKey k : {number_key("learn_until_improvement", 191,
                                       &ControllerParams::learn_until_improvement, Check::NonNegative),
                            number_key("learn_until_iterations", 192,
                                       &ControllerParams::learn_until_iterations, Check::Positive),
                            number_key("learn_until_resume", 193,
                                       &ControllerParams::learn_until_resume, Check::NonNegative)}) {
      k.required = false;
      k.def = ControllerParams{}.*(k.field);
      k.dump_default = false;
      v.push_back(k);
    }
    return v;
  }();
  return k;
}

namespace keys {

const ControllerKey& c1() {
  static const ControllerKey k = number_key("c1", 10, &ControllerParams::c1, Check::Positive);
  return k;
}
const ControllerKey& iota() {
  static const ControllerKey k = number_key("iota", 30, &ControllerParams::iota, Check::Positive);
  return k;
}
const ControllerKey& zeta() {
  static const ControllerKey k = number_key("zeta", 40, &ControllerParams::zeta, Check::OpenUnit);
  return k;
}
const ControllerKey& eta() {
  static const ControllerKey k = number_key("eta", 50, &ControllerParams::eta, Check::Positive);
  return k;
}
const ControllerKey& alpha() {
  static const ControllerKey k = number_key("alpha", 60, &ControllerParams::alpha, Check::OpenUnit);
  return k;
}
const ControllerKey& beta() {
  static const ControllerKey k = number_key("beta", 70, &ControllerParams::beta, Check::Positive);
  return k;
}
const ControllerKey& switching() {
  static const ControllerKey k = [] {
    ControllerKey c{"switching", KeyKind::Choice, 90};
    c.choices = {"tanh", "sign"};  // Switching's order
    c.get = [](const ControllerParams& p) { return static_cast<int>(p.switching); };
    c.set = [](ControllerParams& p, int v) { p.switching = static_cast<Switching>(v); };
    return c;
  }();
  return k;
}
const ControllerKey& delta_law() {
  static const ControllerKey k = [] {
    ControllerKey c{"delta_law", KeyKind::Choice, 100};
    c.choices = {"abs", "smooth"};  // DeltaLaw's order
    c.get = [](const ControllerParams& p) { return static_cast<int>(p.delta_law); };
    c.set = [](ControllerParams& p, int v) { p.delta_law = static_cast<DeltaLaw>(v); };
    return c;
  }();
  return k;
}

// --- Options beyond the paper: lasting learning (deploy/docs/learning.md). Optional,
// written by the dump only when not at their default (existing scenarios keep their hash).
namespace {
ControllerKey option_number(const char* key, int rank, double ControllerParams::*field, Check check,
                            double def) {
  ControllerKey k = number_key(key, rank, field, check);
  k.required = false;
  k.def = def;
  k.dump_default = false;
  return k;
}
}  // namespace
const ControllerKey& delta_max() {
  static const ControllerKey k =
      option_number("delta_max", 140, &ControllerParams::delta_max, Check::NonNegative, 0.0);
  return k;
}
const ControllerKey& theta_max() {
  static const ControllerKey k =
      option_number("theta_max", 150, &ControllerParams::theta_max, Check::NonNegative, 0.0);
  return k;
}
const ControllerKey& theta_leakage() {
  static const ControllerKey k = option_number("theta_leakage", 160,
                                               &ControllerParams::theta_leakage, Check::NonNegative, 0.0);
  return k;
}
const ControllerKey& theta_leakage_perp() {
  static const ControllerKey k = option_number("theta_leakage_perp", 165,
                                               &ControllerParams::theta_leakage_perp,
                                               Check::NonNegative, 0.0);
  return k;
}
const ControllerKey& learning_form() {
  static const ControllerKey k = [] {
    ControllerKey c{"learning_form", KeyKind::Choice, 170};
    c.choices = {"mixed", "direct"};  // LearningForm's order
    c.get = [](const ControllerParams& p) { return static_cast<int>(p.learning_form); };
    c.set = [](ControllerParams& p, int v) { p.learning_form = static_cast<LearningForm>(v); };
    c.dump_default = false;
    return c;
  }();
  return k;
}
const ControllerKey& q_filter_tau() {
  static const ControllerKey k =
      option_number("q_filter_tau", 180, &ControllerParams::q_filter_tau, Check::Positive, 0.01);
  return k;
}

}  // namespace keys

ControllerKey own_number(const char* key, Check check) {
  return number_key(key, 200, nullptr, check);
}

ControllerKey own_number(const char* key, Check check, double def) {
  ControllerKey k = number_key(key, 200, nullptr, check);
  k.required = false;
  k.def = def;
  return k;
}

double number_value(const ControllerKey& k, const ControllerParams& c) {
  if (k.field) return c.*(k.field);
  const auto it = c.law_values.find(k.key);
  if (it != c.law_values.end()) return it->second;
  return k.required ? std::numeric_limits<double>::quiet_NaN() : k.def;
}

void set_number(const ControllerKey& k, ControllerParams& c, double v) {
  if (k.field)
    c.*(k.field) = v;
  else
    c.law_values[k.key] = v;
}

// ---------------------------------------------------------------------------------------------
// validate(): the declared rules, then the rules across keys.

namespace {

void check_plant(const PlantParams& p) {
  check_fields(flexible_joint_fields(), "plant", static_cast<const FlexibleJointParams&>(p));
  check_fields(plant_fields(), "plant", p);
  if (p.initial_drift) check_fields(drift_fields(), "plant.initial_drift", *p.initial_drift);
  if (p.measurement) check_fields(measurement_fields(), "plant.measurement", *p.measurement);
  if (!(p.u_min < p.u_max))
    throw ScenarioError("plant.u_min", "must be < u_max (got u_min = " + num(p.u_min) +
                                           ", u_max = " + num(p.u_max) + ")");
}

void check_reference(const ReferenceSpec& r) {
  check_fields(reference_fields(), "reference", r);
  if (r.terms.empty()) throw ScenarioError("reference.terms", "must have at least one term (got 0)");
  for (std::size_t j = 0; j < r.terms.size(); ++j)
    check_fields(term_fields(), indexed_key("reference.terms", j), r.terms[j]);
}

void check_timing(const Timing& t) {
  check_fields(timing_fields(), "timing", t);
  const double n = t.T / t.dt;
  // What a run can hold: two learning trajectories of n + 1 samples (kLearningBytesPerTick a
  // tick); this also keeps ticks() (an int, and n + 1 samples) representable.
  if (!(n <= static_cast<double>(kMaxTicksPerIteration))) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "T / dt = %.3g ticks per iteration needs %s of learning memory; the limit is "
                  "%.3g ticks (%s)",
                  n, bytes_text((n + 1) * kLearningBytesPerTick).c_str(),
                  double(kMaxTicksPerIteration),
                  bytes_text((kMaxTicksPerIteration + 1.0) * kLearningBytesPerTick).c_str());
    throw ScenarioError("timing.T", buf);
  }
  const double whole = std::round(n);
  if (std::fabs(n - whole) > 1e-9)
    throw ScenarioError("timing.T", "T/dt = " + num(n) + " is not a whole number of ticks");
  if (whole < 1)
    throw ScenarioError("timing.T", "T/dt = " + num(n) + " is less than one tick");
  if (!(t.Ts < t.T))
    throw ScenarioError("timing.Ts", "must be < T = " + num(t.T) + " (got " + num(t.Ts) + ")");
}

void check_lambda(const std::string& key, const std::array<double, 3>& lam) {
  for (std::size_t i = 0; i < lam.size(); ++i) finite(indexed_key(key, i), lam[i]);
  const double l1 = lam[0], l2 = lam[1], l3 = lam[2];
  // Routh-Hurwitz for s^3 + l3 s^2 + l2 s + l1: all > 0 and l3 l2 > l1.
  if (!(l1 > 0 && l2 > 0 && l3 > 0 && l3 * l2 > l1))
    throw ScenarioError(
        key, "s^3" + term(l3, " s^2") + term(l2, " s") + term(l1, "") +
                 " is not Hurwitz (need lambda1, lambda2, lambda3 > 0 and lambda3*lambda2 > lambda1;"
                 " got [" + num(l1) + ", " + num(l2) + ", " + num(l3) + "])");
}

void check_controller(const ControllerParams& c) {
  const LawSpec* law = find_law(c.method.name());
  if (!law)
    throw ScenarioError("controller.method", std::string("unknown method '") + c.method.name() +
                                                 "' (expected " + law_names() + ")");
  for (const ControllerKey* k : controller_keys(*law)) {
    const std::string key = std::string("controller.") + k->key;
    switch (k->kind) {
      case KeyKind::Method:
      case KeyKind::Choice:
      case KeyKind::Violation:
        break;
      case KeyKind::Number:
        if (!k->field && k->required && !c.law_values.count(k->key))
          throw ScenarioError(key, "missing required key");
        check_value(k->check, key, number_value(*k, c));
        break;
      case KeyKind::Lambda:
        check_lambda(key, c.lambda);
        break;
      case KeyKind::Kc:
        if (c.kc)
          check_value(k->check, key, *c.kc);
        else if (law->constraint == LawSpec::Constraint::Enforced)
          throw ScenarioError(key, std::string("required for method ") + law->name + " (got none)");
        break;
    }
  }
  const double m = c.learn_until_iterations;
  if (!(m == std::floor(m) && m <= 1e9))
    throw ScenarioError("controller.learn_until_iterations",
                        "must be a whole number of iterations (got " + num(m) + ")");
}

}  // namespace

void validate(const Scenario& s) {
  check_plant(s.plant);
  check_fields(flexible_joint_fields(), "model", s.model);
  check_reference(s.reference);
  check_timing(s.timing);
  check_controller(s.controller);
  if (s.controller.model_adaptation) check_model_adaptation(*s.controller.model_adaptation, s.timing);
}

}  // namespace fjm

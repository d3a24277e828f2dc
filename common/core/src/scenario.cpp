// Scenario checks (validate), Timing::ticks() and to_string(Method).
// Part of the pure core (fjm_core): standard library only, no I/O.
#include "fjm/scenario.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <string>

namespace fjm {

int Timing::ticks() const { return static_cast<int>(std::llround(T / dt)); }

const char* to_string(Method m) {
  switch (m) {
    case Method::M1: return "M1";
    case Method::M2: return "M2";
    case Method::M3: return "M3";
  }
  return "?";
}

namespace {

// Shortest decimal text that reads back as the same double ("-0.001"); locale-independent.
std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// " + 2 s^2" / " - 1": one signed polynomial term for messages.
std::string term(double coef, const char* power) {
  return (std::signbit(coef) ? " - " + num(-coef) : " + " + num(coef)) + power;
}

std::string idx(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

void finite(const std::string& key, double v) {
  if (!std::isfinite(v)) throw ScenarioError(key, "must be a finite number (got " + num(v) + ")");
}

void positive(const std::string& key, double v) {
  finite(key, v);
  if (!(v > 0)) throw ScenarioError(key, "must be > 0 (got " + num(v) + ")");
}

void non_negative(const std::string& key, double v) {
  finite(key, v);
  if (!(v >= 0)) throw ScenarioError(key, "must be >= 0 (got " + num(v) + ")");
}

void open_unit(const std::string& key, double v) {
  finite(key, v);
  if (!(v > 0 && v < 1))
    throw ScenarioError(key, "must be in the open interval (0, 1) (got " + num(v) + ")");
}

void check_plant(const PlantParams& p) {
  positive("plant.M", p.M);
  positive("plant.L", p.L);
  positive("plant.K", p.K);
  positive("plant.I", p.I);
  positive("plant.J", p.J);
  positive("plant.g", p.g);
  finite("plant.u_min", p.u_min);
  finite("plant.u_max", p.u_max);
  if (!(p.u_min < p.u_max))
    throw ScenarioError("plant.u_min", "must be < u_max (got u_min = " + num(p.u_min) +
                                           ", u_max = " + num(p.u_max) + ")");
  for (std::size_t i = 0; i < p.initial_state.size(); ++i)
    finite(idx("plant.initial_state", i), p.initial_state[i]);
  if (p.initial_drift) {
    for (std::size_t i = 0; i < p.initial_drift->std.size(); ++i)
      non_negative(idx("plant.initial_drift.std", i), p.initial_drift->std[i]);
  }
}

void check_model(const ModelParams& m) {
  positive("model.M", m.M);
  positive("model.L", m.L);
  positive("model.K", m.K);
  positive("model.I", m.I);
  positive("model.J", m.J);
  positive("model.g", m.g);
}

void check_reference(const ReferenceSpec& r) {
  finite("reference.offset", r.offset);
  if (r.terms.empty()) throw ScenarioError("reference.terms", "must have at least one term (got 0)");
  for (std::size_t j = 0; j < r.terms.size(); ++j) {
    const std::string k = idx("reference.terms", j) + ".";
    const ReferenceTerm& t = r.terms[j];
    finite(k + "amplitude", t.amplitude);
    finite(k + "amplitude_per_iteration", t.amplitude_per_iteration);
    finite(k + "frequency", t.frequency);
    finite(k + "frequency_per_iteration", t.frequency_per_iteration);
    finite(k + "phase", t.phase);
  }
}

void check_timing(const Timing& t) {
  positive("timing.T", t.T);
  positive("timing.dt", t.dt);
  const double n = t.T / t.dt;
  // Keeps ticks() (an int, and n + 1 samples) representable.
  if (!(n <= static_cast<double>(INT_MAX - 1)))
    throw ScenarioError("timing.T", "T/dt = " + num(n) + " ticks is too many (at most " +
                                        std::to_string(INT_MAX - 1) + ")");
  const double whole = std::round(n);
  if (std::fabs(n - whole) > 1e-9)
    throw ScenarioError("timing.T", "T/dt = " + num(n) + " is not a whole number of ticks");
  if (whole < 1)
    throw ScenarioError("timing.T", "T/dt = " + num(n) + " is less than one tick");
  positive("timing.Ts", t.Ts);
  if (!(t.Ts < t.T))
    throw ScenarioError("timing.Ts", "must be < T = " + num(t.T) + " (got " + num(t.Ts) + ")");
  if (t.iterations < 1)
    throw ScenarioError("timing.iterations",
                        "must be >= 1 (got " + std::to_string(t.iterations) + ")");
}

void check_controller(const ControllerParams& c) {
  const bool m3 = c.method == Method::M3;
  positive("controller.c1", c.c1);
  for (std::size_t i = 0; i < c.lambda.size(); ++i) finite(idx("controller.lambda", i), c.lambda[i]);
  {
    const double l1 = c.lambda[0], l2 = c.lambda[1], l3 = c.lambda[2];
    // Routh-Hurwitz for s^3 + l3 s^2 + l2 s + l1: all > 0 and l3 l2 > l1.
    if (!(l1 > 0 && l2 > 0 && l3 > 0 && l3 * l2 > l1))
      throw ScenarioError(
          "controller.lambda",
          "s^3" + term(l3, " s^2") + term(l2, " s") + term(l1, "") +
              " is not Hurwitz (need lambda1, lambda2, lambda3 > 0 and lambda3*lambda2 > lambda1;"
              " got [" + num(l1) + ", " + num(l2) + ", " + num(l3) + "])");
  }
  positive("controller.iota", c.iota);
  open_unit("controller.zeta", c.zeta);
  positive("controller.eta", c.eta);
  if (m3) {
    finite("controller.alpha", c.alpha);
    finite("controller.beta", c.beta);
  } else {
    open_unit("controller.alpha", c.alpha);
    positive("controller.beta", c.beta);
  }
  if (c.kc)
    positive("controller.kc", *c.kc);
  else if (c.method == Method::M1)
    throw ScenarioError("controller.kc", "required for method M1 (got none)");
  positive("controller.fuzzy_width", c.fuzzy_width);
}

}  // namespace

void validate(const Scenario& s) {
  check_plant(s.plant);
  check_model(s.model);
  check_reference(s.reference);
  check_timing(s.timing);
  check_controller(s.controller);
}

}  // namespace fjm

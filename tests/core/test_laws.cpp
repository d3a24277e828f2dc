// Control laws and the trial tick order: every registered law (the built-in ones and a test-only
// law registered here) through the same tests (scenario round trip and run, declared keys, sign,
// alignment, Euler step, constraint policy), the built-in laws' formulas, the controller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "fjm/core/controller.hpp"
#include "fjm/core/laws.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"

namespace {

// ---------------------------------------------------------------------------------------------
// A test-only law, to prove that a law is one file plus one registration line: everything below
// (class + LawSpec) is what src/laws/<name>.cpp holds, and the registrar line is the one line.
//   u = -gain s - f_hat sw(s)
//   (1 - leak) f_hat' = -leak f_hat + leak f_prev(t) + eta |s|
// Keys: the shared iota, eta and switching (sw() reads iota), its own gain (required, > 0) and leak (default 0.25, in
// (0, 1)). It only monitors the constraint and has no theta.
class TestLaw final : public fjm::ControlLaw {
 public:
  explicit TestLaw(const fjm::ControllerParams& p)
      : ControlLaw(p), gain_(p.law_values.at("gain")), leak_(p.law_values.at("leak")) {}
  double control(const fjm::TickSignals& sig) const override {
    return -gain_ * sig.s - delta_ * sw(sig.s);
  }
  void advance(int i, const fjm::TickSignals& sig, double dt) override {
    delta_ += dt * (-leak_ * delta_ + leak_ * prev_delta(i) + p_.eta * std::fabs(sig.s)) / (1.0 - leak_);
  }
  bool learns_theta() const override { return false; }

 private:
  double gain_, leak_;
};

const fjm::LawSpec& test_law() {
  static const fjm::LawSpec spec{
      "T0",
      fjm::LawSpec::Constraint::Monitored,
      {fjm::keys::iota(), fjm::keys::eta(), fjm::keys::switching(), fjm::own_number("gain", fjm::Check::Positive),
       fjm::own_number("leak", fjm::Check::OpenUnit, 0.25)},
      [](const fjm::ControllerParams& p) -> std::unique_ptr<fjm::ControlLaw> {
        return std::make_unique<TestLaw>(p);
      }};
  return spec;
}

// The one registration line.
const bool kTestLawRegistered = fjm::register_law(test_law());

// ---------------------------------------------------------------------------------------------
// Every registered law (built-in and the test law) through the same tests, Crocoddyl-factory
// style: the parameters come from the law's declared keys.

// A valid value for a key of the controller section (the paper's M1 values for the shared keys,
// 0.5 for a law's own required keys: it passes every Check).
double sample_value(const fjm::ControllerKey& k) {
  const std::string key = k.key;
  if (key == "c1") return 2.0;
  if (key == "iota") return 12.0;
  if (key == "zeta" || key == "alpha") return 0.9;
  if (key == "eta") return 10.0;
  if (key == "beta") return 2.0;
  return 0.5;
}

// The controller section of `law` as YAML, every required key given (optional ones left out).
std::string controller_yaml(const fjm::LawSpec& law) {
  std::string y = "controller:\n";
  for (const fjm::ControllerKey* k : fjm::controller_keys(law)) {
    switch (k->kind) {
      case fjm::KeyKind::Method: y += std::string("  method: ") + law.name + "\n"; break;
      case fjm::KeyKind::Lambda: y += "  lambda: [1.0, 2.0, 2.0]\n"; break;
      case fjm::KeyKind::Kc: y += "  kc: 0.07\n"; break;
      case fjm::KeyKind::Number:
        if (k->required) y += std::string("  ") + k->key + ": " + std::to_string(sample_value(*k)) + "\n";
        break;
      case fjm::KeyKind::Choice:
      case fjm::KeyKind::Violation: break;
    }
  }
  return y;
}

// The paper's plant, reference and timing (one iteration of T = 1 s).
const std::string kPaperBody = R"(plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0, initial_state: [0.5, -0.02, 1.45, -0.05]}
reference:
  terms:
    - {amplitude: 0.5, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0, frequency_per_iteration: 0.0014285714285714286}
    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
timing: {T: 1.0, dt: 0.0002, Ts: 0.9, iterations: 2}
)";

std::string scenario_yaml(const fjm::LawSpec& law) { return kPaperBody + controller_yaml(law); }

fjm::ControllerParams params(const fjm::LawSpec& law) {
  return fjm::parse_scenario(scenario_yaml(law)).controller;
}

fjm::ControllerParams params(fjm::Method m) { return params(fjm::law_spec(m)); }

fjm::Scenario golden(const std::string& name) {
  return fjm::load_scenario_file(std::string(FJM_GOLDEN_DIR) + "/" + name + ".yaml");
}

fjm::TickSignals signals(double eps1, double s, const fjm::State& x = {0.5, 0.0, 1.4, 0.0}) {
  fjm::TickSignals sig;
  sig.eps1 = eps1;
  sig.s = s;
  sig.phi = fjm::FuzzyBasis()(x);
  return sig;
}

std::vector<std::string> law_names() {
  std::vector<std::string> out;
  for (const fjm::LawSpec* l : fjm::registered_laws()) out.push_back(l->name);
  return out;
}

class EveryLaw : public ::testing::TestWithParam<std::string> {
 protected:
  const fjm::LawSpec& law() const { return *fjm::find_law(GetParam()); }
};

TEST(LawRegistry, HoldsTheBuiltInLawsAndTheTestLaw) {
  ASSERT_TRUE(kTestLawRegistered);
  EXPECT_EQ(law_names(), (std::vector<std::string>{"M1", "M2", "M3", "T0"}));
  EXPECT_EQ(fjm::find_law("M4"), nullptr);
  EXPECT_THROW(fjm::law_spec(fjm::Method("M4")), std::invalid_argument);
  EXPECT_EQ(fjm::law_names(), "M1, M2, M3 or T0");
  EXPECT_EQ(fjm::law_names(true), "M1");
  // A name is registered once; a key means one thing in every law.
  EXPECT_THROW(fjm::register_law(test_law()), std::logic_error);
  static const fjm::LawSpec clash{"T1", fjm::LawSpec::Constraint::Monitored,
                                  {fjm::own_number("eta", fjm::Check::Positive)},
                                  test_law().make};
  EXPECT_THROW(fjm::register_law(clash), std::logic_error);
  static const fjm::LawSpec level{"T2", fjm::LawSpec::Constraint::Monitored,
                                  {fjm::own_number("kc", fjm::Check::Positive)}, test_law().make};
  EXPECT_THROW(fjm::register_law(level), std::logic_error);
  EXPECT_EQ(law_names().size(), 4u);
}

TEST(LawRegistry, MethodIsAValueNamingTheLaw) {
  EXPECT_EQ(fjm::Method("M1"), fjm::Method::M1);
  EXPECT_NE(fjm::Method("M1"), fjm::Method::M2);
  EXPECT_NE(fjm::Method("M1x"), fjm::Method::M1);
  EXPECT_STREQ(fjm::to_string(fjm::Method::M3), "M3");
  EXPECT_EQ(fjm::ControllerParams{}.method, fjm::Method::M1);
  std::string name = "T0";
  const fjm::Method m(name.c_str());
  name = "xx";  // the name is copied
  EXPECT_STREQ(m.name(), "T0");
  EXPECT_EQ(fjm::make_law(params(test_law()))->method(), fjm::Method("T0"));
}

// Parse -> validate -> dump -> parse gives the same text and hash, and the Controller runs it.
TEST_P(EveryLaw, ScenarioRoundTripAndRun) {
  const fjm::Scenario s = fjm::parse_scenario(scenario_yaml(law()), "every_law.yaml");
  EXPECT_EQ(s.controller.method, fjm::Method(law().name));
  EXPECT_NO_THROW(fjm::validate(s));
  const std::string text = fjm::scenario_to_yaml(s);
  EXPECT_NE(text.find(std::string("  method: ") + law().name + "\n"), std::string::npos) << text;
  for (const fjm::ControllerKey* k : fjm::controller_keys(law()))
    if (k->kind != fjm::KeyKind::Method && k->dump_default) {
      EXPECT_NE(text.find(std::string("\n  ") + k->key + ": "), std::string::npos)
          << k->key << " not dumped:\n" << text;
    } else if (k->kind != fjm::KeyKind::Method) {
      // An option beyond the paper at its default is not written (existing hashes stay).
      EXPECT_EQ(text.find(std::string("\n  ") + k->key + ": "), std::string::npos)
          << k->key << " dumped at its default:\n" << text;
    }
  const fjm::Scenario back = fjm::parse_scenario(text);
  EXPECT_EQ(fjm::scenario_to_yaml(back), text);
  EXPECT_EQ(fjm::scenario_hash(back), fjm::scenario_hash(s));
  EXPECT_EQ(back.controller.law_values, s.controller.law_values);

  fjm::Simulator sim(s);
  const auto f0 = sim.run_iteration(0);
  const auto f1 = sim.run_iteration(1);
  EXPECT_TRUE(std::isfinite(f0.J) && std::isfinite(f1.J));
  EXPECT_GT(f1.delta_T, 0.0);  // it learned
  EXPECT_EQ(sim.previous()->samples(), std::size_t(s.timing.ticks()) + 1);
}

// Every required key of the law is required; every key another law declares is an error.
TEST_P(EveryLaw, DeclaredKeysAreRequiredAndOthersRejected) {
  const std::string y = scenario_yaml(law());
  for (const fjm::ControllerKey* k : fjm::controller_keys(law())) {
    if (k->kind != fjm::KeyKind::Number || !k->required) continue;
    const std::string line = std::string("  ") + k->key + ": " + std::to_string(sample_value(*k)) + "\n";
    std::string without = y;
    without.erase(without.find(line), line.size());
    try {
      fjm::parse_scenario(without);
      ADD_FAILURE() << k->key << " not required";
    } catch (const fjm::ScenarioError& e) {
      EXPECT_EQ(e.key(), std::string("controller.") + k->key);
      EXPECT_EQ(std::string(e.what()), "controller." + std::string(k->key) + ": missing required key");
    }
    // and checked by validate() on a programmatic scenario
    fjm::Scenario s = fjm::parse_scenario(y);
    fjm::set_number(*k, s.controller, -1.0);
    EXPECT_THROW(fjm::validate(s), fjm::ScenarioError) << k->key;
  }
  for (const fjm::LawSpec* other : fjm::registered_laws())
    for (const fjm::ControllerKey& k : other->keys) {
      const auto mine = fjm::controller_keys(law());
      if (std::any_of(mine.begin(), mine.end(), [&](auto* m) { return std::string(m->key) == k.key; }))
        continue;
      try {
        fjm::parse_scenario(y + "  " + k.key + ": 0.5\n");
        ADD_FAILURE() << k.key << " accepted by " << law().name;
      } catch (const fjm::ScenarioError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "controller." + std::string(k.key) + ": not used by method " + law().name);
      }
    }
}

// A positive s lowers u, for any (non-negative delta) estimates: u is decreasing in s.
TEST_P(EveryLaw, PositiveSLowersU) {
  for (auto sw : {fjm::Switching::Tanh, fjm::Switching::Sign}) {
    auto p = params(law());
    p.switching = sw;
    auto law = fjm::make_law(p);
    law->begin_iteration(nullptr, 10);
    EXPECT_LT(law->control(signals(0.01, 0.3)), law->control(signals(0.01, 0.0)));
    EXPECT_GT(law->control(signals(0.01, -0.3)), law->control(signals(0.01, 0.0)));
    // Property over random estimates (learned through a few Euler steps) and random s pairs.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> S(-1.0, 1.0), E(-0.06, 0.06);
    for (int i = 0; i < 10; ++i) law->advance(i, signals(E(rng), S(rng)), 0.01);
    for (int trial = 0; trial < 500; ++trial) {
      double a = S(rng), b = S(rng);
      if (a > b) std::swap(a, b);
      if (b - a < 1e-6) continue;
      const double e = E(rng);
      EXPECT_LT(law->control(signals(e, b)), law->control(signals(e, a)))
          << "s " << a << " < " << b << " eps1 " << e;
    }
  }
}

// theta_hat_k(0) = theta_hat_{k-1}(T), delta_hat_k(0) = delta_hat_{k-1}(T).
TEST_P(EveryLaw, AlignsEstimatesWithThePreviousIterationsEnd) {
  auto law = fjm::make_law(params(this->law()));
  fjm::LearningTrajectory prev;
  prev.resize(4);
  for (std::size_t j = 0; j < prev.theta.size(); ++j) prev.theta[j] = 0.01 * double(j);
  for (std::size_t j = 0; j < prev.delta.size(); ++j) prev.delta[j] = 1.0 + double(j);
  law->begin_iteration(&prev, 4);
  EXPECT_EQ(law->delta(), 5.0);
  for (int l = 0; l < fjm::kRules; ++l)  // a law without theta (M3) keeps it zero
    EXPECT_EQ(law->theta()[l], law->learns_theta() ? prev.theta_at(4)[l] : 0.0);
  fjm::LearningTrajectory wrong;
  wrong.resize(3);
  EXPECT_THROW(law->begin_iteration(&wrong, 4), std::invalid_argument);
}

// advance() is one explicit Euler step: the change is dt times a rate that does not depend on
// dt (2 dt moves twice as far, 0 not at all), and control() reads the estimates only.
TEST_P(EveryLaw, AdvanceIsAnExplicitEulerStep) {
  const auto p = params(law());
  fjm::LearningTrajectory prev;
  prev.resize(2);
  for (std::size_t j = 0; j < prev.theta.size(); ++j) prev.theta[j] = 0.1 + 0.001 * double(j);
  for (std::size_t j = 0; j < prev.delta.size(); ++j) prev.delta[j] = 0.5 + 0.1 * double(j);
  const auto sig = signals(0.02, 0.4);
  auto stepped = [&](double dt) {
    auto l = fjm::make_law(p);
    l->begin_iteration(&prev, 2);
    const double u0 = l->control(sig);
    EXPECT_EQ(l->control(sig), u0);  // no side effect
    l->advance(1, sig, dt);
    return std::make_pair(l->delta(), l->theta());
  };
  const auto [d0, th0] = stepped(0.0);
  const auto [d1, th1] = stepped(1e-3);
  const auto [d2, th2] = stepped(2e-3);
  EXPECT_EQ(d0, prev.delta[2]);
  EXPECT_NE(d1, d0);
  EXPECT_NEAR(d2 - d0, 2 * (d1 - d0), 1e-12 * (1 + std::fabs(d0)));
  for (int l = 0; l < fjm::kRules; ++l)
    EXPECT_NEAR(th2[l] - th0[l], 2 * (th1[l] - th0[l]), 1e-12 * (1 + std::fabs(th0[l])));
}

// A law that enforces the constraint aborts at the first violation and holds its estimates for
// the rest of the iteration; with on_violation: monitor it runs on. A law that only monitors it
// reports the violation and never aborts.
TEST_P(EveryLaw, ConstraintViolationAbortsOrIsMonitored) {
  fjm::Scenario s = fjm::parse_scenario(scenario_yaml(law()));
  s.controller.kc = 1e-4;  // every law leaves |eps1| < 1e-4 within T = 1 s (M1 at tick 2791)
  s.timing.iterations = 1;
  const bool enforced = law().constraint == fjm::LawSpec::Constraint::Enforced;
  EXPECT_EQ(fjm::make_law(s.controller)->aborts_on_violation(), enforced);
  fjm::Simulator sim(s);
  const auto f = sim.run_iteration(0);
  ASSERT_TRUE(f.violated);
  const auto& lt = *sim.previous();
  if (enforced) {
    ASSERT_GT(f.abort_tick, 0);
    for (int i = f.abort_tick; i <= lt.n; ++i) {
      EXPECT_EQ(lt.delta[std::size_t(i)], f.delta_T);
      for (int l = 0; l < fjm::kRules; ++l) EXPECT_EQ(lt.theta_at(i)[l], f.theta_T[l]);
    }
    s.controller.on_violation = fjm::ViolationPolicy::Monitor;
    EXPECT_FALSE(fjm::make_law(s.controller)->aborts_on_violation());
    fjm::Simulator monitored(s);
    const auto m = monitored.run_iteration(0);
    EXPECT_TRUE(m.violated);
    EXPECT_EQ(m.abort_tick, -1);
  } else {
    EXPECT_EQ(f.abort_tick, -1);
    // The parser refuses abort for it; a programmatic abort is still only monitored.
    s.controller.on_violation = fjm::ViolationPolicy::Abort;
    EXPECT_FALSE(fjm::make_law(s.controller)->aborts_on_violation());
    try {
      fjm::parse_scenario(scenario_yaml(law()) + "  on_violation: abort\n");
      ADD_FAILURE() << "abort accepted";
    } catch (const fjm::ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("controller.on_violation: only M1 aborts on "
                                                   "violation (got 'abort' for method ") +
                                           law().name + ")");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, EveryLaw, ::testing::ValuesIn(law_names()),
                         [](const auto& info) { return info.param; });

// The test law, end to end from its YAML: defaults, the exact dump, its own rules and the run.
TEST(TestLaw, ParseValidateDumpRun) {
  const std::string y = kPaperBody + "controller: {method: T0, lambda: [1.0, 2.0, 2.0], iota: 12.0, eta: 10.0, gain: 3.0}\n";
  const fjm::Scenario s = fjm::parse_scenario(y, "t0.yaml");
  EXPECT_EQ(s.controller.law_values, (std::map<std::string, double>{{"gain", 3.0}, {"leak", 0.25}}));
  EXPECT_FALSE(s.controller.kc.has_value());
  const std::string text = fjm::scenario_to_yaml(s);
  const std::string controller = text.substr(text.find("controller:\n"));
  EXPECT_EQ(controller,
            "controller:\n"
            "  method: T0\n"
            "  lambda: [1.0, 2.0, 2.0]\n"
            "  iota: 12.0\n"
            "  eta: 10.0\n"
            "  switching: tanh\n"
            "  on_violation: monitor\n"
            "  fuzzy_width: 0.01\n"
            "  gain: 3.0\n"
            "  leak: 0.25\n");
  EXPECT_EQ(fjm::scenario_to_yaml(fjm::parse_scenario(text)), text);

  auto expect_error = [&](const std::string& yaml, const std::string& msg) {
    try {
      fjm::parse_scenario(yaml);
      ADD_FAILURE() << "no error; expected " << msg;
    } catch (const fjm::ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()), msg);
    }
  };
  const std::string c = "controller: {method: T0, lambda: [1.0, 2.0, 2.0], iota: 12.0, eta: 10.0";
  expect_error(kPaperBody + c + "}\n", "controller.gain: missing required key");
  expect_error(kPaperBody + c + ", gain: 0.0}\n", "controller.gain: must be > 0 (got 0)");
  expect_error(kPaperBody + c + ", gain: 1.0, leak: 1.0}\n",
               "controller.leak: must be in the open interval (0, 1) (got 1)");
  expect_error(kPaperBody + c + ", gain: 1.0, c1: 2.0}\n", "controller.c1: not used by method T0");
  expect_error(kPaperBody + c + ", gain: 1.0, gamma: 2.0}\n", "controller.gamma: unknown key");
  expect_error(kPaperBody + "controller: {method: M4}\n",
               "controller.method: unknown method 'M4' (expected M1, M2, M3 or T0)");

  // The controller runs it: u = -gain s - f_hat tanh(s/iota) at tick 0 (f_hat = 0).
  fjm::Controller ctrl(s);
  ctrl.begin_iteration(0, nullptr);
  const auto out = ctrl.step(0, s.plant.initial_state);
  EXPECT_EQ(out.u, -3.0 * out.sample.s);
  EXPECT_EQ(ctrl.law().method(), fjm::Method("T0"));
  fjm::Simulator sim(s);
  sim.run_iteration(0);
  EXPECT_GT(sim.previous()->delta.back(), 0.0);
  for (double th : sim.previous()->theta) EXPECT_EQ(th, 0.0);
}

// One Euler step of each learning law equals the formula of algorithm.md evaluated by hand.
TEST(Laws, EulerStepsAreTheLearningLaws) {
  const double dt = 1e-3, eps1 = 0.02, s = 0.4;
  const auto sig = signals(eps1, s);
  fjm::LearningTrajectory prev;
  prev.resize(2);
  for (std::size_t j = 0; j < prev.theta.size(); ++j) prev.theta[j] = 0.1 + 0.001 * double(j);
  for (std::size_t j = 0; j < prev.delta.size(); ++j) prev.delta[j] = 0.5 + 0.1 * double(j);
  for (auto m : {fjm::Method::M1, fjm::Method::M2, fjm::Method::M3}) {
    const auto p = params(m);
    auto law = fjm::make_law(p);
    law->begin_iteration(&prev, 2);
    const fjm::Basis th0 = law->theta();
    const double d0 = law->delta();
    const double u = law->control(sig);
    law->advance(1, sig, dt);  // uses prev at tick 1
    const double rho = 1.0 / (*p.kc * *p.kc - eps1 * eps1);
    double dot = 0;
    for (int l = 0; l < fjm::kRules; ++l) dot += th0[l] * sig.phi[l];
    if (m == fjm::Method::M1) {
      EXPECT_NEAR(u, -p.c1 * s / rho - d0 * std::tanh(s * rho / p.iota) - dot, 1e-12);
      for (int l = 0; l < fjm::kRules; ++l) {
        const double d = (-p.zeta * th0[l] + p.zeta * prev.theta_at(1)[l] + p.eta * s * rho * sig.phi[l]) / (1 - p.zeta);
        EXPECT_NEAR(law->theta()[l], th0[l] + dt * d, 1e-12);
      }
      const double dd = (-p.alpha * d0 + p.alpha * prev.delta[1] + p.beta * std::fabs(s * rho)) / (1 - p.alpha);
      EXPECT_NEAR(law->delta(), d0 + dt * dd, 1e-12);
    } else if (m == fjm::Method::M2) {
      EXPECT_NEAR(u, -p.c1 * s - dot - d0 * std::tanh(s / p.iota), 1e-12);
      for (int l = 0; l < fjm::kRules; ++l) {
        const double d = (-p.zeta * th0[l] + p.zeta * prev.theta_at(1)[l] + p.eta * s * sig.phi[l]) / (1 - p.zeta);
        EXPECT_NEAR(law->theta()[l], th0[l] + dt * d, 1e-12);
      }
      const double dd = (-p.alpha * d0 + p.alpha * prev.delta[1] + p.beta * s * std::tanh(s / p.iota)) / (1 - p.alpha);
      EXPECT_NEAR(law->delta(), d0 + dt * dd, 1e-12);
    } else {
      EXPECT_NEAR(u, -p.c1 * s - d0 * std::tanh(s / p.iota), 1e-12);
      const double dd = (-p.zeta * d0 + p.zeta * prev.delta[1] + p.eta * std::fabs(s)) / (1 - p.zeta);
      EXPECT_NEAR(law->delta(), d0 + dt * dd, 1e-12);
      for (double v : law->theta()) EXPECT_EQ(v, 0.0);
    }
  }
}

TEST(Laws, SmoothDeltaLawAndSignSwitching) {
  auto p = params(fjm::Method::M1);
  p.delta_law = fjm::DeltaLaw::Smooth;
  auto law = fjm::make_law(p);
  law->begin_iteration(nullptr, 2);
  const double s = 0.4, eps1 = 0.02, dt = 1e-3;
  law->advance(0, signals(eps1, s), dt);
  const double sr = s / (*p.kc * *p.kc - eps1 * eps1);
  EXPECT_NEAR(law->delta(), dt * p.beta * sr * std::tanh(sr / p.iota) / (1 - p.alpha), 1e-12);

  auto q = params(fjm::Method::M3);
  q.switching = fjm::Switching::Sign;
  auto m3 = fjm::make_law(q);
  fjm::LearningTrajectory prev;
  prev.resize(1);
  prev.delta = {0.0, 2.0};
  m3->begin_iteration(&prev, 1);
  EXPECT_DOUBLE_EQ(m3->control(signals(0, 0.25)), -q.c1 * 0.25 - 2.0);
  EXPECT_DOUBLE_EQ(m3->control(signals(0, 0.0)), 0.0);
}

// The first learning sample of iteration k equals the last of iteration k-1 (alignment through
// the whole controller), and every sample of the trajectory is written.
TEST(Controller, LearningSamplesAlignAcrossIterations) {
  auto sc = golden("paper_m1");
  sc.timing.T = 1.0;
  fjm::Simulator sim(sc);
  sim.run_iteration(0);
  const fjm::LearningTrajectory first = *sim.previous();
  ASSERT_EQ(first.samples(), std::size_t(sc.timing.ticks()) + 1);
  EXPECT_EQ(first.delta[0], 0.0);  // k = 0 starts at zero
  sim.run_iteration(1);
  const fjm::LearningTrajectory& second = *sim.previous();
  EXPECT_EQ(second.delta[0], first.delta[std::size_t(first.n)]);
  for (int l = 0; l < fjm::kRules; ++l) EXPECT_EQ(second.theta_at(0)[l], first.theta_at(first.n)[l]);
  EXPECT_GT(second.delta[std::size_t(second.n)], second.delta[0]);
}

TEST(Controller, M1AbortHoldsEstimatesAndStops) {
  auto sc = golden("paper_m1_kc0.4");
  sc.timing.iterations = 1;
  fjm::Simulator sim(sc);
  const auto f = sim.run_iteration(0);
  ASSERT_TRUE(f.violated);
  ASSERT_EQ(f.abort_tick, 28238);
  const auto& lt = *sim.previous();
  for (int i = f.abort_tick; i <= lt.n; ++i) {
    EXPECT_EQ(lt.delta[std::size_t(i)], f.delta_T);
    for (int l = 0; l < fjm::kRules; ++l) EXPECT_EQ(lt.theta_at(i)[l], f.theta_T[l]);
  }
  EXPECT_NE(lt.delta[std::size_t(f.abort_tick - 1)], f.delta_T);
}

TEST(Controller, MonitorPolicyDoesNotAbort) {
  auto sc = golden("paper_m1_kc0.4");
  sc.controller.on_violation = fjm::ViolationPolicy::Monitor;
  fjm::Simulator sim(sc);
  const auto f = sim.run_iteration(0);
  EXPECT_TRUE(f.violated);
  EXPECT_EQ(f.abort_tick, -1);
}

TEST(Controller, TicksMustComeInOrder) {
  auto sc = golden("paper_m1");
  fjm::Controller c(sc);
  c.begin_iteration(0, nullptr);
  const fjm::State x = sc.plant.initial_state;
  c.step(0, x);
  EXPECT_THROW(c.step(2, x), std::logic_error);
  EXPECT_THROW(c.step(0, x), std::logic_error);
  EXPECT_NO_THROW(c.step(1, x));
}

// control() then advance() is step(), bit for bit, over whole iterations of every law (an M1
// abort included: paper_m1_kc0.4 aborts at tick 28 238), with the plant stepped in between as
// the simulator does; and a control() that was not advanced refuses the next one.
TEST(Controller, ControlThenAdvanceIsStepBitForBit) {
  for (const char* name : {"paper_m1", "paper_m1_kc0.4", "paper_m2_eta10", "paper_m3"}) {
    auto sc = golden(name);
    sc.timing.T = std::min(sc.timing.T, 6.0);
    fjm::Controller whole(sc), halves(sc);
    fjm::PlantSimulator plant(sc.plant, sc.timing.dt);
    fjm::LearningTrajectory prev_w, prev_h;
    for (int k = 0; k < 2; ++k) {
      whole.begin_iteration(k, k ? &prev_w : nullptr);
      halves.begin_iteration(k, k ? &prev_h : nullptr);
      plant.reset(sc.plant.initial_state);
      for (int i = 0; i <= whole.n(); ++i) {
        const fjm::State x = plant.state();
        const fjm::TickOutput a = whole.step(i, x);
        const fjm::TickOutput b = halves.control(i, x);
        if (!b.abort && !halves.done()) plant.step(b.u);
        halves.advance();
        ASSERT_EQ(std::memcmp(&a.u, &b.u, sizeof a.u), 0) << name << " k " << k << " tick " << i;
        ASSERT_EQ(a.abort, b.abort);
        ASSERT_EQ(whole.done(), halves.done()) << name << " tick " << i;
        if (whole.done()) break;
      }
      ASSERT_EQ(fjm::checksum(whole.learning()), fjm::checksum(halves.learning())) << name;
      EXPECT_EQ(whole.figures().J, halves.figures().J);
      EXPECT_EQ(whole.figures().abort_tick, halves.figures().abort_tick);
      prev_w = whole.learning();
      prev_h = halves.learning();
    }
  }
  auto sc = golden("paper_m1");
  fjm::Controller c(sc);
  c.begin_iteration(0, nullptr);
  const fjm::State x = sc.plant.initial_state;
  c.control(0, x);
  EXPECT_THROW(c.control(1, x), std::logic_error);
  c.advance();
  EXPECT_NO_THROW(c.control(1, x));
}

// The tracking sample carries the constraint band around y_d + e_r.
TEST(Controller, TrackingSampleBounds) {
  auto sc = golden("paper_m1");
  fjm::Controller c(sc);
  c.begin_iteration(0, nullptr);
  const auto out = c.step(0, sc.plant.initial_state);
  EXPECT_FALSE(out.abort);
  EXPECT_NEAR(out.sample.upper - out.sample.lower, 2 * *sc.controller.kc, 1e-15);
  EXPECT_NEAR(out.sample.eps1, 0.0, 1e-15);  // e_r(0) = e1(0)
  EXPECT_NEAR(out.sample.e_r, out.sample.e1, 1e-15);
  EXPECT_EQ(out.sample.u, out.u);
}

// The stepped reference stays within a few ulps of the closed form over a whole iteration.
TEST(Reference, StepperMatchesClosedForm) {
  const auto sc = golden("paper_m1");
  const fjm::Reference ref(sc.reference, 6);
  fjm::ReferenceStepper st(ref, sc.timing.dt);
  double worst = 0;
  for (int i = 0; i <= sc.timing.ticks(); ++i) {
    const auto a = st.at_tick(i), b = ref.at(i * sc.timing.dt);
    worst = std::max({worst, std::fabs(a.y - b.y), std::fabs(a.yd - b.yd), std::fabs(a.ydd - b.ydd),
                      std::fabs(a.yddd - b.yddd)});
  }
  EXPECT_LT(worst, 1e-14);
  // A jump (not the next tick) re-anchors exactly.
  const auto j = st.at_tick(7), e = ref.at(7 * sc.timing.dt);
  EXPECT_EQ(j.y, e.y);
}

}  // namespace

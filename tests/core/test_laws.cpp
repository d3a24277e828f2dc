// Control laws and the trial tick order: signs, learning-law Euler steps, alignment, abort policy.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fjm/controller.hpp"
#include "fjm/laws.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/simulator.hpp"

namespace {

fjm::ControllerParams params(fjm::Method m) {
  fjm::ControllerParams p;
  p.method = m;
  p.c1 = 2.0;
  p.lambda = {1, 2, 2};
  p.iota = 12;
  p.zeta = 0.9;
  p.eta = 10;
  p.alpha = 0.9;
  p.beta = 2;
  p.kc = 0.07;
  return p;
}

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

class EveryLaw : public ::testing::TestWithParam<fjm::Method> {};

// A positive s lowers u, for any (non-negative delta) estimates: u is decreasing in s.
TEST_P(EveryLaw, PositiveSLowersU) {
  for (auto sw : {fjm::Switching::Tanh, fjm::Switching::Sign}) {
    auto p = params(GetParam());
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
  auto law = fjm::make_law(params(GetParam()));
  fjm::LearningTrajectory prev;
  prev.resize(4);
  for (std::size_t j = 0; j < prev.theta.size(); ++j) prev.theta[j] = 0.01 * double(j);
  for (std::size_t j = 0; j < prev.delta.size(); ++j) prev.delta[j] = 1.0 + double(j);
  law->begin_iteration(&prev, 4);
  EXPECT_EQ(law->delta(), 5.0);
  for (int l = 0; l < fjm::kRules; ++l)  // M3 has no theta: it stays zero
    EXPECT_EQ(law->theta()[l], GetParam() == fjm::Method::M3 ? 0.0 : prev.theta_at(4)[l]);
  fjm::LearningTrajectory wrong;
  wrong.resize(3);
  EXPECT_THROW(law->begin_iteration(&wrong, 4), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Laws, EveryLaw,
                         ::testing::Values(fjm::Method::M1, fjm::Method::M2, fjm::Method::M3),
                         [](const auto& info) { return std::string(fjm::to_string(info.param)); });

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

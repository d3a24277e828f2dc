// The options beyond the paper for lasting learning (deploy/docs/learning.md): each
// equation against a hand computation, the bounds under adversarial input, the zero-phase Q filter,
// on_abort in the Simulator, and the defaults (the paper's law, the dump and hash of a scenario
// that does not name the options).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fjm/core/laws.hpp"
#include "fjm/core/q_filter.hpp"
#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"
#include "scenario_text.hpp"

namespace {

using fjm::Basis;
using fjm::kRules;

fjm::ControllerParams m1_params() {
  fjm::ControllerParams p;
  p.method = fjm::Method::M1;
  p.c1 = 2;
  p.lambda = {1, 2, 2};
  p.iota = 12;
  p.zeta = 0.9;
  p.eta = 10;
  p.alpha = 0.9;
  p.beta = 2;
  p.kc = 0.07;
  return p;
}

fjm::TickSignals signals(double eps1, double s) {
  fjm::TickSignals sig;
  sig.eps1 = eps1;
  sig.s = s;
  for (int l = 0; l < kRules; ++l) sig.phi[l] = 0.05 + 0.01 * l;  // not normalised: any phi
  return sig;
}

fjm::LearningTrajectory trajectory(int n, double scale) {
  fjm::LearningTrajectory lt;
  lt.resize(n);
  for (int i = 0; i <= n; ++i) {
    for (int l = 0; l < kRules; ++l) lt.theta_at(i)[l] = scale * std::sin(0.01 * i + l);
    lt.delta[std::size_t(i)] = scale * (1.0 + 0.001 * i);
  }
  return lt;
}

double norm(const Basis& b) {
  double r = 0;
  for (double v : b) r += v * v;
  return std::sqrt(r);
}

// ---- the Q filter ------------------------------------------------------------------------------

TEST(QFilter, UnitDcGainAConstantComesBackExactly) {
  std::vector<double> x(1001, 3.25), y(x.size());
  fjm::zero_phase_lowpass(x.data(), y.data(), x.size(), 1, 2e-4, 0.01);
  for (double v : y) EXPECT_EQ(v, 3.25);
}

TEST(QFilter, ImpulseResponseIsNonNegativeSymmetricAndSumsToOne) {
  const std::size_t n = 4001, m = 2000;
  std::vector<double> x(n, 0.0), y(n);
  x[m] = 1.0;
  fjm::zero_phase_lowpass(x.data(), y.data(), n, 1, 2e-4, 0.01);
  double sum = 0;
  for (double v : y) {
    EXPECT_GE(v, 0.0);
    sum += v;
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  // Zero phase: symmetric about the pulse (a causal filter would put its mass after it).
  for (std::size_t j = 1; j < 1500; ++j) EXPECT_NEAR(y[m + j], y[m - j], 1e-15) << j;
  EXPECT_GT(y[m], y[m + 1]);
}

TEST(QFilter, SymmetricPulseStaysSymmetric) {
  const std::size_t n = 3001, m = 1500;
  std::vector<double> x(n, 0.0), y(n);
  for (std::size_t j = 0; j <= 200; ++j) x[m + j] = x[m - j] = 1.0 - double(j) / 200.0;  // a tent
  fjm::zero_phase_lowpass(x.data(), y.data(), n, 1, 2e-4, 0.01);
  for (std::size_t j = 1; j < 1400; ++j) EXPECT_NEAR(y[m + j], y[m - j], 1e-13) << j;
  // The peak stays at the centre (no delay).
  std::size_t peak = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (y[i] > y[peak]) peak = i;
  EXPECT_EQ(peak, m);
}

TEST(QFilter, SineHasNoPhaseLagAndTheSquaredFirstOrderGain) {
  const double dt = 2e-4, tau = 0.01, w = 2 * M_PI * 5;  // 5 Hz: w tau = 0.31
  const std::size_t n = 30001;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(w * dt * double(i));
  fjm::zero_phase_lowpass(x.data(), y.data(), n, 1, dt, tau);
  // Away from the ends y = G sin(w t): fit G and a phase from the interior.
  double sc = 0, cc = 0, ss = 0;
  for (std::size_t i = 5000; i < n - 5000; ++i) {
    const double t = dt * double(i);
    sc += y[i] * std::sin(w * t);
    cc += y[i] * std::cos(w * t);
    ss += std::sin(w * t) * std::sin(w * t);
  }
  const double phase = std::atan2(cc, sc);
  EXPECT_NEAR(phase, 0.0, 1e-4);  // a single causal pass would lag by atan(w tau) = 0.30 rad
  // |Q| = |H|^2 of the ZOH first-order pass: a / |1 - (1 - a) e^{-jw dt}|, squared.
  const double a = -std::expm1(-dt / tau);
  const double h = a / std::abs(std::complex<double>(1.0) - (1.0 - a) * std::exp(std::complex<double>(0, -w * dt)));
  EXPECT_NEAR(sc / ss, h * h, 1e-3);
  EXPECT_NEAR(h * h, 1.0 / (1.0 + w * w * tau * tau), 2e-3);
}

TEST(QFilter, ColumnsAreFilteredIndependentlyAndInPlaceGivesTheSameBits) {
  const auto lt = trajectory(500, 1.0);
  std::vector<double> out(lt.theta.size()), inplace = lt.theta;
  fjm::zero_phase_lowpass(lt.theta.data(), out.data(), 501, kRules, 2e-4, 0.01);
  fjm::zero_phase_lowpass(inplace.data(), inplace.data(), 501, kRules, 2e-4, 0.01);
  EXPECT_EQ(std::memcmp(out.data(), inplace.data(), out.size() * sizeof(double)), 0);
  std::vector<double> col(501), colq(501);
  for (int i = 0; i <= 500; ++i) col[std::size_t(i)] = lt.theta_at(i)[3];
  fjm::zero_phase_lowpass(col.data(), colq.data(), 501, 1, 2e-4, 0.01);
  for (int i = 0; i <= 500; ++i) EXPECT_EQ(out[std::size_t(i) * kRules + 3], colq[std::size_t(i)]);
}

// ---- each option's equation, one Euler step by hand -------------------------------------------

TEST(LastingLearning, DeltaProjectionClampsTheEulerStepOntoTheInterval) {
  auto p = m1_params();
  p.delta_max = 0.5;
  auto law = fjm::make_law(p);
  law->begin_iteration(nullptr, 10);
  const auto sig = signals(0.01, 0.3);
  const double rho = 1.0 / (0.07 * 0.07 - 0.01 * 0.01), sr = 0.3 * rho;
  const double dt = 2e-4;
  // By hand: (1 - alpha) delta' = -alpha delta + alpha * 0 + beta |s rho|, from delta = 0.
  const double step = dt * (2.0 * std::fabs(sr) / (1 - 0.9));
  ASSERT_LT(step, 0.5);
  law->advance(0, sig, dt);
  EXPECT_DOUBLE_EQ(law->delta(), step);
  for (int i = 1; i < 10; ++i) law->advance(i, sig, dt);
  EXPECT_EQ(law->delta(), 0.5);  // 10 steps would reach 10 * step > 0.5: held at delta_max
  EXPECT_GT(10 * step, 0.5);
}

TEST(LastingLearning, DeltaProjectionKeepsDeltaAtOrAboveZero) {
  auto p = m1_params();
  p.delta_max = 100;
  p.delta_law = fjm::DeltaLaw::Smooth;  // beta s rho tanh(s rho/iota) >= 0 too; prev may be < 0
  auto law = fjm::make_law(p);
  fjm::LearningTrajectory prev = trajectory(10, -50.0);  // a negative stored delta pulls it down
  law->begin_iteration(&prev, 10);
  for (int i = 0; i < 10; ++i) {
    law->advance(i, signals(0.0, 0.0), 0.05);
    EXPECT_GE(law->delta(), 0.0);
  }
  EXPECT_EQ(law->delta(), 0.0);
}

TEST(LastingLearning, ThetaLeakageAddsMinusSigmaThetaToTheMixedLaw) {
  auto p = m1_params();
  p.theta_leakage = 0.3;
  auto law = fjm::make_law(p);
  const auto prev = trajectory(10, 2.0);
  law->begin_iteration(&prev, 10);
  const Basis th0 = law->theta();  // aligned: theta_prev(T)
  for (int l = 0; l < kRules; ++l) EXPECT_EQ(th0[l], prev.theta_at(10)[l]);
  const auto sig = signals(0.02, -0.1);
  const double rho = 1.0 / (0.07 * 0.07 - 0.02 * 0.02), g = 10 * (-0.1 * rho), dt = 1e-3;
  law->advance(3, sig, dt);
  for (int l = 0; l < kRules; ++l) {
    const double want = th0[l] + dt * (-0.9 * th0[l] + 0.9 * prev.theta_at(3)[l] + g * sig.phi[l] -
                                       0.3 * th0[l]) / (1 - 0.9);
    EXPECT_NEAR(law->theta()[l], want, 1e-12 * (1 + std::fabs(want))) << l;
  }
}

TEST(LastingLearning, PerpendicularLeakageActsOnlyOnThePartOfThetaOrthogonalToPhi) {
  auto p = m1_params();
  p.theta_leakage_perp = 2.0;
  auto law = fjm::make_law(p);
  const auto prev = trajectory(10, 1.0);
  law->begin_iteration(&prev, 10);
  const Basis th0 = law->theta();
  const auto sig = signals(0.0, 0.0);  // no drive: the step is the pull to prev and the leak
  const double dt = 1e-3;
  law->advance(0, sig, dt);
  double tp = 0, pp = 0;
  for (int l = 0; l < kRules; ++l) {
    tp += th0[l] * sig.phi[l];
    pp += sig.phi[l] * sig.phi[l];
  }
  double leak_dot_phi = 0;
  for (int l = 0; l < kRules; ++l) {
    const double perp = th0[l] - tp / pp * sig.phi[l];
    leak_dot_phi += perp * sig.phi[l];
    const double want =
        th0[l] + dt * (-0.9 * th0[l] + 0.9 * prev.theta_at(0)[l] - 2.0 * perp) / (1 - 0.9);
    EXPECT_NEAR(law->theta()[l], want, 1e-12) << l;
  }
  EXPECT_NEAR(leak_dot_phi, 0.0, 1e-12);  // the leak leaves theta . phi (the control) alone
}

TEST(LastingLearning, DirectFormStartsFromTheFilteredPreviousTrajectoryAndAddsD) {
  auto p = m1_params();
  p.learning_form = fjm::LearningForm::Direct;
  p.q_filter_tau = 0.004;
  const int n = 200;
  const double dt = 1e-3;
  auto law = fjm::make_law(p);
  const auto prev = trajectory(n, 1.5);
  std::vector<double> q(prev.theta.size());
  fjm::zero_phase_lowpass(prev.theta.data(), q.data(), n + 1, kRules, dt, 0.004);
  law->begin_iteration(&prev, n, dt);
  // theta_k(0) = Q[theta_{k-1}](0) (not theta_{k-1}(T): no alignment in the direct form).
  for (int l = 0; l < kRules; ++l) EXPECT_EQ(law->theta()[l], q[std::size_t(l)]);
  EXPECT_EQ(law->delta(), prev.delta[std::size_t(n)]);  // delta keeps the paper's law
  Basis D{};
  for (int i = 0; i < 5; ++i) {
    const auto sig = signals(0.01 * i, 0.2 - 0.1 * i);
    const double rho = 1.0 / (0.07 * 0.07 - sig.eps1 * sig.eps1), g = 10 * (sig.s * rho);
    law->advance(i, sig, dt);
    for (int l = 0; l < kRules; ++l) {
      D[l] += dt * (-0.9 * D[l] + g * sig.phi[l]) / (1 - 0.9);  // (1 - zeta) D' = -zeta D + g phi
      const double want = q[std::size_t(i + 1) * kRules + l] + D[l];
      EXPECT_NEAR(law->theta()[l], want, 1e-12 * (1 + std::fabs(want))) << i << " " << l;
    }
  }
}

TEST(LastingLearning, DirectFormFromNothingStartsAtZeroAndNeedsDt) {
  auto p = m1_params();
  p.learning_form = fjm::LearningForm::Direct;
  auto law = fjm::make_law(p);
  law->begin_iteration(nullptr, 10, 1e-3);
  for (double v : law->theta()) EXPECT_EQ(v, 0.0);
  EXPECT_THROW(law->begin_iteration(nullptr, 10), std::invalid_argument);
}

TEST(LastingLearning, DirectFormIsDeterministicForTheSamePrev) {
  auto p = m1_params();
  p.learning_form = fjm::LearningForm::Direct;
  p.theta_leakage_perp = 1.0;
  p.theta_max = 3.0;
  const auto prev = trajectory(300, 1.0);
  const fjm::LearningTrajectory copy = prev;  // another process's restored copy
  auto a = fjm::make_law(p), b = fjm::make_law(p);
  a->begin_iteration(&prev, 300, 2e-4);
  b->begin_iteration(&copy, 300, 2e-4);
  for (int i = 0; i < 300; ++i) {
    const auto sig = signals(0.03 * std::sin(i * 0.1), std::cos(i * 0.07));
    a->advance(i, sig, 2e-4);
    b->advance(i, sig, 2e-4);
    ASSERT_EQ(std::memcmp(a->theta().data(), b->theta().data(), sizeof(Basis)), 0) << i;
  }
}

// ---- bounds under adversarial input ------------------------------------------------------------

TEST(LastingLearning, BoundsHoldUnderHugeSAndLongRuns) {
  for (auto form : {fjm::LearningForm::Mixed, fjm::LearningForm::Direct}) {
    for (const char* m : {"M1", "M2"}) {
      auto p = m1_params();
      p.method = fjm::Method(m);
      p.learning_form = form;
      p.delta_max = 20;
      p.theta_max = 5;
      const int n = 400;
      const double dt = 2e-4;
      auto law = fjm::make_law(p);
      fjm::LearningTrajectory prev, cur;
      prev.resize(n);
      cur.resize(n);
      bool have_prev = false;
      for (int k = 0; k < 60; ++k) {
        law->begin_iteration(have_prev ? &prev : nullptr, n, dt);
        for (int i = 0; i <= n; ++i) {
          // Huge, sign-alternating s, eps1 near the boundary (rho ~ 1e4): every step pushes.
          const double s = (i % 7 < 3 ? 1 : -1) * 1e6 * (1 + k);
          const auto sig = signals(0.0699, s);
          for (int l = 0; l < kRules; ++l) cur.theta_at(i)[l] = law->theta()[l];
          cur.delta[std::size_t(i)] = law->delta();
          ASSERT_LE(norm(law->theta()), 5.0 * (1 + 1e-12)) << m << " k " << k << " i " << i;
          ASSERT_GE(law->delta(), 0.0);
          ASSERT_LE(law->delta(), 20.0);
          ASSERT_TRUE(std::isfinite(law->control(sig)));
          if (i < n) law->advance(i, sig, dt);
        }
        std::swap(prev, cur);
        have_prev = true;
      }
      EXPECT_EQ(law->delta(), 20.0) << m;  // it was pushed to the bound, and held there
      EXPECT_NEAR(norm(law->theta()), 5.0, 1e-9) << m;
    }
  }
}

TEST(LastingLearning, M3FHatIsProjectedToo) {
  auto p = m1_params();
  p.method = fjm::Method::M3;
  p.delta_max = 1.0;
  auto law = fjm::make_law(p);
  law->begin_iteration(nullptr, 100);
  for (int i = 0; i < 100; ++i) law->advance(i, signals(0, 1e3), 1e-3);
  EXPECT_EQ(law->delta(), 1.0);
}

// ---- defaults: the paper's law -----------------------------------------------------------------

TEST(LastingLearning, DefaultsAreThePapersLaw) {
  const fjm::ControllerParams d;
  EXPECT_EQ(d.delta_max, 0.0);
  EXPECT_EQ(d.theta_max, 0.0);
  EXPECT_EQ(d.theta_leakage, 0.0);
  EXPECT_EQ(d.theta_leakage_perp, 0.0);
  EXPECT_EQ(d.learning_form, fjm::LearningForm::Mixed);
  EXPECT_EQ(d.on_abort, fjm::OnAbort::Hold);
  EXPECT_EQ(d.q_filter_tau, 0.01);
}

const std::string kShort = "\n" + fjm::testing::paper_plant() +
                           "reference:\n"
                           "  terms:\n"
                           "    - {amplitude: 0.5, frequency: 1.0}\n"
                           "    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}\n"
                           "timing: {T: 1.0, dt: 0.0002, Ts: 0.9, iterations: 3}\n" +
                           fjm::testing::paper_m1_controller();

TEST(LastingLearning, OptionsAtTheirDefaultAreNotDumpedAndKeepTheHash) {
  const fjm::Scenario plain = fjm::parse_scenario(kShort);
  const fjm::Scenario named = fjm::parse_scenario(
      std::string(kShort) +
      "  delta_max: 0.0\n  theta_max: 0.0\n  theta_leakage: 0.0\n  theta_leakage_perp: 0.0\n"
      "  learning_form: mixed\n  q_filter_tau: 0.01\n  on_abort: hold\n");
  EXPECT_EQ(fjm::scenario_to_yaml(named), fjm::scenario_to_yaml(plain));
  EXPECT_EQ(fjm::scenario_hash(named), fjm::scenario_hash(plain));
  // Not at the default: written, read back, and another hash.
  const fjm::Scenario on = fjm::parse_scenario(
      std::string(kShort) + "  learning_form: direct\n  delta_max: 20.0\n  on_abort: last_completed\n");
  const std::string text = fjm::scenario_to_yaml(on);
  EXPECT_NE(text.find("  learning_form: direct\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  delta_max: 20.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  on_abort: last_completed\n"), std::string::npos) << text;
  EXPECT_NE(fjm::scenario_hash(on), fjm::scenario_hash(plain));
  const fjm::Scenario back = fjm::parse_scenario(text);
  EXPECT_EQ(back.controller.learning_form, fjm::LearningForm::Direct);
  EXPECT_EQ(back.controller.delta_max, 20.0);
  EXPECT_EQ(back.controller.on_abort, fjm::OnAbort::LastCompleted);
  EXPECT_EQ(fjm::scenario_to_yaml(back), text);
}

TEST(LastingLearning, BadValuesAreRefusedNamingTheKey) {
  auto refused = [](const std::string& extra) {
    return fjm::testing::parse_error(std::string(kShort) + extra);
  };
  EXPECT_EQ(refused("  delta_max: -1.0\n"), "controller.delta_max: must be >= 0 (got -1)");
  EXPECT_EQ(refused("  theta_max: .nan\n").rfind("controller.theta_max: ", 0), 0u);
  EXPECT_EQ(refused("  q_filter_tau: 0.0\n"), "controller.q_filter_tau: must be > 0 (got 0)");
  EXPECT_EQ(refused("  theta_leakage_perp: -2.0\n"),
            "controller.theta_leakage_perp: must be >= 0 (got -2)");
  EXPECT_EQ(refused("  learning_form: exact\n").rfind("controller.learning_form: ", 0), 0u);
  EXPECT_EQ(refused("  on_abort: retry\n").rfind("controller.on_abort: ", 0), 0u);
}

TEST(LastingLearning, M3TakesDeltaMaxButNoThetaOption) {
  std::string m3 = kShort;
  m3.replace(m3.find("  alpha: 0.9\n  beta: 2.0\n"), std::strlen("  alpha: 0.9\n  beta: 2.0\n"), "");
  m3.replace(m3.find("method: M1"), 10, "method: M3");
  m3.replace(m3.find("  kc: 0.07\n"), 11, "");
  EXPECT_NO_THROW(fjm::parse_scenario(m3 + "  delta_max: 3.0\n"));
  try {
    fjm::parse_scenario(m3 + "  learning_form: direct\n");
    ADD_FAILURE() << "accepted";
  } catch (const fjm::ScenarioError& e) {
    EXPECT_STREQ(e.what(), "controller.learning_form: not used by method M3");
  }
}

// ---- on_abort in the Simulator ---------------------------------------------------------------

// kc = 0.0005 on this short task: iteration 0 aborts (and the reference does not vary).
fjm::Scenario aborting(fjm::OnAbort on_abort) {
  fjm::Scenario s = fjm::parse_scenario(kShort);
  s.controller.kc = 0.0005;
  s.controller.on_abort = on_abort;
  return s;
}

TEST(LastingLearning, OnAbortLastCompletedLearnsNothingFromAnAbortedIteration) {
  fjm::Simulator hold(aborting(fjm::OnAbort::Hold)), last(aborting(fjm::OnAbort::LastCompleted));
  const auto h0 = hold.run_iteration(0), l0 = last.run_iteration(0);
  ASSERT_GE(l0.abort_tick, 0) << "the scenario must abort iteration 0";
  EXPECT_EQ(fjm::figures_to_json(h0), fjm::figures_to_json(l0));
  // The aborted iteration's samples are what is committed for it, in both.
  EXPECT_EQ(fjm::checksum(hold.last_learning()), fjm::checksum(last.last_learning()));
  EXPECT_TRUE(hold.previous().has_value());
  EXPECT_FALSE(last.previous().has_value());  // nothing completed: the next learns from zero
  // Same initial state and reference every iteration: from zero, iteration 1 repeats iteration 0.
  const auto l1 = last.run_iteration(1);
  auto again = l0;
  again.iteration = 1;
  EXPECT_EQ(fjm::figures_to_json(l1), fjm::figures_to_json(again));
  const auto h1 = hold.run_iteration(1);
  EXPECT_NE(fjm::figures_to_json(h1), fjm::figures_to_json(again));  // hold learned from it
}

TEST(LastingLearning, OnAbortLastCompletedKeepsTheLastCompletedIteration) {
  fjm::Scenario s = fjm::parse_scenario(kShort);
  s.controller.on_abort = fjm::OnAbort::LastCompleted;
  fjm::Simulator sim(s);
  const auto f0 = sim.run_iteration(0);
  ASSERT_LT(f0.abort_tick, 0);
  const auto completed = *sim.previous();
  // Iteration 1 aborts (the same task on a band too tight to hold), resumed from iteration 0.
  fjm::Scenario tight = s;
  tight.controller.kc = 0.0005;
  fjm::Simulator sim2(tight);
  sim2.set_previous(completed);
  const auto f1 = sim2.run_iteration(1);
  ASSERT_GE(f1.abort_tick, 0);
  ASSERT_TRUE(sim2.previous().has_value());
  EXPECT_EQ(fjm::checksum(*sim2.previous()), fjm::checksum(completed));  // still iteration 0's
  EXPECT_NE(fjm::checksum(sim2.last_learning()), fjm::checksum(completed));
  EXPECT_EQ(sim2.last_learning().iteration, 1);
}

}  // namespace

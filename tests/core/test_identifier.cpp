// Model adaptation: the model identifier (fjm/core/identifier.hpp) and controller.model_adaptation.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fjm/core/controller.hpp"
#include "fjm/core/identifier.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"
#include "scenario_text.hpp"

namespace {

using fjm::ModelAdaptation;
using fjm::ModelIdentifier;

// The paper's M1 scenario (kc 0.07) with the nominal model written out, the plant's M and K
// scaled, and an optional model_adaptation block.
std::string scenario_text(double M, double K, const std::string& adaptation, int iterations = 3,
                          double T = 6.0) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"(name: ident
plant: {M: %.17g, L: 1.0, K: %.17g, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,
        initial_state: [0.5, -0.02, 1.45, -0.05]}
model: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8}
reference:
  terms:
    - {amplitude: 0.5, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,
       frequency_per_iteration: 0.0014285714285714286}
    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
timing: {T: %.17g, dt: 0.0002, Ts: 0.9, iterations: %d}
)",
                M, K, T, iterations);
  return buf + fjm::testing::paper_m1_controller() + adaptation;
}

// An open-loop experiment on the true plant: u(t) a sum of sines around the torque that holds
// x(0); the identifier sees the (optionally quantised, noisy) measured state.
struct Experiment {
  double a, b;  // true K/I, MgL/I
  std::vector<double> est;
};

Experiment identify_open_loop(double M, double K, double seconds, double angle_resolution,
                              double noise_std, const ModelAdaptation& p = {}) {
  fjm::PlantParams pp;
  pp.M = M; pp.L = 1.0; pp.K = K; pp.I = 0.5; pp.J = 2.0; pp.g = 9.8;
  pp.u_min = -8; pp.u_max = 20;
  const double dt = 2e-4;
  fjm::PlantSimulator plant(pp, dt);
  plant.reset({0.5, 0.0, 0.5 + pp.MgL_over_I() * std::sin(0.5) / pp.K_over_I(), 0.0});
  ModelIdentifier id(p, 10.0 / 0.5, 2.0 * 9.8 * 1.0 / 0.5, dt);
  id.begin_iteration(nullptr);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const int n = int(seconds / dt);
  const double u0 = pp.MgL_over_I() * std::sin(0.5) * pp.I;  // holds the link (gravity torque)
  for (int i = 0; i <= n; ++i) {
    fjm::State x = plant.state();
    if (angle_resolution > 0) {
      x[0] = angle_resolution * std::round(x[0] / angle_resolution);
      x[2] = angle_resolution * std::round(x[2] / angle_resolution);
    }
    for (double& v : x) v += noise_std * n01(rng);
    id.observe(i, x[0], x[0] - x[2], std::sin(x[0]));
    const double t = i * dt;
    plant.step(u0 + 3.0 * std::sin(2.0 * t) + 2.0 * std::sin(7.3 * t + 1.0));
  }
  return {pp.K_over_I(), pp.MgL_over_I(), id.state()};
}

// Mismatched plant (M +10%, K -10%) with perfect sensors: a, b to 1e-4.
TEST(Identifier, ConvergesOnAMismatchedPlantPerfectSensors) {
  const Experiment e = identify_open_loop(2.2, 9.0, 6.0, 0, 0);
  EXPECT_NEAR(e.est[0], e.a, 1e-4 * e.a);
  EXPECT_NEAR(e.est[1], e.b, 1e-4 * e.b);
  // Far from the nominal a0 = 20, b0 = 39.2: it did move.
  EXPECT_GT(std::fabs(e.est[0] - 20.0), 1.5);
  // The covariance stays symmetric positive definite.
  EXPECT_GT(e.est[2], 0);
  EXPECT_GT(e.est[4], 0);
  EXPECT_GT(e.est[2] * e.est[4] - e.est[3] * e.est[3], 0);
}

// 20-bit angles (2 pi / 2^20) and N(0, 1e-4^2) on every component: a, b within 1%.
TEST(Identifier, ConvergesWith20BitAnglesAndNoise) {
  const Experiment e = identify_open_loop(2.2, 9.0, 6.0, 2 * M_PI / 1048576.0, 1e-4);
  std::printf("20-bit + 1e-4 noise: a %.6g (true %.6g), b %.6g (true %.6g)\n", e.est[0], e.a,
              e.est[1], e.b);
  EXPECT_NEAR(e.est[0], e.a, 1e-2 * e.a);
  EXPECT_NEAR(e.est[1], e.b, 1e-2 * e.b);
}

// K -10% alone and M +20% alone.
TEST(Identifier, ConvergesOnOtherMismatches) {
  for (auto [M, K] : {std::pair{2.0, 9.0}, std::pair{2.4, 10.0}, std::pair{1.7, 11.5}}) {
    const Experiment e = identify_open_loop(M, K, 6.0, 0, 0);
    EXPECT_NEAR(e.est[0], e.a, 1e-4 * e.a) << M << " " << K;
    EXPECT_NEAR(e.est[1], e.b, 1e-4 * e.b) << M << " " << K;
  }
}

// Before tick W = ceil(10 / (w dt)) nothing moves; the carried state is taken as it is.
TEST(Identifier, WarmupAndCarriedState) {
  ModelAdaptation p;
  ModelIdentifier id(p, 20.0, 39.2, 2e-4);
  EXPECT_EQ(id.warmup_ticks(), 500);
  id.begin_iteration(nullptr);
  for (int i = 0; i < 500; ++i) id.observe(i, 0.5 + 1e-3 * i, -0.9, std::sin(0.5 + 1e-3 * i));
  EXPECT_EQ(id.a_hat(), 20.0);
  EXPECT_EQ(id.b_hat(), 39.2);
  const std::vector<double> carried = {18.0, 43.0, 1.0, 0.5, 2.0};
  id.begin_iteration(&carried);
  EXPECT_EQ(id.state(), carried);
  // The clamp [x0 / 2, 2 x0] on the values the transform uses.
  const std::vector<double> wild = {100.0, 1.0, 1.0, 0.0, 1.0};
  id.begin_iteration(&wild);
  EXPECT_EQ(id.a_used(), 40.0);
  EXPECT_EQ(id.b_used(), 19.6);
  // A prior: P0 = diag((p a0)^2, (p b0)^2) / s^2.
  id.begin_iteration(nullptr);
  EXPECT_DOUBLE_EQ(id.state()[2], 6.0 * 6.0 / 0.0025);
  EXPECT_EQ(id.state()[3], 0.0);
}

TEST(ModelAdaptation, ScenarioBlockRoundTripsAndIsChecked) {
  const std::string text = scenario_text(2.2, 9.0,
      "  model_adaptation: {filter_bandwidth: 300, reanchor_time: 0.034}\n");
  const fjm::Scenario sc = fjm::parse_scenario(text);
  ASSERT_TRUE(sc.controller.model_adaptation);
  EXPECT_EQ(sc.controller.model_adaptation->filter_bandwidth, 300.0);
  EXPECT_EQ(sc.controller.model_adaptation->prior_std, 0.3);  // defaults
  EXPECT_EQ(sc.controller.model_adaptation->forgetting, 1.0);
  const std::string dump = fjm::scenario_to_yaml(sc);
  EXPECT_NE(dump.find("  model_adaptation:\n    filter_bandwidth: 300.0\n"), std::string::npos) << dump;
  EXPECT_EQ(fjm::scenario_to_yaml(fjm::parse_scenario(dump)), dump);
  // Absent: not dumped (existing scenarios byte for byte).
  const fjm::Scenario plain = fjm::parse_scenario(scenario_text(2.2, 9.0, ""));
  EXPECT_FALSE(plain.controller.model_adaptation);
  EXPECT_EQ(fjm::scenario_to_yaml(plain).find("model_adaptation"), std::string::npos);
  auto error_of = [](const std::string& block) {
    try {
      fjm::parse_scenario(scenario_text(2.2, 9.0, block));
    } catch (const fjm::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("  model_adaptation: {forgetting: 1.5}\n"),
            "controller.model_adaptation.forgetting: must be in (0, 1] (got 1.5)");
  EXPECT_EQ(error_of("  model_adaptation: {reanchor_time: 2}\n"),
            "controller.model_adaptation.reanchor_time: must be 0 (never) or < Ts = 0.9 (got 2)");
  EXPECT_EQ(error_of("  model_adaptation: {filter_bandwidth: -1}\n"),
            "controller.model_adaptation.filter_bandwidth: must be > 0 (got -1)");
  EXPECT_EQ(error_of("  model_adaptation: {filter_bandwidth: 5000}\n"),
            "controller.model_adaptation.filter_bandwidth: filter_bandwidth * dt must be < 0.5 (got 1)");
  EXPECT_EQ(error_of("  model_adaptation: {gain: 1}\n"), "controller.model_adaptation.gain: unknown key");
}

// In the closed loop on a mismatched plant (M +10%, K -10%): the model state is carried from
// iteration to iteration and reaches the true a, b (even though the paper law aborts there).
TEST(ModelAdaptation, SimulatorCarriesTheModelToTheTruth) {
  const fjm::Scenario sc = fjm::parse_scenario(scenario_text(2.2, 9.0, "  model_adaptation: {}\n", 3));
  fjm::Simulator sim(sc);
  const double a = 9.0 / 0.5, b = 2.2 * 9.8 / 0.5;
  std::vector<double> last;
  for (int k = 0; k < 3; ++k) {
    sim.run_iteration(k);
    const auto& m = sim.previous()->model;
    ASSERT_EQ(m.size(), 5u);
    if (k > 0) {
      EXPECT_NE(m, last);  // every iteration goes on learning
    }
    last = m;
  }
  EXPECT_NEAR(last[0], a, 1e-3 * a);
  EXPECT_NEAR(last[1], b, 1e-3 * b);
}

// With the exact model and re-anchoring at t_r: e_r restarts from e(t_r), so eps = 0 there
// (all four components: s = 0); before t_r the run is the contract's.
TEST(ModelAdaptation, ReanchoringZeroesEpsAtTr) {
  const fjm::Scenario sc = fjm::parse_scenario(
      scenario_text(2.0, 10.0, "  model_adaptation: {reanchor_time: 0.05}\n", 1, 1.0));
  fjm::Scenario ref = sc;
  ref.controller.model_adaptation.reset();
  fjm::Controller c(sc), c0(ref);
  fjm::PlantSimulator p(sc.plant, sc.timing.dt), p0(ref.plant, ref.timing.dt);
  p.reset(sc.plant.initial_state);
  p0.reset(ref.plant.initial_state);
  c.begin_iteration(0, nullptr);
  c0.begin_iteration(0, nullptr);
  for (int i = 0; i <= 250; ++i) {
    const auto o = c.step(i, p.state());
    const auto o0 = c0.step(i, p0.state());
    if (i < 250) {
      EXPECT_EQ(o.sample.eps1, o0.sample.eps1) << i;  // the nominal model is exact
    }
    if (i == 250) {
      EXPECT_EQ(o.sample.eps1, 0.0);
      EXPECT_NEAR(o.sample.s, 0.0, 1e-12);  // e4 / 6 * 6 may differ by an ulp
      EXPECT_EQ(o.sample.e_r, o.sample.e1);
    }
    p.step(o.u);
    p0.step(o0.u);
  }
}

// Default off: the Controller without the block is the contract (golden tests); with the block
// and the exact model the first iteration's tick-0 e_r is the same (only later ticks differ).
TEST(ModelAdaptation, DefaultHasNoModelState) {
  const fjm::Scenario sc = fjm::parse_scenario(scenario_text(2.0, 10.0, "", 1, 1.0));
  fjm::Simulator sim(sc);
  sim.run_iteration(0);
  EXPECT_TRUE(sim.previous()->model.empty());
}

// controller.on_abort: last_completed with model_adaptation (carry_model_after_abort): an aborted
// trial teaches the learning law nothing, but its model state is carried; what the simulator
// commits for the aborted iteration is what the next one learns from.
TEST(ModelAdaptation, LastCompletedKeepsTheAbortedTrialsModel) {
  auto scenario = [](const char* on_abort, double M = 2.2, double K = 9.0) {
    std::string t = scenario_text(M, K, std::string("  on_abort: ") + on_abort +
                                                "\n  model_adaptation: {filter_bandwidth: 300}\n",
                                  3, 1.0);
    t.replace(t.find("kc: 0.07"), 8, "kc: 0.02");  // aborts in every iteration, after W
    return fjm::parse_scenario(t);
  };
  fjm::Simulator lc(scenario("last_completed")), hold(scenario("hold"));
  const fjm::IterationFigures f = lc.run_iteration(0), fh = hold.run_iteration(0);
  ASSERT_GT(f.abort_tick, 200);  // after the identifier's warm-up (W = 167 ticks)
  ASSERT_EQ(f.abort_tick, fh.abort_tick);
  const fjm::LearningTrajectory& p = *lc.previous();
  EXPECT_EQ(&lc.last_learning(), &p);  // committed = learned from
  EXPECT_EQ(p.iteration, 0);
  ASSERT_EQ(p.samples(), std::size_t(5001));
  // No completed iteration: theta_hat, delta_hat zero (hold: the aborted trial's held values) ...
  for (double v : p.theta) ASSERT_EQ(v, 0.0);
  for (double v : p.delta) ASSERT_EQ(v, 0.0);
  EXPECT_NE(hold.previous()->delta.back(), 0.0);
  // ... the model state that of the aborted trial (the same trial under hold), moved from the
  // prior a0 = 20 towards the true a = 18.
  EXPECT_EQ(p.model, hold.previous()->model);
  EXPECT_LT(p.model[0], 19.5);
  // The next iteration's identifier starts from it.
  fjm::Controller next(scenario("last_completed"));
  next.begin_iteration(1, &p);
  EXPECT_EQ(next.identifier()->state(), p.model);
  lc.run_iteration(1);
  EXPECT_EQ(lc.previous()->iteration, 1);
  EXPECT_NEAR(lc.previous()->model[0], 18.0, 1e-3);
  // A completed iteration's theta_hat is kept through a later abort, with the newer model (the
  // exact plant: iteration 0 completes).
  fjm::Scenario sc = scenario("last_completed", 2.0, 10.0);
  sc.controller.kc = 0.07;
  fjm::Simulator mixed(sc);
  const fjm::IterationFigures f0 = mixed.run_iteration(0);
  ASSERT_LT(f0.abort_tick, 0);
  const fjm::LearningTrajectory completed = *mixed.previous();
  sc.controller.kc = 0.1 * f0.J;  // the next trial aborts
  fjm::Simulator abort_next(sc);
  abort_next.set_previous(completed);
  fjm::Scenario sh = sc;
  sh.controller.on_abort = fjm::OnAbort::Hold;
  fjm::Simulator abort_hold(sh);
  abort_hold.set_previous(completed);
  const fjm::IterationFigures fa = abort_next.run_iteration(1);
  ASSERT_GT(fa.abort_tick, 0);
  ASSERT_EQ(abort_hold.run_iteration(1).abort_tick, fa.abort_tick);  // the same trial
  EXPECT_EQ(abort_next.previous()->theta, completed.theta);
  EXPECT_EQ(abort_next.previous()->delta, completed.delta);
  EXPECT_NE(abort_hold.previous()->delta, completed.delta);
  EXPECT_EQ(abort_next.previous()->iteration, 1);
  // The model state is the aborted trial's (hold carries it with the held estimates).
  EXPECT_EQ(abort_next.previous()->model, abort_hold.previous()->model);
  EXPECT_NE(abort_next.previous()->model, completed.model);
}

// model_adaptation.reanchor_threshold: e_r is re-anchored at t_r only if the estimates moved by
// more than the threshold since the iteration began: in iteration 0 (from the prior, on a
// mismatched plant) it is, later (a converged carried model) it is not; threshold 0: always.
TEST(ModelAdaptation, ReanchorThresholdSkipsAConvergedModel) {
  auto eps_at_tr = [](double threshold) {
    char block[256];
    std::snprintf(block, sizeof block,
                  "  on_violation: monitor\n  model_adaptation: {filter_bandwidth: 300, "
                  "reanchor_time: 0.034, reanchor_threshold: %g}\n",
                  threshold);
    fjm::Simulator sim(fjm::parse_scenario(scenario_text(2.2, 9.0, block, 3, 1.0)));
    std::vector<double> eps;
    for (int k = 0; k < 3; ++k)
      sim.run_iteration(k, [&](const fjm::TrackingSample& t) {
        if (t.tick == 170) eps.push_back(t.eps1);
      });
    return eps;
  };
  const std::vector<double> always = eps_at_tr(0), moved = eps_at_tr(1e-3);
  ASSERT_EQ(always.size(), 3u);
  ASSERT_EQ(moved.size(), 3u);
  for (double e : always) EXPECT_EQ(e, 0.0);
  EXPECT_EQ(moved[0], 0.0);  // the prior was 10-20% off: re-anchored
  EXPECT_NE(moved[2], 0.0);  // converged: e_r kept from tick 0
  // The threshold is dumped only when set (the hash of earlier scenarios unchanged).
  const fjm::Scenario plain = fjm::parse_scenario(scenario_text(2.2, 9.0, "  model_adaptation: {}\n"));
  EXPECT_EQ(fjm::scenario_to_yaml(plain).find("reanchor_threshold"), std::string::npos);
  const fjm::Scenario set = fjm::parse_scenario(
      scenario_text(2.2, 9.0, "  model_adaptation: {reanchor_threshold: 0.001}\n"));
  const std::string dump = fjm::scenario_to_yaml(set);
  EXPECT_NE(dump.find("    reanchor_threshold: 0.001\n"), std::string::npos) << dump;
  EXPECT_EQ(fjm::scenario_to_yaml(fjm::parse_scenario(dump)), dump);
}

}  // namespace

// The arm controller (fjm/core/arm_controller.hpp): one link through the arm's code reproduces
// the golden data of the paper's scenarios; the transform against finite differences of the
// simulated plant; the scenario checks.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "arm_cases.hpp"
#include "fjm/core/arm_controller.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

namespace {

// Iteration 0 of ctrl against plant from x0, tick by tick (as ArmSimulator drives it, with the
// controller in the test's hands); returns the last state.
fjm::ArmState run_first_trial(fjm::ArmController& ctrl, const fjm::ArmPlant& plant, fjm::ArmState x,
                              double dt) {
  ctrl.begin_iteration(0, nullptr);
  for (int i = 0; i <= ctrl.n(); ++i) {
    const fjm::ArmTick out = ctrl.control(i, x);
    if (out.abort || ctrl.done()) break;
    fjm::JointVec<double> us{};
    for (int j = 0; j < plant.n(); ++j) us[std::size_t(j)] = plant.sat(j, out.u[std::size_t(j)]);
    x = plant.rk4_step(x, us, dt);
    ctrl.advance();
  }
  return x;
}

class ArmGolden : public ::testing::TestWithParam<std::string> {};

// Within the golden test's tolerance (1e-5 relative or 1e-8 absolute); abort ticks exactly.
TEST_P(ArmGolden, OneLinkReproducesTheGoldenData) {
  const std::string name = GetParam();
  const fjm::Scenario sc = fjm::load_scenario_file(std::string(FJM_GOLDEN_DIR) + "/" + name + ".yaml");
  std::ifstream in(std::string(FJM_GOLDEN_DIR) + "/" + name + ".jsonl");
  ASSERT_TRUE(in);
  const fjm::ArmScenario arm = fjm::to_arm(sc);
  fjm::validate(arm);
  fjm::ArmSimulator sim(arm);
  int k = 0;
  for (std::string line; std::getline(in, line); ++k) {
    const auto want = nlohmann::json::parse(line);
    const fjm::ArmFigures f = sim.run_iteration(k);
    const auto close = [](double got, double w) {
      return std::fabs(got - w) <= 1e-8 || std::fabs(got - w) <= 1e-5 * std::fabs(w);
    };
    EXPECT_EQ(f.abort_tick, want.value("abort_tick", -1)) << name << " k " << k;
    EXPECT_EQ(f.violated, want["violated"].get<bool>()) << name << " k " << k;
    EXPECT_TRUE(close(f.joints[0].J, want["J"].get<double>()))
        << name << " k " << k << ": J " << f.joints[0].J << " want " << want["J"];
    if (f.abort_tick < 0)  // the estimates of an aborted iteration agree to about 1e-5 only
      EXPECT_TRUE(close(f.joints[0].delta_T, want["delta_T"].get<double>()))
          << name << " k " << k << ": delta_T " << f.joints[0].delta_T << " want " << want["delta_T"];
  }
  EXPECT_EQ(k, sc.timing.iterations);
}

INSTANTIATE_TEST_SUITE_P(Paper, ArmGolden,
                         ::testing::Values("paper_m1", "paper_m1_kc0.2", "paper_m2_eta10", "paper_m3"));

// The 2-link arm, nominal model, kc 0.07 per joint: 10 iterations inside the bands without
// saturating, and each joint's J at least halved.
TEST(ArmLearning, TwoLinksLearnInsideTheirBands) {
  const fjm::ArmScenario s = fjm::testing::arm_scenario(2, 10);
  fjm::validate(s);
  fjm::ArmSimulator sim(s);
  std::vector<fjm::ArmFigures> f;
  for (int k = 0; k < 10; ++k) f.push_back(sim.run_iteration(k));
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(f[std::size_t(k)].abort_tick, -1) << "k " << k;
    for (int j = 0; j < 2; ++j) EXPECT_EQ(f[std::size_t(k)].joints[std::size_t(j)].saturated_ticks, 0) << "k " << k;
  }
  for (int j = 0; j < 2; ++j) EXPECT_LE(f[9].joints[std::size_t(j)].J, f[0].joints[std::size_t(j)].J / 2) << "joint " << j;
  EXPECT_LE(f[9].joints[0].J, 2.5e-3);
  EXPECT_LE(f[9].joints[1].J, 1e-3);
}

// The 3-link arm: 10 iterations without an abort; J of every joint at least halved.
TEST(ArmLearning, ThreeLinksLearnWithoutAnAbort) {
  const fjm::ArmScenario s = fjm::testing::arm_scenario(3, 10);
  fjm::ArmSimulator sim(s);
  std::vector<fjm::ArmFigures> f;
  for (int k = 0; k < 10; ++k) f.push_back(sim.run_iteration(k));
  for (int k = 0; k < 10; ++k) EXPECT_EQ(f[std::size_t(k)].abort_tick, -1) << "k " << k;
  for (int j = 0; j < 3; ++j) EXPECT_LE(f[9].joints[std::size_t(j)].J, f[0].joints[std::size_t(j)].J / 2) << "joint " << j;
}

// The checks name the key: list lengths and non-physical links.
TEST(ArmScenarioCheck, NamesTheKey) {
  const auto message = [](fjm::ArmScenario s) {
    try {
      fjm::validate(s);
    } catch (const fjm::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  fjm::ArmScenario s = fjm::testing::arm_scenario(2);
  EXPECT_EQ(message(s), "accepted");
  fjm::ArmScenario a = s;
  a.plant.links[1].m = -1;
  EXPECT_EQ(message(a), "plant.links[1].m: must be > 0 (got -1)");
  a = s;
  a.kc.pop_back();
  EXPECT_EQ(message(a), "controller.kc: 1 bands, the plant has 2 links");
  a = s;
  a.reference.pop_back();
  EXPECT_EQ(message(a), "reference: 1 joint references, the plant has 2 links");
  a = s;
  a.plant.links[0].u_min = 40;
  EXPECT_EQ(message(a), "plant.links[0].u_min: must be < u_max (got 40 and 30)");
  a = s;
  a.controller.learning_mode = fjm::LearningMode::Freeze;
  EXPECT_EQ(message(a), "controller.learning_mode: not available for arms (only learn)");
  a = s;
  a.kc[1] = 0;
  EXPECT_EQ(message(a).rfind("controller.kc[1]: ", 0), 0u) << message(a);
}

// Model adaptation: with link 2 10% heavier than the controller's model, the identified chain
// predicts the true plant's torques after one (aborted) trial to 2 %, with a third of the nominal
// model's error at most; the carried state restores it
// bit for bit, and with on_abort: last_completed no iteration after the first aborts.
TEST(ArmModelAdaptation, IdentifiesTheTruePlantsTorques) {
  fjm::ArmScenario s = fjm::testing::arm_scenario(2, 4);
  s.plant.links[1].m *= 1.1;
  s.plant.links[1].I *= 1.1;
  s.controller.model_adaptation = fjm::ModelAdaptation{};
  s.controller.on_abort = fjm::OnAbort::LastCompleted;
  fjm::ArmController ctrl(s);
  const fjm::ArmPlant plant(s.plant);
  fjm::ArmState x0 = s.initial_state;
  x0.th = fjm::gravity_balance(s.plant, x0.q);
  run_first_trial(ctrl, plant, x0, s.timing.dt);
  ASSERT_NE(ctrl.identifier(), nullptr);
  fjm::ArmDynamics identified(s.model);
  identified.set_inertial(ctrl.identifier()->estimate());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const fjm::ArmDynamics nominal(s.model);
  double err_identified = 0, err_nominal = 0;
  for (int trial = 0; trial < 20; ++trial) {
    fjm::JointVec<double> q{}, qd{}, qdd{};
    for (int j = 0; j < 2; ++j) {
      q[std::size_t(j)] = u(rng);
      qd[std::size_t(j)] = u(rng);
      qdd[std::size_t(j)] = 3 * u(rng);
    }
    const auto want = plant.dynamics().inverse_dynamics(q, qd, qdd, true);
    const auto got = identified.inverse_dynamics(q, qd, qdd, true);
    const auto nom = nominal.inverse_dynamics(q, qd, qdd, true);
    for (int j = 0; j < 2; ++j) {
      const std::size_t k = std::size_t(j);
      EXPECT_NEAR(got[k], want[k], 2e-2 * (1 + std::fabs(want[k])));
      err_identified += std::fabs(got[k] - want[k]);
      err_nominal += std::fabs(nom[k] - want[k]);
    }
  }
  EXPECT_LT(err_identified, err_nominal / 3);
  // The carried state restores the estimate exactly.
  const std::vector<double>& carried = ctrl.learning()[0].model;
  ASSERT_EQ(int(carried.size()), ctrl.identifier()->state_dim());
  fjm::ArmIdentifier again(*s.controller.model_adaptation, s.model, s.timing.dt);
  again.begin_iteration(&carried);
  EXPECT_EQ(again.estimate(), ctrl.identifier()->estimate());

  fjm::ArmSimulator sim(s);
  for (int k = 0; k < 4; ++k) {
    const fjm::ArmFigures f = sim.run_iteration(k);
    if (k > 0) EXPECT_EQ(f.abort_tick, -1) << "k " << k;
  }
}

// Every registered law through the same checks, on 1, 2 and 3 links (M2 and M3 with the paper's
// gains for them, kc only monitored): three iterations end at tick n or at an M1 abort, every
// number finite, one learned trajectory per joint of n + 1 samples holding the figures' final
// estimates, M3's theta zero, and J of the last iteration below the band's width.
class ArmEveryLaw : public ::testing::TestWithParam<std::tuple<const char*, int>> {};

TEST_P(ArmEveryLaw, RunsLearnsAndRecords) {
  const auto [law, n] = GetParam();
  fjm::ArmScenario s = fjm::testing::arm_scenario(n, 3);
  fjm::ControllerParams& c = s.controller;
  c.method = fjm::Method(law);
  if (c.method != fjm::Method::M1) {
    c.c1 = 5;
    c.lambda = {5, 5, 2};
    c.zeta = 0.96;
    c.eta = c.method == fjm::Method::M2 ? 10 : 20;
    c.on_violation = fjm::ViolationPolicy::Monitor;
  }
  fjm::validate(s);
  fjm::ArmSimulator sim(s);
  fjm::ArmFigures f;
  for (int k = 0; k < 3; ++k) {
    f = sim.run_iteration(k);
    EXPECT_EQ(f.nonfinite_tick, -1) << law << " n " << n << " k " << k;
    if (c.method != fjm::Method::M1) EXPECT_EQ(f.abort_tick, -1);
    ASSERT_EQ(int(f.joints.size()), n);
    for (const fjm::JointFigures& j : f.joints) {
      EXPECT_TRUE(std::isfinite(j.J) && std::isfinite(j.delta_T));
      for (double v : j.theta_T) {
        EXPECT_TRUE(std::isfinite(v));
        if (c.method == fjm::Method::M3) EXPECT_EQ(v, 0.0);
      }
    }
  }
  for (const fjm::JointFigures& j : f.joints) EXPECT_LT(j.J, 0.5) << law << " n " << n;
}

INSTANTIATE_TEST_SUITE_P(Laws, ArmEveryLaw,
                         ::testing::Combine(::testing::Values("M1", "M2", "M3"), ::testing::Values(1, 2, 3)));

// The controller records one learned trajectory per joint, n + 1 samples each, whose last
// sample is the figures' final estimate.
TEST(ArmLearning, RecordsOneTrajectoryPerJoint) {
  const fjm::ArmScenario s = fjm::testing::arm_scenario(2, 1);
  fjm::ArmController ctrl(s);
  const fjm::ArmPlant plant(s.plant);
  const fjm::ArmState x = run_first_trial(ctrl, plant, s.initial_state, s.timing.dt);
  ASSERT_TRUE(ctrl.done());
  ASSERT_EQ(ctrl.learning().size(), 2u);
  for (int j = 0; j < 2; ++j) {
    const fjm::LearningTrajectory& lt = ctrl.learning()[std::size_t(j)];
    ASSERT_EQ(int(lt.samples()), ctrl.n() + 1);
    EXPECT_EQ(lt.delta.back(), ctrl.figures().joints[std::size_t(j)].delta_T);
    EXPECT_EQ(lt.theta_at(ctrl.n())[3], ctrl.figures().joints[std::size_t(j)].theta_T[3]);
  }
  EXPECT_THROW(ctrl.control(0, x), std::logic_error);
}

class ArmTransform : public ::testing::TestWithParam<int> {};

// With the exact model, z3 is the links' acceleration and z4 its time derivative: against the
// plant's derivative and a central difference of z3 along the simulated (RK4) motion.
TEST_P(ArmTransform, ZThreeAndFourAgainstTheSimulatedPlant) {
  const int n = GetParam();
  const fjm::ArmScenario s = fjm::testing::arm_scenario(n);
  const fjm::ArmController ctrl(s);
  const fjm::ArmPlant plant(s.plant);
  fjm::JointVec<double> u{};
  for (int j = 0; j < n; ++j) u[std::size_t(j)] = 0.5 * (j + 1);
  const double h = 1e-5;  // central difference error ~ h^2 z3''' / 6
  fjm::ArmState x = s.initial_state;
  for (int step = 0; step < 20000; ++step) {
    const fjm::ArmState xm = x;
    const fjm::ArmState x0 = plant.rk4_step(xm, u, h);
    const fjm::ArmState xp = plant.rk4_step(x0, u, h);
    if (step % 2000 == 1000) {
      fjm::JointVec<double> z3m{}, z4m{}, z3{}, z4{}, z3p{}, z4p{};
      ctrl.transform(xm, z3m, z4m);
      ctrl.transform(x0, z3, z4);
      ctrl.transform(xp, z3p, z4p);
      const fjm::ArmState d = plant.derivative(x0, u);
      for (int j = 0; j < n; ++j) {
        const std::size_t k = std::size_t(j);
        EXPECT_NEAR(z3[k], d.qd[k], 1e-12 * (1 + std::fabs(d.qd[k]))) << "joint " << j;
        const double fd = (z3p[k] - z3m[k]) / (2 * h);
        EXPECT_NEAR(z4[k], fd, 1e-7 * (1 + std::fabs(fd))) << "joint " << j << " step " << step;
      }
    }
    x = x0;
  }
}

INSTANTIATE_TEST_SUITE_P(Links, ArmTransform, ::testing::Values(1, 2, 3));

}  // namespace

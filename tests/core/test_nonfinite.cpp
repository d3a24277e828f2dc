// A non-finite number in a run (state, tracking error, estimates, control) ends
// the iteration at that tick and marks it invalid (IterationFigures::invalid(), nonfinite_message):
// never J = 0 and "violated: no" with NaN estimates. A valid run is not touched (the golden tests).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "fjm/core/controller.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"

namespace {

fjm::Scenario golden(const std::string& name) {
  return fjm::load_scenario_file(std::string(FJM_GOLDEN_DIR) + "/" + name + ".yaml");
}

// The paper's M1 scenario cut to 0.2 s (1000 ticks).
fjm::Scenario short_m1() {
  fjm::Scenario sc = golden("paper_m1");
  sc.timing.T = 0.2;
  sc.timing.Ts = 0.1;
  sc.timing.iterations = 2;
  return sc;
}

TEST(NonFinite, AValidRunIsValid) {
  fjm::Simulator sim(short_m1());
  for (int k = 0; k < 2; ++k) {
    const fjm::IterationFigures f = sim.run_iteration(k);
    EXPECT_FALSE(f.invalid());
    EXPECT_EQ(f.nonfinite_tick, -1);
    EXPECT_TRUE(std::isfinite(f.J) && f.J > 0);
  }
}

// q1' = 1e308 (finite, accepted by the loader): the old result was J = 0, not violated, NaN
// estimates, exit 0.
TEST(NonFinite, HugeInitialVelocityEndsTheIterationAtTickZero) {
  fjm::Scenario sc = short_m1();
  sc.plant.initial_state[1] = 1e308;
  fjm::Simulator sim(sc);
  int ticks = 0;
  const fjm::IterationFigures f = sim.run_iteration(0, [&](const fjm::TrackingSample&) { ++ticks; });
  ASSERT_TRUE(f.invalid());
  EXPECT_EQ(f.nonfinite_tick, 0);
  EXPECT_EQ(ticks, 1);  // the iteration ended at the tick
  EXPECT_EQ(fjm::nonfinite_message(f),
            std::string("iteration 0: non-finite numbers from tick 0 (") + f.nonfinite_what +
                "): the run is invalid");
  EXPECT_FALSE(f.violated);
}

// q1 = 2e9 and q2 = 1e308 (x[2]): the fuzzy basis is 0/0 there, the control NaN. (An amplitude of
// 2e9 gives finite numbers: an M1 abort, or M2/M3 runs with J = 2e9, violated.)
TEST(NonFinite, HugeStatesAndAmplitudesAreReported) {
  struct Case {
    const char* what;
    int index;
    double value;
  };
  for (const Case c : {Case{"q1 = 2e9", 0, 2e9}, Case{"q2 = 1e308", 2, 1e308},
                       Case{"q2' = -1e308", 3, -1e308}}) {
    SCOPED_TRACE(c.what);
    fjm::Scenario sc = short_m1();
    sc.plant.initial_state[std::size_t(c.index)] = c.value;
    fjm::Simulator sim(sc);
    const fjm::IterationFigures f = sim.run_iteration(0);
    ASSERT_TRUE(f.invalid());
    EXPECT_EQ(f.nonfinite_tick, 0);
    EXPECT_EQ(std::string(f.nonfinite_what), "control u NaN");
    EXPECT_EQ(f.J, 0);  // eps1 = 0 at tick 0; the iteration ended there
    const std::string m = fjm::nonfinite_message(f);
    EXPECT_EQ(m.rfind("iteration 0: non-finite numbers from tick ", 0), 0u) << m;
    EXPECT_NE(m.find(": the run is invalid"), std::string::npos) << m;
    std::printf("%s: %s\n", c.what, m.c_str());
  }
}

// NaN learning from the previous iteration (the estimates start from it): "theta_hat NaN".
TEST(NonFinite, NaNEstimatesAreNamed) {
  const fjm::Scenario sc = short_m1();
  fjm::Simulator sim(sc);
  sim.run_iteration(0);
  fjm::LearningTrajectory prev = *sim.previous();
  for (double& v : prev.theta) v = std::numeric_limits<double>::quiet_NaN();
  sim.set_previous(prev);
  const fjm::IterationFigures f = sim.run_iteration(1);
  ASSERT_TRUE(f.invalid());
  EXPECT_EQ(std::string(f.nonfinite_what), "theta_hat NaN");
  EXPECT_EQ(fjm::nonfinite_message(f).substr(0, 12), "iteration 1:");
  // The held estimates of the ending tick fill the rest of the samples (nothing stale).
  const fjm::LearningTrajectory& lt = *sim.previous();
  EXPECT_TRUE(std::isnan(lt.theta_at(sc.timing.ticks())[0]));
}

// A NaN delta_hat alone (M3 learns only delta): "delta_hat NaN".
TEST(NonFinite, NaNDeltaIsNamed) {
  const fjm::Scenario sc = [] {
    fjm::Scenario s = golden("paper_m3");
    s.timing.T = 0.2;
    s.timing.Ts = 0.1;
    return s;
  }();
  fjm::Simulator sim(sc);
  sim.run_iteration(0);
  fjm::LearningTrajectory prev = *sim.previous();
  for (double& v : prev.delta) v = std::numeric_limits<double>::quiet_NaN();
  sim.set_previous(prev);
  const fjm::IterationFigures f = sim.run_iteration(1);
  ASSERT_TRUE(f.invalid());
  EXPECT_EQ(std::string(f.nonfinite_what), "delta_hat NaN");
}

}  // namespace

namespace {

// Learning gains of 1.7e308 (finite, valid for the loader) within every plausible state: the
// estimates overflow to inf after a few ticks, the control is not finite.
TEST(NonFinite, HugeLearningGainsOverflowTheEstimates) {
  fjm::Scenario sc = short_m1();
  sc.controller.eta = 1.7e308;
  sc.controller.beta = 1.7e308;
  fjm::Simulator sim(sc);
  const fjm::IterationFigures f = sim.run_iteration(0);
  ASSERT_TRUE(f.invalid());
  EXPECT_GT(f.nonfinite_tick, 0);
  std::printf("%s\n", fjm::nonfinite_message(f).c_str());
  const std::string what = f.nonfinite_what;
  EXPECT_TRUE(what.rfind("theta_hat", 0) == 0 || what.rfind("delta_hat", 0) == 0) << what;
}

}  // namespace

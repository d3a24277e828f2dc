// Learning modes (controller.learning_mode, fjm/core/learning_mode.hpp): the schedule's rule on
// given J sequences, freeze as playback (the estimates at every tick are the previous
// iteration's, and what is committed is what was applied), learn_until in the Simulator, the
// scenario keys (default not dumped, hash unchanged; bad values refused) and the report's field.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "fjm/core/learning_mode.hpp"
#include "fjm/core/report.hpp"
#include "fjm/core/simulator.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "scenario_text.hpp"

namespace {

// A short task whose reference does not vary between iterations (T = 1 s).
const char* kShort = R"(
plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,
        initial_state: [0.5, -0.02, 1.45, -0.05]}
reference:
  terms:
    - {amplitude: 0.5, frequency: 1.0}
    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
timing: {T: 1.0, dt: 0.0002, Ts: 0.9, iterations: 3}
controller:
  method: M1
  c1: 2.0
  lambda: [1.0, 2.0, 2.0]
  iota: 12.0
  zeta: 0.9
  eta: 10.0
  alpha: 0.9
  beta: 2.0
  kc: 0.07
)";

fjm::ControllerParams until(double x, int m, double resume) {
  fjm::ControllerParams p;
  p.learning_mode = fjm::LearningMode::LearnUntil;
  p.learn_until_improvement = x;
  p.learn_until_iterations = m;
  p.learn_until_resume = resume;
  return p;
}

// Which iterations learn for the given (J, aborted) sequence.
std::string pattern(fjm::LearningSchedule s, const std::vector<std::pair<double, bool>>& run) {
  std::string out;
  int k = 0;
  for (const auto& [J, aborted] : run) {
    out += s.learns() ? 'L' : 'F';
    s.observe(k++, J, aborted);
  }
  return out;
}

// Bit-identical contents (an empty vector's data() may be null: memcmp is not called for it).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

TEST(LearningMode, DefaultIsTheContractLearnEveryIteration) {
  const fjm::ControllerParams d;
  EXPECT_EQ(d.learning_mode, fjm::LearningMode::Learn);
  fjm::LearningSchedule s(d);
  for (int k = 0; k < 5; ++k) {
    EXPECT_TRUE(s.learns());
    s.observe(k, 1.0, k == 2);  // J constant, an abort: learn regardless
  }
  fjm::ControllerParams f;
  f.learning_mode = fjm::LearningMode::Freeze;
  EXPECT_EQ(pattern(fjm::LearningSchedule(f), {{1, false}, {0.5, false}, {2, true}}), "FFF");
}

TEST(LearningMode, LearnUntilFreezesAfterMSmallImprovementsInARow) {
  // x = 10 %, m = 2: improvements 50 %, 5 % (1), 20 % (reset), 5 % (1), 2 % (2) -> frozen.
  const std::vector<std::pair<double, bool>> run = {
      {1.0, false}, {0.5, false}, {0.475, false}, {0.38, false}, {0.361, false},
      {0.3537, false}, {0.35, false}, {0.36, false}};
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(10, 2, 0)), run), "LLLLLLFF");
  // A rise (negative improvement) counts as a small improvement too.
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(10, 2, 0)), {{1, false}, {1.1, false}, {1.2, false}, {1, false}}),
            "LLLF");
  // m = 1: the first small improvement freezes.
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(1, 1, 0)), {{1, false}, {0.995, false}, {0.9, false}}),
            "LLF");
}

TEST(LearningMode, AnAbortResetsTheCountAndResumesAFrozenRun) {
  // An aborted iteration is not a converged one: the count restarts after it, and the next
  // iteration's improvement is measured against nothing.
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(10, 2, 0)),
                    {{1, false}, {1, false}, {0.07, true}, {1, false}, {1, false}, {1, false}, {1, false}}),
            "LLLLLLF");
  // Frozen, an abort: the next iteration learns (c = 0), and freezes again after m.
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(10, 1, 0)),
                    {{1, false}, {1, false}, {1, false}, {0.07, true}, {1, false}, {1, false}, {1, false}}),
            "LLFFLLF");
}

TEST(LearningMode, AnIterationObservedTwiceCountsOnce) {
  fjm::LearningSchedule s(until(10, 2, 0));
  s.observe(0, 1.0, false);
  s.observe(1, 1.0, false);  // c = 1
  s.observe(1, 1.0, false);  // the same iteration again (a repeated attempt): ignored
  EXPECT_EQ(s.small_improvements(), 1);
  EXPECT_TRUE(s.learns());
  s.observe(2, 1.0, false);
  EXPECT_FALSE(s.learns());
}

TEST(LearningMode, LearnUntilResumesWhenJRisesAboveTheThreshold) {
  // Frozen from k = 2; J_r = 0.5: k = 3 (J 0.6) makes k = 4 learn, measured against 0.6.
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(10, 1, 0.5)),
                    {{0.4, false}, {0.4, false}, {0.45, false}, {0.6, false}, {0.3, false},
                     {0.3, false}, {0.3, false}}),
            "LLFFLLF");
  // J_r = 0: a rise does not resume learning.
  EXPECT_EQ(pattern(fjm::LearningSchedule(until(10, 1, 0)), {{0.4, false}, {0.4, false}, {9, false}, {0.4, false}}),
            "LLFF");
}

TEST(LearningMode, FreezePlaysThePreviousIterationBackAndCommitsWhatItApplied) {
  for (const char* extra : {"", "  learning_form: direct\n  fuzzy_width: 0.3\n  theta_leakage_perp: 1.0\n",
                            "  model_adaptation: {filter_bandwidth: 300.0, reanchor_time: 0.034,"
                            " reanchor_threshold: 0.001}\n"}) {
    SCOPED_TRACE(extra);
    fjm::Scenario s = fjm::parse_scenario(std::string(kShort) + extra);
    const bool adapting = std::strstr(extra, "model_adaptation") != nullptr;
    if (adapting) s.plant.M = 2.04;  // a model error: the identification has something to find
    fjm::Simulator learn(s);
    std::vector<double> u0;
    const fjm::IterationFigures f0 =
        learn.run_iteration(0, [&](const fjm::TrackingSample& t) { u0.push_back(t.u); });
    const fjm::LearningTrajectory learned = learn.last_learning();
    ASSERT_EQ(learned.model.empty(), !adapting);

    fjm::Scenario fs = s;
    fs.controller.learning_mode = fjm::LearningMode::Freeze;
    fjm::Simulator frozen(fs);
    frozen.set_previous(learned);
    // Every tick's applied estimates are prev's: the control law's own output from them.
    std::vector<double> u;
    const fjm::IterationFigures f1 = frozen.run_iteration(1, [&](const fjm::TrackingSample& t) { u.push_back(t.u); });
    EXPECT_FALSE(frozen.controller().learns());
    EXPECT_STREQ(f1.learning, "freeze");
    ASSERT_LT(f1.abort_tick, 0);
    const fjm::LearningTrajectory& c1 = frozen.last_learning();
    EXPECT_TRUE(same_bits(c1.theta, learned.theta));
    EXPECT_TRUE(same_bits(c1.delta, learned.delta));
    EXPECT_TRUE(same_bits(c1.model, learned.model));  // the identification held
    EXPECT_EQ(c1.iteration, 1);
    EXPECT_EQ(f1.delta_T, learned.delta.back());
    // Playback: the same task with the estimates the learning iteration applied at each tick
    // repeats that iteration (with model adaptation the held model differs from the one the
    // learning iteration identified on the way).
    if (!adapting) {
      EXPECT_TRUE(same_bits(u, u0));
      EXPECT_EQ(f1.J, f0.J);
    }
    // A second frozen iteration on the same task repeats the first bit for bit.
    std::vector<double> u2;
    const fjm::IterationFigures f2 = frozen.run_iteration(2, [&](const fjm::TrackingSample& t) { u2.push_back(t.u); });
    EXPECT_TRUE(same_bits(u, u2));
    EXPECT_EQ(f2.J, f1.J);
    EXPECT_TRUE(same_bits(frozen.last_learning().theta, learned.theta));
    // Learning from the same prev gives other estimates (the freeze did something).
    fjm::Simulator again(s);
    again.set_previous(learned);
    again.run_iteration(1);
    EXPECT_FALSE(same_bits(again.last_learning().theta, learned.theta));
  }
}

TEST(LearningMode, FreezeWithoutPreviousAppliesZeroEstimates) {
  fjm::Scenario s = fjm::parse_scenario(std::string(kShort) + "  learning_mode: freeze\n");
  fjm::Simulator sim(s);
  const fjm::IterationFigures f = sim.run_iteration(0);
  EXPECT_EQ(f.delta_T, 0.0);
  for (double t : f.theta_T) EXPECT_EQ(t, 0.0);
  for (double t : sim.last_learning().theta) ASSERT_EQ(t, 0.0);
  for (double d : sim.last_learning().delta) ASSERT_EQ(d, 0.0);
}

TEST(LearningMode, AFrozenAbortCommitsThePreviousTrajectories) {
  fjm::Scenario s = fjm::parse_scenario(kShort);
  fjm::Simulator learn(s);
  learn.run_iteration(0);
  const fjm::LearningTrajectory learned = learn.last_learning();
  fjm::Scenario tight = s;
  tight.controller.kc = 0.0005;  // iteration 1 aborts
  tight.controller.learning_mode = fjm::LearningMode::Freeze;
  fjm::Simulator sim(tight);
  sim.set_previous(learned);
  const fjm::IterationFigures f = sim.run_iteration(1);
  ASSERT_GE(f.abort_tick, 0);
  EXPECT_TRUE(same_bits(sim.last_learning().theta, learned.theta));
  EXPECT_TRUE(same_bits(sim.last_learning().delta, learned.delta));
  EXPECT_EQ(f.delta_T, learned.delta.back());
}

TEST(LearningMode, LearnModeIsBitIdenticalToTheScenarioWithoutTheKey) {
  const fjm::Scenario plain = fjm::parse_scenario(kShort);
  const fjm::Scenario named = fjm::parse_scenario(std::string(kShort) +
      "  learning_mode: learn\n  learn_until_improvement: 1.0\n  learn_until_iterations: 3\n"
      "  learn_until_resume: 0.0\n");
  EXPECT_EQ(fjm::scenario_to_yaml(named), fjm::scenario_to_yaml(plain));
  EXPECT_EQ(fjm::scenario_hash(named), fjm::scenario_hash(plain));
  fjm::Simulator a(plain), b(named);
  for (int k = 0; k < 2; ++k) {
    const fjm::IterationFigures fa = a.run_iteration(k), fb = b.run_iteration(k);
    EXPECT_EQ(fa.learning, nullptr);
    EXPECT_EQ(fjm::figures_to_json(fa), fjm::figures_to_json(fb));
    EXPECT_EQ(fjm::figures_to_json(fa).find("learning"), std::string::npos);
    EXPECT_EQ(fjm::checksum(a.last_learning()), fjm::checksum(b.last_learning()));
  }
}

TEST(LearningMode, KeysAreDumpedWhenSetAndRefusedWhenBad) {
  const fjm::Scenario s = fjm::parse_scenario(std::string(kShort) +
      "  learning_mode: learn_until\n  learn_until_improvement: 2.5\n  learn_until_iterations: 4\n"
      "  learn_until_resume: 0.01\n");
  const std::string text = fjm::scenario_to_yaml(s);
  for (const char* line : {"  learning_mode: learn_until\n", "  learn_until_improvement: 2.5\n",
                           "  learn_until_iterations: 4.0\n", "  learn_until_resume: 0.01\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << text;
  const fjm::Scenario back = fjm::parse_scenario(text);
  EXPECT_EQ(back.controller.learning_mode, fjm::LearningMode::LearnUntil);
  EXPECT_EQ(back.controller.learn_until_iterations, 4.0);
  EXPECT_EQ(fjm::scenario_to_yaml(back), text);
  EXPECT_NE(fjm::scenario_hash(s), fjm::scenario_hash(fjm::parse_scenario(kShort)));
  auto refused = [](const std::string& extra) {
    return fjm::testing::parse_error(std::string(kShort) + extra);
  };
  EXPECT_EQ(refused("  learning_mode: replay\n").rfind("controller.learning_mode: ", 0), 0u);
  EXPECT_EQ(refused("  learn_until_iterations: 2.5\n"),
            "controller.learn_until_iterations: must be a whole number of iterations (got 2.5)");
  EXPECT_EQ(refused("  learn_until_iterations: 0\n"),
            "controller.learn_until_iterations: must be > 0 (got 0)");
  EXPECT_EQ(refused("  learn_until_improvement: -1\n"),
            "controller.learn_until_improvement: must be >= 0 (got -1)");
  EXPECT_EQ(refused("  learn_until_resume: .nan\n").rfind("controller.learn_until_resume: ", 0), 0u);
}

TEST(LearningMode, LearnUntilInTheSimulatorFreezesAndHoldsTheLearnedState) {
  // The exact plant on a fixed reference: J falls fast, then by less than 20 % per iteration.
  fjm::Scenario s = fjm::parse_scenario(std::string(kShort) +
      "  learning_mode: learn_until\n  learn_until_improvement: 20.0\n  learn_until_iterations: 2\n");
  fjm::Simulator sim(s);
  std::vector<fjm::IterationFigures> f;
  std::vector<std::uint64_t> sums;
  int first_frozen = -1;
  for (int k = 0; k < 12; ++k) {
    f.push_back(sim.run_iteration(k));
    sums.push_back(fjm::checksum(sim.last_learning()));
    ASSERT_NE(f.back().learning, nullptr);
    if (first_frozen < 0 && std::strcmp(f.back().learning, "freeze") == 0) first_frozen = k;
  }
  ASSERT_GT(first_frozen, 2) << "the rule must let the first iterations learn";
  // Replaying the run's own figures gives the same decisions.
  fjm::LearningSchedule replay(s.controller);
  for (int k = 0; k < 12; ++k) {
    EXPECT_EQ(replay.learns(), std::strcmp(f[k].learning, "learn") == 0) << k;
    replay.observe(k, f[k].J, f[k].abort_tick >= 0);
  }
  // From the first frozen iteration on, the learned state is that of the last learning one and
  // J repeats (same task, same estimates).
  for (int k = first_frozen; k < 12; ++k) {
    EXPECT_STREQ(f[k].learning, "freeze") << k;
    EXPECT_EQ(sums[k], sums[first_frozen - 1]) << k;
    EXPECT_EQ(f[k].J, f[first_frozen].J) << k;
  }
  // Playback of the last learning iteration on the same task: its J again.
  EXPECT_EQ(f[first_frozen].J, f[first_frozen - 1].J);
  // The JSON line and the table row say which mode ran.
  EXPECT_NE(fjm::figures_to_json(f[0]).find(", \"learning\": \"learn\"}"), std::string::npos);
  EXPECT_NE(fjm::figures_to_json(f[first_frozen]).find(", \"learning\": \"freeze\"}"), std::string::npos);
  EXPECT_EQ(fjm::table_row(f[first_frozen]).size(), fjm::table_header(false, true).size());
  EXPECT_NE(fjm::table_row(f[first_frozen]).find("freeze"), std::string::npos);
}

}  // namespace

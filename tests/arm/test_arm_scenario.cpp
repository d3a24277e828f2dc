// Arm scenario files (fjm/scenario_io/scenario_io.hpp): the shipped files are the test arms, the
// canonical dump reads back to itself, and bad files are refused with one line naming the key.
#include <gtest/gtest.h>

#include <string>

#include "arm_cases.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

namespace {

std::string scenario(const char* name) { return std::string(FJM_SCENARIO_DIR) + "/" + name; }

TEST(ArmScenarioFile, ShippedFilesAreTheTestArms) {
  for (int n : {2, 3}) {
    const std::string file = scenario(n == 2 ? "arm2_m1.yaml" : "arm3_m1.yaml");
    fjm::ArmScenario want = fjm::testing::arm_scenario(n, 10);
    want.name = n == 2 ? "arm2-m1" : "arm3-m1";
    const fjm::ArmScenario got = fjm::load_arm_scenario_file(file);
    EXPECT_EQ(fjm::arm_scenario_to_yaml(got), fjm::arm_scenario_to_yaml(want)) << file;
    EXPECT_EQ(fjm::arm_scenario_hash(got), fjm::arm_scenario_hash(want));
  }
}

TEST(ArmScenarioFile, DumpReadsBackToItself) {
  const fjm::ArmScenario s = fjm::load_arm_scenario_file(scenario("arm3_m1.yaml"));
  const std::string y = fjm::arm_scenario_to_yaml(s);
  ASSERT_TRUE(fjm::is_arm_scenario(y));
  EXPECT_EQ(fjm::arm_scenario_to_yaml(fjm::parse_arm_scenario(y)), y);
  fjm::ArmScenario renamed = s;
  renamed.name = "other";
  EXPECT_EQ(fjm::arm_scenario_hash(renamed), fjm::arm_scenario_hash(s));
  renamed.kc[2] = 0.08;
  EXPECT_NE(fjm::arm_scenario_hash(renamed), fjm::arm_scenario_hash(s));
}

TEST(ArmScenarioFile, SingleJointFilesAreNotArms) {
  EXPECT_FALSE(fjm::is_arm_scenario("plant: {M: 2}\n"));
  EXPECT_FALSE(fjm::is_arm_scenario("{{{"));
  EXPECT_TRUE(fjm::is_arm_scenario("plant: {links: []}\n"));
}

// The direct learning form on the 2-link arm: J_i(5) <= 1e-5 on the growing reference.
TEST(ArmScenarioFile, DirectFormReachesTenMicroradians) {
  const fjm::ArmScenario s = fjm::load_arm_scenario_file(scenario("arm2_m1_direct.yaml"));
  EXPECT_EQ(s.controller.learning_form, fjm::LearningForm::Direct);
  fjm::ArmSimulator sim(s);
  fjm::ArmFigures f;
  for (int k = 0; k <= 5; ++k) {
    f = sim.run_iteration(k);
    EXPECT_EQ(f.abort_tick, -1) << "k " << k;
  }
  for (int j = 0; j < 2; ++j) EXPECT_LE(f.joints[std::size_t(j)].J, 1e-5) << "joint " << j;
}

std::string refused(const std::string& from, const std::string& to) {
  std::string y = fjm::arm_scenario_to_yaml(fjm::load_arm_scenario_file(scenario("arm2_m1.yaml")));
  const std::size_t at = y.find(from);
  if (at == std::string::npos) return "pattern not found: " + from;
  y.replace(at, from.size(), to);
  try {
    fjm::parse_arm_scenario(y);
  } catch (const fjm::ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ArmScenarioFile, BadFilesNameTheKey) {
  EXPECT_EQ(refused("kc: [0.070000000000000007, 0.070000000000000007]", "kc: [0.07]"),
            "controller.kc: expected a sequence of 2 numbers (one per link), got a sequence of 1");
  EXPECT_EQ(refused("q: [0.5, 0.29999999999999999]", "q: [0.5]"),
            "plant.initial_state.q: expected a sequence of 2 numbers (one per link), got a sequence of 1");
  EXPECT_EQ(refused("{m: 1.0, l: 0.8", "{m: 0.0, l: 0.8"),
            "plant.links[1].m: must be > 0 (got 0)");
  EXPECT_EQ(refused("{m: 1.0, l: 0.8", "{mass: 1.0, l: 0.8"),
            "plant.links[1].mass: unknown key");
  EXPECT_EQ(refused("u_max: 5.0}", "u_max: -5.0}"), "plant.links[1].u_min: must be < u_max (got -4 and -5)");
  EXPECT_EQ(refused("channel_gain: 30", "channel_gain: -1"), "controller.channel_gain: must be > 0 (got -1)");
}

}  // namespace

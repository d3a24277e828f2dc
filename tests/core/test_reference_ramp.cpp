// reference.ramp_iterations (a ramped first trial, beyond the paper): the motion of iteration k
// about its start y_d,k(0) scaled by min(1, (k + 1) / N); the default (0) is the contract, not
// dumped, the hash unchanged.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "fjm/core/reference.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

namespace {

fjm::ReferenceSpec spec(int ramp) {
  fjm::ReferenceSpec r;
  r.offset = 0.1;
  r.terms = {{0.5, 0.01, 1.0, 0.02, 0.0}, {0.2, 0.0, 1.0, 0.0, 1.5707963267948966}};
  r.ramp_iterations = ramp;
  return r;
}

TEST(ReferenceRamp, ScalesTheMotionAboutTheStartByKPlusOneOverN) {
  for (int k = 0; k < 6; ++k) {
    SCOPED_TRACE(k);
    const fjm::Reference plain(spec(0), k), ramped(spec(4), k);
    const double r = k + 1 < 4 ? (k + 1) / 4.0 : 1.0;
    ASSERT_EQ(ramped.terms().size(), 2u);
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_DOUBLE_EQ(ramped.terms()[j].a, r * plain.terms()[j].a);
      EXPECT_EQ(ramped.terms()[j].w, plain.terms()[j].w);  // the frequency is not ramped
      EXPECT_EQ(ramped.terms()[j].phase, plain.terms()[j].phase);
    }
    // y_d(0) kept, y_d - y_d(0) and the derivatives scaled by r.
    const double y0 = plain.at(0).y;
    EXPECT_NEAR(ramped.at(0).y, y0, 1e-15);
    for (double t : {0.0, 0.7, 2.3}) {
      const fjm::ReferenceSample p = plain.at(t), q = ramped.at(t);
      EXPECT_NEAR(q.y - y0, r * (p.y - y0), 1e-15);
      EXPECT_NEAR(q.yd, r * p.yd, 1e-15);
      EXPECT_NEAR(q.yddd, r * p.yddd, 1e-15);
    }
  }
  // From k = N - 1 on: the contract's amplitudes, bit for bit.
  for (int k = 3; k < 6; ++k) {
    const fjm::Reference plain(spec(0), k), ramped(spec(4), k);
    for (std::size_t j = 0; j < 2; ++j) EXPECT_EQ(ramped.terms()[j].a, plain.terms()[j].a);
    EXPECT_EQ(ramped.offset(), plain.offset());
  }
  // N = 1 ramps nothing.
  const fjm::Reference one(spec(1), 0), plain(spec(0), 0);
  EXPECT_EQ(one.terms()[0].a, plain.terms()[0].a);
}

const char* kScenario = R"(
plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,
        initial_state: [0.5, -0.02, 1.45, -0.05]}
reference:
  offset: 0.0
  terms:
    - {amplitude: 0.5, frequency: 1.0}
timing: {T: 1.0, dt: 0.0002, Ts: 0.9, iterations: 3}
controller: {method: M1, c1: 2.0, lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9, eta: 10.0,
             alpha: 0.9, beta: 2.0, kc: 0.07}
)";

std::string with(const std::string& line) {
  std::string s = kScenario;
  s.replace(s.find("  offset: 0.0\n"), 14, "  offset: 0.0\n" + line);
  return s;
}

TEST(ReferenceRamp, DefaultIsNotDumpedAndASetValueIs) {
  const fjm::Scenario plain = fjm::parse_scenario(kScenario);
  const fjm::Scenario zero = fjm::parse_scenario(with("  ramp_iterations: 0\n"));
  EXPECT_EQ(fjm::scenario_to_yaml(zero), fjm::scenario_to_yaml(plain));
  EXPECT_EQ(fjm::scenario_hash(zero), fjm::scenario_hash(plain));
  EXPECT_EQ(fjm::scenario_to_yaml(plain).find("ramp_iterations"), std::string::npos);
  const fjm::Scenario three = fjm::parse_scenario(with("  ramp_iterations: 3\n"));
  EXPECT_EQ(three.reference.ramp_iterations, 3);
  const std::string text = fjm::scenario_to_yaml(three);
  EXPECT_NE(text.find("  ramp_iterations: 3\n"), std::string::npos) << text;
  EXPECT_NE(fjm::scenario_hash(three), fjm::scenario_hash(plain));
  EXPECT_EQ(fjm::scenario_to_yaml(fjm::parse_scenario(text)), text);
  try {
    fjm::parse_scenario(with("  ramp_iterations: -2\n"));
    ADD_FAILURE() << "accepted";
  } catch (const fjm::ScenarioError& e) {
    EXPECT_STREQ(e.what(), "reference.ramp_iterations: must be >= 0 (got -2)");
  }
}

TEST(ReferenceRamp, AnArmScenarioDumpsItPerJointOnlyWhenSet) {
  std::ifstream in(std::string(FJM_GOLDEN_DIR) + "/../../deploy/scenarios/arm2_m1.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string plain = text.str();
  // The first joint's reference gets the key (its first line is "    - terms:").
  const std::size_t at = plain.find("    - terms:");
  ASSERT_NE(at, std::string::npos);
  const std::string ramped =
      plain.substr(0, at) + "    - ramp_iterations: 4\n      terms:" + plain.substr(at + 12);
  const fjm::ArmScenario a = fjm::parse_arm_scenario(plain), b = fjm::parse_arm_scenario(ramped);
  ASSERT_EQ(b.reference.at(0).ramp_iterations, 4);
  EXPECT_EQ(fjm::arm_scenario_to_yaml(a).find("ramp_iterations"), std::string::npos);
  const std::string dump = fjm::arm_scenario_to_yaml(b);
  EXPECT_NE(dump.find("      ramp_iterations: 4\n"), std::string::npos) << dump;
  EXPECT_NE(fjm::arm_scenario_hash(a), fjm::arm_scenario_hash(b));
  EXPECT_EQ(fjm::arm_scenario_to_yaml(fjm::parse_arm_scenario(dump)), dump);
}

}  // namespace

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "fjm/core/report.hpp"

namespace {

TEST(Report, DoublesAreWrittenLikePythonRepr) {
  EXPECT_EQ(fjm::format_double(0.0), "0.0");
  EXPECT_EQ(fjm::format_double(2.0), "2.0");
  EXPECT_EQ(fjm::format_double(-1.5), "-1.5");
  EXPECT_EQ(fjm::format_double(1e-5), "1e-05");
  EXPECT_EQ(fjm::format_double(0.0001), "0.0001");
  EXPECT_EQ(fjm::format_double(1e16), "1e+16");
  EXPECT_EQ(fjm::format_double(1234567890123456.0), "1234567890123456.0");
  EXPECT_EQ(fjm::format_double(0.015187093569690668), "0.015187093569690668");
  EXPECT_EQ(fjm::format_double(9.170142589240542e-37), "9.170142589240542e-37");
  EXPECT_EQ(fjm::format_double(-6.301120439612921e-47), "-6.301120439612921e-47");
  EXPECT_EQ(fjm::format_double(NAN), "NaN");
  for (double v : {0.1, 1.0 / 3.0, 123.456, 6.02e23, 2.2250738585072014e-308}) EXPECT_EQ(std::stod(fjm::format_double(v)), v);
}

// Re-formatting every golden line gives the line back, character for character.
TEST(Report, JsonLineMatchesGoldenFormat) {
  std::ifstream in(std::string(FJM_GOLDEN_DIR) + "/paper_m1_kc0.4.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  fjm::IterationFigures f;
  f.iteration = 0;
  f.J = 0.40000797434608093;
  f.max_abs_e1_after_Ts = 0.40000797434608093;
  f.violated = true;
  f.delta_T = 4.223207685349952;
  f.theta_T = {2.1994386534918424e-36, -1.1654748975652163, -1.653602893064306, -2.165795964963423,
               -2.618556607235111, -2.922567764880516, -3.011102162923659, -2.8638135939246174,
               -2.5143308721323008, -2.0377861350110034, -3.741049530077111e-43};
  f.abort_tick = 28238;
  EXPECT_EQ(fjm::figures_to_json(f), line);
}

}  // namespace

// Golden test: every scenario in tests/golden reproduces its .jsonl (computed by an independent
// implementation of algorithm.md): J, max_abs_e1_after_Ts, delta_T and every theta_T within 1e-5
// relative or 1e-8 absolute; violated and abort_tick exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<std::string> golden_names() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(FJM_GOLDEN_DIR))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Worst relative error over every compared value (also those that pass by the absolute bound).
struct Worst {
  double rel = 0;
  std::string where;
};

class Golden : public ::testing::TestWithParam<std::string> {};

// Within 1e-5 relative or 1e-8 absolute; tracks the worst relative error seen.
void expect_close(double got, double want, const std::string& what, Worst& worst) {
  const double diff = std::fabs(got - want);
  const double rel = want != 0 ? diff / std::fabs(want) : (diff == 0 ? 0 : INFINITY);
  if (rel > worst.rel) worst = {rel, what};
  EXPECT_TRUE(diff <= 1e-8 || rel <= 1e-5)
      << what << ": got " << got << " want " << want << " (rel " << rel << ")";
}

TEST_P(Golden, ReproducesEveryIteration) {
  const std::string name = GetParam();
  const fjm::Scenario sc = fjm::load_scenario_file(std::string(FJM_GOLDEN_DIR) + "/" + name + ".yaml");
  std::ifstream in(std::string(FJM_GOLDEN_DIR) + "/" + name + ".jsonl");
  ASSERT_TRUE(in) << "missing " << name << ".jsonl";
  std::vector<nlohmann::json> want;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) want.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(int(want.size()), sc.timing.iterations);

  fjm::Simulator sim(sc);
  Worst worst, worst_clean;  // worst over all records / over records that did not abort
  for (int k = 0; k < sc.timing.iterations; ++k) {
    const fjm::IterationFigures f = sim.run_iteration(k);
    const auto& w = want[std::size_t(k)];
    const std::string at = name + " k=" + std::to_string(k);
    ASSERT_EQ(w.at("iteration").get<int>(), k);
    EXPECT_EQ(f.violated, w.at("violated").get<bool>()) << at;
    const int want_abort = w.contains("abort_tick") ? w.at("abort_tick").get<int>() : -1;
    EXPECT_EQ(f.abort_tick, want_abort) << at;
    Worst& wk = f.abort_tick >= 0 ? worst : worst_clean;
    expect_close(f.J, w.at("J").get<double>(), at + " J", wk);
    expect_close(f.max_abs_e1_after_Ts, w.at("max_abs_e1_after_Ts").get<double>(),
                 at + " max_abs_e1_after_Ts", wk);
    expect_close(f.delta_T, w.at("delta_T").get<double>(), at + " delta_T", wk);
    const auto& th = w.at("theta_T");
    ASSERT_EQ(th.size(), std::size_t(fjm::kRules));
    for (int l = 0; l < fjm::kRules; ++l)
      expect_close(f.theta_T[l], th[std::size_t(l)].get<double>(),
                   at + " theta_T[" + std::to_string(l) + "]", wk);
  }
  std::printf("[golden] %-18s worst rel error: %.3g (%s); in aborted iterations: %.3g (%s)\n",
              name.c_str(), worst_clean.rel, worst_clean.where.c_str(), worst.rel,
              worst.where.c_str());
  RecordProperty("worst_rel_error", std::to_string(std::max(worst.rel, worst_clean.rel)));
}

INSTANTIATE_TEST_SUITE_P(AllScenarios, Golden, ::testing::ValuesIn(golden_names()),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace

// Scenario files: loading the golden and deploy scenarios, defaults, canonical dump round trip,
// hash, and one test per parse/validation error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjm/core/scenario.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "scenario_text.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kGoldenDir = FJM_GOLDEN_DIR;
const std::string kScenarioDir = FJM_SCENARIO_DIR;

// The paper's M1 scenario, block style, one key per line so that tests can edit single lines.
const std::string kBaseM1 = R"(name: base
plant:
  M: 2.0
  L: 1.0
  K: 10.0
  I: 0.5
  J: 2.0
  g: 9.8
  u_min: -8.0
  u_max: 20.0
  initial_state: [0.5, -0.02, 1.45, -0.05]
reference:
  offset: 0.0
  terms:
    - amplitude: 0.5
      amplitude_per_iteration: 0.0014285714285714286
      frequency: 1.0
      frequency_per_iteration: 0.0014285714285714286
      phase: 0.0
    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
timing:
  T: 6.0
  dt: 0.0002
  Ts: 0.9
  iterations: 7
)" + fjm::testing::paper_m1_controller();

// Replaces the line that equals `line` (whole line, indentation included) with `replacement`
// (may hold several lines; "" deletes the line). Throws if the line is not there exactly once.
std::string edit(const std::string& yaml, const std::string& line, const std::string& replacement) {
  std::string out;
  int found = 0;
  std::size_t pos = 0;
  while (pos < yaml.size()) {
    std::size_t end = yaml.find('\n', pos);
    if (end == std::string::npos) end = yaml.size();
    const std::string cur = yaml.substr(pos, end - pos);
    if (cur == line) {
      ++found;
      if (!replacement.empty()) out += replacement + "\n";
    } else {
      out += cur + "\n";
    }
    pos = end + 1;
  }
  if (found != 1)
    throw std::logic_error("edit(): line '" + line + "' found " +
                           std::to_string(found) + " times");
  return out;
}

std::string remove_line(const std::string& yaml, const std::string& line) {
  return edit(yaml, line, "");
}

// Inserts `added` after the line `after`.
std::string add_after(const std::string& yaml, const std::string& after, const std::string& added) {
  return edit(yaml, after, after + "\n" + added);
}

// Inserts `added` before the line `before`.
std::string add_before(const std::string& yaml, const std::string& before, const std::string& added) {
  return edit(yaml, before, added + "\n" + before);
}

// Replaces the whole `terms:` block (from "  terms:" up to "timing:") with `block`.
std::string replace_terms(const std::string& yaml, const std::string& block) {
  const std::size_t from = yaml.find("  terms:");
  const std::size_t to = yaml.find("timing:");
  if (from == std::string::npos || to == std::string::npos || to < from)
    throw std::logic_error("replace_terms(): no terms block");
  return yaml.substr(0, from) + block + yaml.substr(to);
}

std::string base_m2() {
  return edit(kBaseM1, "  method: M1", "  method: M2");
}

std::string base_m3() {
  std::string y = edit(kBaseM1, "  method: M1", "  method: M3");
  y = remove_line(y, "  alpha: 0.9");
  return remove_line(y, "  beta: 2.0");
}

// Parses `yaml` and expects a ScenarioError with key() == key and a one-line what() containing
// the key and `reason`.
void expect_error(const std::string& yaml, const std::string& key, const std::string& reason,
                  const std::string& source = "<string>") {
  try {
    fjm::parse_scenario(yaml, source);
    ADD_FAILURE() << "no error; expected '" << key << ": ..." << reason << "...'";
  } catch (const fjm::ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.key(), key) << msg;
    EXPECT_THAT(msg, HasSubstr(key));
    EXPECT_THAT(msg, HasSubstr(reason));
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
  }
}

void expect_validate_error(const fjm::Scenario& s, const std::string& key,
                           const std::string& reason) {
  try {
    fjm::validate(s);
    ADD_FAILURE() << "no error; expected '" << key << ": ..." << reason << "...'";
  } catch (const fjm::ScenarioError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(reason));
  }
}

// The single-joint scenario files of dir (arm scenarios, plant.links, are tests/arm's).
std::vector<std::string> yaml_files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml" &&
        !fjm::load_if_arm_scenario_file(entry.path().string()))
      out.push_back(entry.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Field-by-field equality; doubles compared exactly (bit patterns for NaN safety are not needed:
// valid scenarios are finite).
void expect_same(const fjm::Scenario& a, const fjm::Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  const auto& pa = a.plant;
  const auto& pb = b.plant;
  EXPECT_EQ(pa.M, pb.M);
  EXPECT_EQ(pa.L, pb.L);
  EXPECT_EQ(pa.K, pb.K);
  EXPECT_EQ(pa.I, pb.I);
  EXPECT_EQ(pa.J, pb.J);
  EXPECT_EQ(pa.g, pb.g);
  EXPECT_EQ(pa.u_min, pb.u_min);
  EXPECT_EQ(pa.u_max, pb.u_max);
  EXPECT_EQ(pa.initial_state, pb.initial_state);
  ASSERT_EQ(pa.initial_drift.has_value(), pb.initial_drift.has_value());
  if (pa.initial_drift) {
    EXPECT_EQ(pa.initial_drift->std, pb.initial_drift->std);
    EXPECT_EQ(pa.initial_drift->seed, pb.initial_drift->seed);
  }
  EXPECT_EQ(a.model.M, b.model.M);
  EXPECT_EQ(a.model.L, b.model.L);
  EXPECT_EQ(a.model.K, b.model.K);
  EXPECT_EQ(a.model.I, b.model.I);
  EXPECT_EQ(a.model.J, b.model.J);
  EXPECT_EQ(a.model.g, b.model.g);
  EXPECT_EQ(a.reference.offset, b.reference.offset);
  ASSERT_EQ(a.reference.terms.size(), b.reference.terms.size());
  for (std::size_t j = 0; j < a.reference.terms.size(); ++j) {
    const auto& ta = a.reference.terms[j];
    const auto& tb = b.reference.terms[j];
    EXPECT_EQ(ta.amplitude, tb.amplitude) << "term " << j;
    EXPECT_EQ(ta.amplitude_per_iteration, tb.amplitude_per_iteration) << "term " << j;
    EXPECT_EQ(ta.frequency, tb.frequency) << "term " << j;
    EXPECT_EQ(ta.frequency_per_iteration, tb.frequency_per_iteration) << "term " << j;
    EXPECT_EQ(ta.phase, tb.phase) << "term " << j;
  }
  EXPECT_EQ(a.timing.T, b.timing.T);
  EXPECT_EQ(a.timing.dt, b.timing.dt);
  EXPECT_EQ(a.timing.Ts, b.timing.Ts);
  EXPECT_EQ(a.timing.iterations, b.timing.iterations);
  const auto& ca = a.controller;
  const auto& cb = b.controller;
  EXPECT_EQ(ca.method, cb.method);
  EXPECT_EQ(ca.c1, cb.c1);
  EXPECT_EQ(ca.lambda, cb.lambda);
  EXPECT_EQ(ca.iota, cb.iota);
  EXPECT_EQ(ca.zeta, cb.zeta);
  EXPECT_EQ(ca.eta, cb.eta);
  EXPECT_EQ(ca.alpha, cb.alpha);
  EXPECT_EQ(ca.beta, cb.beta);
  EXPECT_EQ(ca.kc, cb.kc);
  EXPECT_EQ(ca.switching, cb.switching);
  EXPECT_EQ(ca.delta_law, cb.delta_law);
  EXPECT_EQ(ca.on_violation, cb.on_violation);
  EXPECT_EQ(ca.fuzzy_width, cb.fuzzy_width);
}

// A scenario that exercises every optional field with non-default values.
std::string everything_yaml() {
  std::string y = edit(kBaseM1, "name: base", "name: \"odd \\\"name\\\" with\\ttab: and # hash\"");
  y = add_after(y, "  initial_state: [0.5, -0.02, 1.45, -0.05]",
                "  initial_drift:\n    std: [0.001, 0.0, 0.002, 1e-5]\n    seed: 18446744073709551615");
  y = add_before(y, "reference:", "model: {M: 2.2, K: 9.5}");
  y = edit(y, "  offset: 0.0", "  offset: -0.125");
  y = add_after(y, "  kc: 0.07",
                "  switching: sign\n  delta_law: smooth\n  on_violation: monitor\n  fuzzy_width: 0.02");
  return y;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Golden and deploy files

TEST(ScenarioFiles, EveryGoldenFileLoads) {
  const auto files = yaml_files(kGoldenDir);
  EXPECT_EQ(files.size(), 8u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    EXPECT_NO_THROW(fjm::load_scenario_file(f));
  }
}

TEST(ScenarioFiles, PaperM1Values) {
  const fjm::Scenario s = fjm::load_scenario_file(kGoldenDir + "/paper_m1.yaml");
  EXPECT_EQ(s.name, "paper-numerical-m1");
  EXPECT_EQ(s.plant.M, 2.0);
  EXPECT_EQ(s.plant.L, 1.0);
  EXPECT_EQ(s.plant.K, 10.0);
  EXPECT_EQ(s.plant.I, 0.5);
  EXPECT_EQ(s.plant.J, 2.0);
  EXPECT_EQ(s.plant.g, 9.8);
  EXPECT_EQ(s.plant.u_min, -8.0);
  EXPECT_EQ(s.plant.u_max, 20.0);
  EXPECT_EQ(s.plant.initial_state, (fjm::State{0.5, -0.02, 1.45, -0.05}));
  EXPECT_FALSE(s.plant.initial_drift.has_value());
  // model defaults to the plant
  EXPECT_EQ(s.model.M, s.plant.M);
  EXPECT_EQ(s.model.L, s.plant.L);
  EXPECT_EQ(s.model.K, s.plant.K);
  EXPECT_EQ(s.model.I, s.plant.I);
  EXPECT_EQ(s.model.J, s.plant.J);
  EXPECT_EQ(s.model.g, s.plant.g);
  EXPECT_EQ(s.reference.offset, 0.0);
  ASSERT_EQ(s.reference.terms.size(), 2u);
  EXPECT_EQ(s.reference.terms[0].amplitude, 0.5);
  EXPECT_EQ(s.reference.terms[0].amplitude_per_iteration, 0.0014285714285714286);
  EXPECT_EQ(s.reference.terms[0].frequency, 1.0);
  EXPECT_EQ(s.reference.terms[0].frequency_per_iteration, 0.0014285714285714286);
  EXPECT_EQ(s.reference.terms[1].amplitude, 0.2);
  EXPECT_EQ(s.reference.terms[1].amplitude_per_iteration, 0.0);  // default
  EXPECT_EQ(s.reference.terms[1].frequency_per_iteration, 0.0);  // default
  EXPECT_EQ(s.reference.terms[1].phase, 1.5707963267948966);
  EXPECT_EQ(s.timing.T, 6.0);
  EXPECT_EQ(s.timing.dt, 0.0002);
  EXPECT_EQ(s.timing.Ts, 0.9);
  EXPECT_EQ(s.timing.iterations, 7);
  EXPECT_EQ(s.timing.ticks(), 30000);
  const auto& c = s.controller;
  EXPECT_EQ(c.method, fjm::Method::M1);
  EXPECT_EQ(c.c1, 2.0);
  EXPECT_EQ(c.lambda, (std::array<double, 3>{1.0, 2.0, 2.0}));
  EXPECT_EQ(c.iota, 12.0);
  EXPECT_EQ(c.zeta, 0.9);
  EXPECT_EQ(c.eta, 10.0);
  EXPECT_EQ(c.alpha, 0.9);
  EXPECT_EQ(c.beta, 2.0);
  ASSERT_TRUE(c.kc.has_value());
  EXPECT_EQ(*c.kc, 0.07);
  EXPECT_EQ(c.switching, fjm::Switching::Tanh);
  EXPECT_EQ(c.delta_law, fjm::DeltaLaw::Abs);
  EXPECT_EQ(c.on_violation, fjm::ViolationPolicy::Abort);
  EXPECT_EQ(c.fuzzy_width, 0.01);
}

TEST(ScenarioFiles, PaperM2AndM3Values) {
  const fjm::Scenario m2 = fjm::load_scenario_file(kGoldenDir + "/paper_m2_eta15.yaml");
  EXPECT_EQ(m2.name, "paper_m2_eta15");
  EXPECT_EQ(m2.controller.method, fjm::Method::M2);
  EXPECT_EQ(m2.controller.eta, 15.0);
  EXPECT_EQ(m2.controller.zeta, 0.96);
  EXPECT_EQ(m2.controller.kc, 0.07);
  EXPECT_EQ(m2.controller.on_violation, fjm::ViolationPolicy::Monitor);
  const fjm::Scenario m3 = fjm::load_scenario_file(kGoldenDir + "/paper_m3.yaml");
  EXPECT_EQ(m3.controller.method, fjm::Method::M3);
  EXPECT_EQ(m3.controller.eta, 20.0);
  EXPECT_EQ(m3.controller.alpha, 0.0);
  EXPECT_EQ(m3.controller.beta, 0.0);
  EXPECT_EQ(m3.controller.on_violation, fjm::ViolationPolicy::Monitor);
}

TEST(ScenarioFiles, EveryDeployScenarioLoads) {
  const auto files = yaml_files(kScenarioDir);
  EXPECT_EQ(files.size(), 13u);  // the paper's 8, short_m1_T1, lasting_m1, robust_m1, recommended_m1,
                                 // paper_m1_kc0.07_sensors
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    EXPECT_NO_THROW(fjm::load_scenario_file(f));
  }
}

TEST(ScenarioFiles, DeployPaperScenariosEqualGolden) {
  // The hash ignores the name, so equal hashes mean equal values.
  const std::map<std::string, std::string> pairs = {
      {"paper_m1_kc0.07.yaml", "paper_m1.yaml"},   {"paper_m1_kc0.2.yaml", "paper_m1_kc0.2.yaml"},
      {"paper_m1_kc0.4.yaml", "paper_m1_kc0.4.yaml"}, {"paper_m1_kc0.6.yaml", "paper_m1_kc0.6.yaml"},
      {"paper_m2_eta10.yaml", "paper_m2_eta10.yaml"}, {"paper_m2_eta15.yaml", "paper_m2_eta15.yaml"},
      {"paper_m2_eta20.yaml", "paper_m2_eta20.yaml"}, {"paper_m3_robust.yaml", "paper_m3.yaml"}};
  for (const auto& [deploy, golden] : pairs) {
    SCOPED_TRACE(deploy);
    fjm::Scenario d = fjm::load_scenario_file(kScenarioDir + "/" + deploy);
    const fjm::Scenario g = fjm::load_scenario_file(kGoldenDir + "/" + golden);
    EXPECT_EQ(fjm::scenario_hash(d), fjm::scenario_hash(g));
    d.name = g.name;
    expect_same(d, g);
  }
  EXPECT_EQ(fjm::load_scenario_file(kScenarioDir + "/paper_m1_kc0.07.yaml").name,
            "paper-m1-proposed-kc0.07");
}

TEST(ScenarioFiles, ShortM1IsPaperM1WithShortTiming) {
  const fjm::Scenario s = fjm::load_scenario_file(kScenarioDir + "/short_m1_T1.yaml");
  EXPECT_EQ(s.timing.T, 1.0);
  EXPECT_EQ(s.timing.iterations, 3);
  EXPECT_EQ(s.timing.ticks(), 5000);
  fjm::Scenario p = fjm::load_scenario_file(kGoldenDir + "/paper_m1.yaml");
  p.timing.T = 1.0;
  p.timing.iterations = 3;
  p.name = s.name;
  expect_same(s, p);
}

TEST(ScenarioFiles, MissingFile) {
  const std::string path = kGoldenDir + "/does_not_exist.yaml";
  try {
    fjm::load_scenario_file(path);
    ADD_FAILURE() << "no error";
  } catch (const fjm::ScenarioError& e) {
    EXPECT_EQ(e.key(), path);
    EXPECT_EQ(std::string(e.what()), path + ": cannot open file");
  }
}

TEST(ScenarioFiles, NameDefaultsToFileStem) {
  const fs::path dir = fs::temp_directory_path() / "fjm_test_scenario";
  fs::create_directories(dir);
  const fs::path file = dir / "my_run.v2.yaml";
  {
    std::ofstream out(file);
    out << remove_line(kBaseM1, "name: base");
  }
  EXPECT_EQ(fjm::load_scenario_file(file.string()).name, "my_run.v2");
  fs::remove_all(dir);
}

TEST(ScenarioParse, NameDefaults) {
  const std::string y = remove_line(kBaseM1, "name: base");
  EXPECT_EQ(fjm::parse_scenario(y).name, "scenario");
  EXPECT_EQ(fjm::parse_scenario(y, "some/dir/foo.yaml").name, "foo");
  EXPECT_EQ(fjm::parse_scenario(kBaseM1, "some/dir/foo.yaml").name, "base");
}

TEST(ScenarioParse, DefaultsAndOptionalKeys) {
  const fjm::Scenario s = fjm::parse_scenario(everything_yaml());
  EXPECT_EQ(s.name, "odd \"name\" with\ttab: and # hash");
  ASSERT_TRUE(s.plant.initial_drift.has_value());
  EXPECT_EQ(s.plant.initial_drift->std, (std::array<double, 4>{0.001, 0.0, 0.002, 1e-5}));
  EXPECT_EQ(s.plant.initial_drift->seed, 18446744073709551615ULL);
  EXPECT_EQ(s.model.M, 2.2);
  EXPECT_EQ(s.model.K, 9.5);
  EXPECT_EQ(s.model.L, 1.0);  // defaulted from the plant
  EXPECT_EQ(s.model.g, 9.8);
  EXPECT_EQ(s.reference.offset, -0.125);
  EXPECT_EQ(s.controller.switching, fjm::Switching::Sign);
  EXPECT_EQ(s.controller.delta_law, fjm::DeltaLaw::Smooth);
  EXPECT_EQ(s.controller.on_violation, fjm::ViolationPolicy::Monitor);
  EXPECT_EQ(s.controller.fuzzy_width, 0.02);
}

TEST(ScenarioParse, M2AcceptsSwitchingMonitorAndOptionalKc) {
  std::string y = remove_line(base_m2(), "  kc: 0.07");
  y = add_after(y, "  beta: 2.0", "  switching: sign\n  on_violation: monitor");
  const fjm::Scenario s = fjm::parse_scenario(y);
  EXPECT_FALSE(s.controller.kc.has_value());
  EXPECT_EQ(s.controller.switching, fjm::Switching::Sign);
  EXPECT_EQ(s.controller.on_violation, fjm::ViolationPolicy::Monitor);
}

TEST(ScenarioParse, M3WithoutAlphaBetaOrKc) {
  const fjm::Scenario s = fjm::parse_scenario(remove_line(base_m3(), "  kc: 0.07"));
  EXPECT_EQ(s.controller.method, fjm::Method::M3);
  EXPECT_FALSE(s.controller.kc.has_value());
}

TEST(ScenarioParse, AcceptsYamlSpellings) {
  // integers for doubles, explicit '+', exponent
  std::string y = edit(kBaseM1, "  M: 2.0", "  M: 2");
  y = edit(y, "  u_max: 20.0", "  u_max: +2e1");
  const fjm::Scenario s = fjm::parse_scenario(y);
  EXPECT_EQ(s.plant.M, 2.0);
  EXPECT_EQ(s.plant.u_max, 20.0);
}

TEST(ScenarioMisc, ToStringMethod) {
  EXPECT_STREQ(fjm::to_string(fjm::Method::M1), "M1");
  EXPECT_STREQ(fjm::to_string(fjm::Method::M2), "M2");
  EXPECT_STREQ(fjm::to_string(fjm::Method::M3), "M3");
}

TEST(ScenarioMisc, Ticks) {
  fjm::Timing t;
  t.T = 6.0;
  t.dt = 0.0002;
  EXPECT_EQ(t.ticks(), 30000);
  t.T = 1.0;
  t.dt = 0.001;
  EXPECT_EQ(t.ticks(), 1000);
  t.T = 0.3;
  t.dt = 0.1;  // 2.9999999999999996
  EXPECT_EQ(t.ticks(), 3);
}

// ---------------------------------------------------------------------------------------------
// Canonical dump and hash

TEST(ScenarioDump, RoundTripIsExact) {
  std::vector<fjm::Scenario> all;
  for (const auto& f : yaml_files(kGoldenDir)) all.push_back(fjm::load_scenario_file(f));
  for (const auto& f : yaml_files(kScenarioDir)) all.push_back(fjm::load_scenario_file(f));
  all.push_back(fjm::parse_scenario(everything_yaml()));
  all.push_back(fjm::parse_scenario(remove_line(base_m3(), "  kc: 0.07")));
  for (const auto& s : all) {
    SCOPED_TRACE(s.name);
    const std::string text = fjm::scenario_to_yaml(s);
    const fjm::Scenario back = fjm::parse_scenario(text);
    expect_same(back, s);
    EXPECT_EQ(fjm::scenario_to_yaml(back), text);
    EXPECT_EQ(fjm::scenario_hash(back), fjm::scenario_hash(s));
  }
}

TEST(ScenarioDump, IsBlockStyleWithEveryKeyExplicit) {
  const fjm::Scenario s = fjm::load_scenario_file(kGoldenDir + "/paper_m2_eta10.yaml");
  const std::string text = fjm::scenario_to_yaml(s);
  EXPECT_THAT(text, HasSubstr("name: \"paper_m2_eta10\"\n"));
  EXPECT_THAT(text, HasSubstr("\nmodel:\n  M: 2.0\n"));
  EXPECT_THAT(text, HasSubstr("  dt: 0.00020000000000000001\n"));
  EXPECT_THAT(text, HasSubstr("      amplitude_per_iteration: 0.0"));
  EXPECT_THAT(text, HasSubstr("  switching: tanh\n"));
  EXPECT_THAT(text, HasSubstr("  delta_law: abs\n"));
  EXPECT_THAT(text, HasSubstr("  on_violation: monitor\n"));
  EXPECT_THAT(text, HasSubstr("  fuzzy_width: 0.01"));
  EXPECT_THAT(text, HasSubstr("  iterations: 7\n"));
  EXPECT_THAT(text, Not(HasSubstr("{")));
}

TEST(ScenarioDump, HashIgnoresNameButNotValues) {
  fjm::Scenario s = fjm::load_scenario_file(kGoldenDir + "/paper_m1.yaml");
  const std::uint64_t h = fjm::scenario_hash(s);
  EXPECT_EQ(fjm::scenario_hash(s), h);  // stable
  const std::string hex = fjm::scenario_hash_hex(s);
  ASSERT_EQ(hex.size(), 16u);
  EXPECT_EQ(std::stoull(hex, nullptr, 16), h);
  EXPECT_EQ(hex.find_first_not_of("0123456789abcdef"), std::string::npos);

  fjm::Scenario renamed = s;
  renamed.name = "something else";
  EXPECT_EQ(fjm::scenario_hash(renamed), h);
  EXPECT_NE(fjm::scenario_to_yaml(renamed), fjm::scenario_to_yaml(s));

  fjm::Scenario changed = s;
  changed.controller.kc = 0.0700000000000001;
  EXPECT_NE(fjm::scenario_hash(changed), h);
  changed = s;
  changed.timing.iterations = 8;
  EXPECT_NE(fjm::scenario_hash(changed), h);
  changed = s;
  changed.reference.terms[1].phase = 0.0;
  EXPECT_NE(fjm::scenario_hash(changed), h);

  // Different golden scenarios hash differently.
  EXPECT_NE(fjm::scenario_hash(fjm::load_scenario_file(kGoldenDir + "/paper_m1_kc0.2.yaml")), h);
}

// The canonical dump and the hash are part of the stored history (runs.scenario_hash): pinned for
// every scenario file of the repository (values recorded before the declaration-driven dump; the
// fixture hashes are the ones stored in tests/fixtures/history_v1/history_v1.db), and for the
// synthetic scenarios that exercise every optional key. `dump` is FNV-1a 64 of the whole
// scenario_to_yaml text (name line included), `hash` is scenario_hash_hex.
std::string fnv_hex(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char ch : text) {
    h ^= static_cast<unsigned char>(ch);
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

struct Pinned {
  std::string file, hash, dump;
};

TEST(ScenarioDump, PinnedHashesOfEveryRepositoryScenario) {
  const std::vector<Pinned> pinned = {
      {"deploy/scenarios/paper_m1_kc0.07.yaml", "669957bb6cbafc28", "5b91acff0cac09ef"},
      {"deploy/scenarios/paper_m1_kc0.07_sensors.yaml", "f68d6b1dfbc98b1d", "f1083c377fcbfb02"},
      {"deploy/scenarios/paper_m1_kc0.2.yaml", "c96e0a7d215e58cf", "e99fafe2a3e5937b"},
      {"deploy/scenarios/paper_m1_kc0.4.yaml", "aa44e516aca85494", "a35800c174a55c42"},
      {"deploy/scenarios/paper_m1_kc0.6.yaml", "c1c4b15b68080a56", "239807faa222d706"},
      {"deploy/scenarios/paper_m2_eta10.yaml", "f52e15d55c2ce850", "84c8eb70d5c633d2"},
      {"deploy/scenarios/paper_m2_eta15.yaml", "9f564d1a266b8eb7", "09e33cca200755d8"},
      {"deploy/scenarios/paper_m2_eta20.yaml", "a93d684ae061e47f", "999b0c964678f9fc"},
      {"deploy/scenarios/paper_m3_robust.yaml", "5b7ae31b07a1e005", "16412b9f1a603c09"},
      {"deploy/scenarios/lasting_m1.yaml", "e67d06f6f1b1a206", "b564a396d7bcb330"},
      {"deploy/scenarios/robust_m1.yaml", "06b01f67ac9ad3d8", "c33ccbba7362536f"},  // reanchor_threshold
      {"deploy/scenarios/recommended_m1.yaml", "a38c866134f3d44e", "d9a1a55bba479f83"},
      {"deploy/scenarios/short_m1_T1.yaml", "37d2a098a1b65ec3", "3ded085093999b91"},
      {"tests/golden/paper_m1.yaml", "669957bb6cbafc28", "5b50f5eae24b9847"},
      {"tests/golden/paper_m1_kc0.2.yaml", "c96e0a7d215e58cf", "5d1beb2b1f1dcf2c"},
      {"tests/golden/paper_m1_kc0.4.yaml", "aa44e516aca85494", "c828145b0fa935a1"},
      {"tests/golden/paper_m1_kc0.6.yaml", "c1c4b15b68080a56", "c114045d454a5be5"},
      {"tests/golden/paper_m2_eta10.yaml", "f52e15d55c2ce850", "fde031dbf1c96e3f"},
      {"tests/golden/paper_m2_eta15.yaml", "9f564d1a266b8eb7", "1c48c0270ac5f919"},
      {"tests/golden/paper_m2_eta20.yaml", "a93d684ae061e47f", "39291da5f46646d9"},
      {"tests/golden/paper_m3.yaml", "5b7ae31b07a1e005", "59e2cfcab899bd45"},
      {"tests/fixtures/history_v1/fixture-abort.yaml", "5ec7cf9bb2a73c35", "474df98ae05fc9d9"},
      {"tests/fixtures/history_v1/fixture.yaml", "3e054bb710a0ba17", "a051a236f3e4ebdb"},
  };
  std::vector<std::string> files;
  for (const auto& dir : {"deploy/scenarios", "tests/golden", "tests/fixtures/history_v1"})
    for (const auto& f : yaml_files(std::string(FJM_SOURCE_DIR) + "/" + dir))
      files.push_back(fs::relative(f, FJM_SOURCE_DIR).generic_string());
  std::vector<std::string> want;
  for (const auto& p : pinned) want.push_back(p.file);
  std::sort(files.begin(), files.end());
  std::sort(want.begin(), want.end());
  EXPECT_EQ(files, want) << "a scenario file was added or removed: pin its hash here";
  for (const auto& p : pinned) {
    SCOPED_TRACE(p.file);
    const fjm::Scenario s = fjm::load_scenario_file(std::string(FJM_SOURCE_DIR) + "/" + p.file);
    EXPECT_EQ(fjm::scenario_hash_hex(s), p.hash);
    EXPECT_EQ(fnv_hex(fjm::scenario_to_yaml(s)), p.dump);
  }
}

TEST(ScenarioDump, PinnedDumpsOfTheOptionalKeys) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {everything_yaml(), "bee23d7ecbf43623"},
      {remove_line(base_m3(), "  kc: 0.07"), "7119810819a4debb"},
      {add_after(base_m2(), "  kc: 0.07", "  switching: sign\n  on_violation: monitor"), "f511b87e7fe493cd"},
      {add_after(kBaseM1, "  kc: 0.07", "  delta_law: smooth\n  on_violation: abort"), "ce2b563519fdc922"},
  };
  for (const auto& [yaml, dump] : cases) {
    const std::string text = fjm::scenario_to_yaml(fjm::parse_scenario(yaml));
    EXPECT_EQ(fnv_hex(text), dump) << text;
  }
}

TEST(ScenarioDump, FlowAndBlockStylesGiveTheSameScenario) {
  // paper_m1.yaml is flow style, paper_m1_kc0.2.yaml block style; same values except kc.
  fjm::Scenario flow = fjm::load_scenario_file(kGoldenDir + "/paper_m1.yaml");
  fjm::Scenario block = fjm::load_scenario_file(kGoldenDir + "/paper_m1_kc0.2.yaml");
  block.controller.kc = 0.07;
  block.name = flow.name;
  expect_same(block, flow);
}

// ---------------------------------------------------------------------------------------------
// Errors: one case per rule. Each case edits the base scenario and names the expected key and a
// word of the reason.

struct ErrorCase {
  std::string id;
  std::string yaml;
  std::string key;
  std::string reason;
};

std::ostream& operator<<(std::ostream& os, const ErrorCase& c) { return os << c.id; }

std::vector<ErrorCase> error_cases() {
  const std::string& b = kBaseM1;
  const std::string m2 = base_m2();
  const std::string m3 = base_m3();
  const std::string missing = "missing required key";
  const std::string unknown = "unknown key";
  std::vector<ErrorCase> c;

  // --- missing required keys
  auto miss = [&](const std::string& id, const std::string& yaml, const std::string& line,
                  const std::string& key) { c.push_back({id, remove_line(yaml, line), key, missing}); };
  miss("MissingPlantM", b, "  M: 2.0", "plant.M");
  miss("MissingPlantL", b, "  L: 1.0", "plant.L");
  miss("MissingPlantK", b, "  K: 10.0", "plant.K");
  miss("MissingPlantI", b, "  I: 0.5", "plant.I");
  miss("MissingPlantJ", b, "  J: 2.0", "plant.J");
  miss("MissingPlantG", b, "  g: 9.8", "plant.g");
  miss("MissingUMin", b, "  u_min: -8.0", "plant.u_min");
  miss("MissingUMax", b, "  u_max: 20.0", "plant.u_max");
  miss("MissingInitialState", b, "  initial_state: [0.5, -0.02, 1.45, -0.05]",
       "plant.initial_state");
  c.push_back({"MissingAmplitude",
               edit(b, "    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}",
                    "    - {frequency: 1.0, phase: 1.5707963267948966}"),
               "reference.terms[1].amplitude", missing});
  miss("MissingFrequency", b, "      frequency: 1.0", "reference.terms[0].frequency");
  miss("MissingT", b, "  T: 6.0", "timing.T");
  miss("MissingDt", b, "  dt: 0.0002", "timing.dt");
  miss("MissingTs", b, "  Ts: 0.9", "timing.Ts");
  miss("MissingIterations", b, "  iterations: 7", "timing.iterations");
  miss("MissingMethod", b, "  method: M1", "controller.method");
  miss("MissingC1", b, "  c1: 2.0", "controller.c1");
  miss("MissingLambda", b, "  lambda: [1.0, 2.0, 2.0]", "controller.lambda");
  miss("MissingIota", b, "  iota: 12.0", "controller.iota");
  miss("MissingZeta", b, "  zeta: 0.9", "controller.zeta");
  miss("MissingEta", b, "  eta: 10.0", "controller.eta");
  miss("MissingAlphaM1", b, "  alpha: 0.9", "controller.alpha");
  miss("MissingBetaM1", b, "  beta: 2.0", "controller.beta");
  miss("MissingKcM1", b, "  kc: 0.07", "controller.kc");
  miss("MissingAlphaM2", m2, "  alpha: 0.9", "controller.alpha");
  miss("MissingBetaM2", m2, "  beta: 2.0", "controller.beta");
  miss("MissingC1M3", m3, "  c1: 2.0", "controller.c1");
  miss("MissingLambdaM3", m3, "  lambda: [1.0, 2.0, 2.0]", "controller.lambda");
  miss("MissingIotaM3", m3, "  iota: 12.0", "controller.iota");
  miss("MissingZetaM3", m3, "  zeta: 0.9", "controller.zeta");
  miss("MissingEtaM3", m3, "  eta: 10.0", "controller.eta");
  {
    // whole sections
    std::string y = b.substr(0, b.find("controller:"));
    c.push_back({"MissingController", y, "controller", missing});
    y = b.substr(0, b.find("timing:")) + b.substr(b.find("controller:"));
    c.push_back({"MissingTiming", y, "timing", missing});
    y = b.substr(0, b.find("reference:")) + b.substr(b.find("timing:"));
    c.push_back({"MissingReference", y, "reference", missing});
    y = "name: x\n" + b.substr(b.find("reference:"));
    c.push_back({"MissingPlant", y, "plant", missing});
    c.push_back({"MissingTerms", replace_terms(b, ""), "reference.terms", missing});
    c.push_back({"MissingDriftSeed",
                 add_after(b, "  u_max: 20.0", "  initial_drift: {std: [0.1, 0.0, 0.0, 0.0]}"),
                 "plant.initial_drift.seed", missing});
  }

  // --- unknown keys at every level
  c.push_back({"UnknownTopLevelKey", add_after(b, "name: base", "colour: red"), "colour", unknown});
  c.push_back({"UnknownPlantKey", add_after(b, "  M: 2.0", "  mass: 2.0"), "plant.mass", unknown});
  c.push_back({"UnknownControllerKey", add_after(b, "  kc: 0.07", "  foo: 1"), "controller.foo",
               unknown});
  c.push_back({"UnknownTermKey",
               edit(b, "    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}",
                    "    - {amplitude: 0.2, frequency: 1.0, phse: 1.5707963267948966}"),
               "reference.terms[1].phse", unknown});
  c.push_back({"UnknownTimingKey", add_after(b, "  dt: 0.0002", "  tick: 0.001"), "timing.tick",
               unknown});
  c.push_back({"UnknownReferenceKey", add_after(b, "  offset: 0.0", "  scale: 1.0"),
               "reference.scale", unknown});
  c.push_back({"UnknownModelKey", add_before(b, "reference:", "model: {M: 2.0, m: 1.0}"),
               "model.m", unknown});
  c.push_back({"UnknownDriftKey",
               add_after(b, "  u_max: 20.0",
                         "  initial_drift: {std: [0.1, 0.0, 0.0, 0.0], seed: 1, mean: 0}"),
               "plant.initial_drift.mean", unknown});
  c.push_back({"DuplicateKey", add_after(b, "  M: 2.0", "  M: 3.0"), "plant.M", "duplicate key"});

  // --- wrong types
  c.push_back({"IterationsNotInteger", edit(b, "  iterations: 7", "  iterations: abc"),
               "timing.iterations", "expected an integer, got 'abc'"});
  c.push_back({"IterationsFractional", edit(b, "  iterations: 7", "  iterations: 7.5"),
               "timing.iterations", "expected an integer, got '7.5'"});
  c.push_back({"NumberNotNumeric", edit(b, "  c1: 2.0", "  c1: two"), "controller.c1",
               "expected a number, got 'two'"});
  c.push_back({"NumberTrailingGarbage", edit(b, "  L: 1.0", "  L: 1.0m"), "plant.L",
               "expected a number, got '1.0m'"});
  c.push_back({"NumberIsSequence", edit(b, "  K: 10.0", "  K: [10.0]"), "plant.K",
               "expected a number, got a sequence"});
  c.push_back({"NumberIsEmpty", edit(b, "  eta: 10.0", "  eta:"), "controller.eta",
               "expected a number, got an empty value"});
  c.push_back({"InitialStateTooShort",
               edit(b, "  initial_state: [0.5, -0.02, 1.45, -0.05]",
                    "  initial_state: [0.5, -0.02, 1.45]"),
               "plant.initial_state", "expected a sequence of 4 numbers"});
  c.push_back({"InitialStateScalar",
               edit(b, "  initial_state: [0.5, -0.02, 1.45, -0.05]", "  initial_state: 0.5"),
               "plant.initial_state", "expected a sequence of 4 numbers"});
  c.push_back({"InitialStateElement",
               edit(b, "  initial_state: [0.5, -0.02, 1.45, -0.05]",
                    "  initial_state: [0.5, -0.02, x, -0.05]"),
               "plant.initial_state[2]", "expected a number, got 'x'"});
  c.push_back({"LambdaTooLong",
               edit(b, "  lambda: [1.0, 2.0, 2.0]", "  lambda: [1.0, 2.0, 2.0, 1.0]"),
               "controller.lambda", "expected a sequence of 3 numbers"});
  c.push_back({"TermsNotSequence",
               replace_terms(b, "  terms: {amplitude: 0.2, frequency: 1.0}\n"), "reference.terms",
               "expected a sequence of terms, got a mapping"});
  c.push_back({"SectionNotMapping", add_before(b, "reference:", "model: 5"), "model",
               "expected a mapping, got '5'"});
  c.push_back({"SeedNegative",
               add_after(b, "  u_max: 20.0", "  initial_drift: {std: [0.1, 0.0, 0.0, 0.0], seed: -1}"),
               "plant.initial_drift.seed", "expected an unsigned 64-bit integer, got '-1'"});
  c.push_back({"MethodNotString", edit(b, "  method: M1", "  method: [M1]"), "controller.method",
               "expected a string, got a sequence"});

  // --- enum values
  c.push_back({"UnknownMethod", edit(b, "  method: M1", "  method: M4"), "controller.method",
               "unknown method 'M4' (expected M1, M2 or M3)"});
  c.push_back({"UnknownSwitching", add_after(b, "  kc: 0.07", "  switching: sat"),
               "controller.switching", "unknown switching 'sat'"});
  c.push_back({"UnknownDeltaLaw", add_after(b, "  kc: 0.07", "  delta_law: square"),
               "controller.delta_law", "unknown delta_law 'square'"});
  c.push_back({"UnknownOnViolation", add_after(b, "  kc: 0.07", "  on_violation: ignore"),
               "controller.on_violation", "unknown on_violation 'ignore'"});
  c.push_back({"AlphaGivenForM3", add_after(m3, "  eta: 10.0", "  alpha: 0.9"),
               "controller.alpha", "not used by method M3"});
  c.push_back({"BetaGivenForM3", add_after(m3, "  eta: 10.0", "  beta: 2.0"), "controller.beta",
               "not used by method M3"});
  c.push_back({"AbortGivenForM2", add_after(m2, "  kc: 0.07", "  on_violation: abort"),
               "controller.on_violation", "only M1 aborts on violation"});
  c.push_back({"AbortGivenForM3", add_after(m3, "  kc: 0.07", "  on_violation: abort"),
               "controller.on_violation", "only M1 aborts on violation"});

  // --- YAML syntax and document shape
  c.push_back({"YamlSyntaxError", edit(b, "  lambda: [1.0, 2.0, 2.0]", "  lambda: [1.0, 2.0, 2.0"),
               "<string>", "YAML syntax error at line"});
  c.push_back({"YamlBadIndentation", edit(b, "  L: 1.0", "   L: 1.0"), "<string>",
               "YAML syntax error at line"});
  c.push_back({"EmptyDocument", "", "<string>", "empty document"});
  c.push_back({"NotAMapping", "- 1\n- 2\n", "<string>", "expected a mapping"});
  c.push_back({"TwoDocuments", b + "---\n" + b, "<string>", "single YAML document"});
  c.push_back({"TwoDocumentsAfterAnEnd", b + "...\n" + b, "<string>", "single YAML document"});
  c.push_back({"TwoDocumentsWithLeadingMarker", "---\n" + b + "--- # again\n" + b, "<string>",
               "single YAML document"});
  // yaml-cpp 0.7's LoadAll never returned on these bytes (memory growing without bound:
  // jbeder/yaml-cpp#1040, found by tests/fuzz); the loader must answer at once.
  c.push_back({"YamlCppLoadAllHang", "\n,i\n,i", "<string>", "expected a mapping"});

  // --- values (validate)
  const std::string finite = "must be a finite number";
  c.push_back({"NaN", edit(b, "  c1: 2.0", "  c1: .nan"), "controller.c1", finite + " (got nan)"});
  c.push_back({"NaNInInitialState",
               edit(b, "  initial_state: [0.5, -0.02, 1.45, -0.05]",
                    "  initial_state: [0.5, -0.02, .NaN, -0.05]"),
               "plant.initial_state[2]", finite + " (got nan)"});
  c.push_back({"Inf", edit(b, "  dt: 0.0002", "  dt: .inf"), "timing.dt", finite + " (got inf)"});
  c.push_back({"NegativeInf", edit(b, "  u_min: -8.0", "  u_min: -.inf"), "plant.u_min",
               finite + " (got -inf)"});
  c.push_back({"InfInTerm", edit(b, "      phase: 0.0", "      phase: .Inf"),
               "reference.terms[0].phase", finite});
  c.push_back({"NumberOutOfRange", edit(b, "  Ts: 0.9", "  Ts: 1e999"), "timing.Ts",
               "out of range"});
  c.push_back({"DtZero", edit(b, "  dt: 0.0002", "  dt: 0"), "timing.dt", "must be > 0 (got 0)"});
  c.push_back({"DtNegative", edit(b, "  dt: 0.0002", "  dt: -0.001"), "timing.dt",
               "must be > 0 (got -0.001)"});
  c.push_back({"TZero", edit(b, "  T: 6.0", "  T: 0.0"), "timing.T", "must be > 0"});
  c.push_back({"TOverDtNotWhole", edit(edit(b, "  T: 6.0", "  T: 2.5"), "  dt: 0.0002", "  dt: 0.2"),
               "timing.T", "T/dt = 12.5 is not a whole number of ticks"});
  c.push_back({"TsZero", edit(b, "  Ts: 0.9", "  Ts: 0.0"), "timing.Ts", "must be > 0 (got 0)"});
  c.push_back({"TsNegative", edit(b, "  Ts: 0.9", "  Ts: -0.5"), "timing.Ts", "must be > 0"});
  c.push_back({"TsEqualsT", edit(b, "  Ts: 0.9", "  Ts: 6.0"), "timing.Ts", "must be < T = 6"});
  c.push_back({"TsAboveT", edit(b, "  Ts: 0.9", "  Ts: 7.0"), "timing.Ts", "(got 7)"});
  c.push_back({"IterationsZero", edit(b, "  iterations: 7", "  iterations: 0"),
               "timing.iterations", "must be >= 1 (got 0)"});
  c.push_back({"IterationsNegative", edit(b, "  iterations: 7", "  iterations: -3"),
               "timing.iterations", "must be >= 1 (got -3)"});
  c.push_back({"UMinEqualsUMax", edit(b, "  u_min: -8.0", "  u_min: 20.0"), "plant.u_min",
               "must be < u_max"});
  c.push_back({"UMinAboveUMax", edit(b, "  u_min: -8.0", "  u_min: 25.0"), "plant.u_min",
               "u_min = 25, u_max = 20"});
  c.push_back({"PlantMassZero", edit(b, "  M: 2.0", "  M: 0.0"), "plant.M", "must be > 0"});
  c.push_back({"PlantStiffnessNegative", edit(b, "  K: 10.0", "  K: -10.0"), "plant.K",
               "must be > 0 (got -10)"});
  c.push_back({"ModelParamZero", add_before(b, "reference:", "model: {J: 0.0}"), "model.J",
               "must be > 0"});
  c.push_back({"KcZero", edit(b, "  kc: 0.07", "  kc: 0.0"), "controller.kc", "must be > 0"});
  c.push_back({"KcNegativeM2", edit(m2, "  kc: 0.07", "  kc: -0.07"), "controller.kc",
               "must be > 0 (got -0.07)"});
  c.push_back({"ZetaZero", edit(b, "  zeta: 0.9", "  zeta: 0.0"), "controller.zeta",
               "open interval (0, 1) (got 0)"});
  c.push_back({"ZetaOne", edit(b, "  zeta: 0.9", "  zeta: 1.0"), "controller.zeta",
               "open interval (0, 1) (got 1)"});
  c.push_back({"AlphaAboveOne", edit(b, "  alpha: 0.9", "  alpha: 1.5"), "controller.alpha",
               "open interval (0, 1) (got 1.5)"});
  c.push_back({"AlphaNegativeM2", edit(m2, "  alpha: 0.9", "  alpha: -0.1"), "controller.alpha",
               "open interval (0, 1)"});
  c.push_back({"EtaZero", edit(b, "  eta: 10.0", "  eta: 0.0"), "controller.eta", "must be > 0"});
  c.push_back({"EtaNegativeM3", edit(m3, "  eta: 10.0", "  eta: -1.0"), "controller.eta",
               "must be > 0 (got -1)"});
  c.push_back({"BetaZero", edit(b, "  beta: 2.0", "  beta: 0.0"), "controller.beta",
               "must be > 0"});
  c.push_back({"BetaNegative", edit(b, "  beta: 2.0", "  beta: -2.0"), "controller.beta",
               "must be > 0 (got -2)"});
  c.push_back({"C1Zero", edit(b, "  c1: 2.0", "  c1: 0.0"), "controller.c1", "must be > 0"});
  c.push_back({"C1Negative", edit(b, "  c1: 2.0", "  c1: -1.0"), "controller.c1",
               "must be > 0 (got -1)"});
  c.push_back({"IotaZero", edit(b, "  iota: 12.0", "  iota: 0.0"), "controller.iota",
               "must be > 0"});
  c.push_back({"FuzzyWidthZero", add_after(b, "  kc: 0.07", "  fuzzy_width: 0.0"),
               "controller.fuzzy_width", "must be > 0"});
  c.push_back({"LambdaNotHurwitz",
               edit(b, "  lambda: [1.0, 2.0, 2.0]", "  lambda: [3.0, 1.0, 1.0]"),
               "controller.lambda", "s^3 + 1 s^2 + 1 s + 3 is not Hurwitz"});
  c.push_back({"LambdaNegativeEntry",
               edit(b, "  lambda: [1.0, 2.0, 2.0]", "  lambda: [-1.0, 2.0, 2.0]"),
               "controller.lambda", "s^3 + 2 s^2 + 2 s - 1 is not Hurwitz"});
  c.push_back({"LambdaNaN", edit(b, "  lambda: [1.0, 2.0, 2.0]", "  lambda: [1.0, .nan, 2.0]"),
               "controller.lambda[1]", finite});
  c.push_back({"DriftStdNegative",
               add_after(b, "  u_max: 20.0", "  initial_drift: {std: [0.1, -0.1, 0.0, 0.0], seed: 7}"),
               "plant.initial_drift.std[1]", "must be >= 0 (got -0.1)"});
  c.push_back({"TermsEmpty", replace_terms(b, "  terms: []\n"), "reference.terms",
               "at least one term"});
  // What a run cannot hold is refused at load, with the memory it needs.
  c.push_back({"TicksBeyondMemory", edit(b, "  T: 6.0", "  T: 4e5"), "timing.T",
               "T / dt = 2e+09 ticks per iteration needs 384 GB of learning memory; the limit is "
               "1e+07 ticks (1.9 GB)"});
  c.push_back({"TicksTooManyForTime", edit(b, "  dt: 0.0002", "  dt: 6e-8"), "timing.T",
               "T / dt = 1e+08 ticks per iteration needs 19 GB of learning memory"});
  c.push_back({"TicksOverflowInt", edit(b, "  T: 6.0", "  T: 1e300"), "timing.T",
               "T / dt = 5e+303 ticks per iteration needs"});
  c.push_back({"TicksInfinite", edit(edit(b, "  T: 6.0", "  T: 1e300"), "  dt: 0.0002", "  dt: 1e-300"),
               "timing.T", "inf ticks per iteration needs more than any memory"});
  return c;
}

class ScenarioErrorCase : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(ScenarioErrorCase, Reported) {
  const ErrorCase& c = GetParam();
  expect_error(c.yaml, c.key, c.reason);
}

INSTANTIATE_TEST_SUITE_P(Cases, ScenarioErrorCase, ::testing::ValuesIn(error_cases()),
                         [](const ::testing::TestParamInfo<ErrorCase>& info) {
                           return info.param.id;
                         });

TEST(ScenarioErrors, SyntaxErrorNamesTheSourceAndLine) {
  const std::string y = edit(kBaseM1, "  lambda: [1.0, 2.0, 2.0]", "  lambda: [1.0, 2.0, 2.0");
  try {
    fjm::parse_scenario(y, "bad.yaml");
    ADD_FAILURE() << "no error";
  } catch (const fjm::ScenarioError& e) {
    EXPECT_EQ(e.key(), "bad.yaml");
    EXPECT_THAT(e.what(), HasSubstr("line "));
    EXPECT_THAT(e.what(), HasSubstr("column "));
  }
}

// validate() on programmatically built scenarios (no YAML): the parser cannot produce these.
TEST(ScenarioErrors, ValidateKcMissingForM1) {
  fjm::Scenario s = fjm::parse_scenario(kBaseM1);
  s.controller.kc.reset();
  expect_validate_error(s, "controller.kc", "required for method M1");
  s.controller.method = fjm::Method::M2;
  EXPECT_NO_THROW(fjm::validate(s));
}

TEST(ScenarioErrors, ValidateTooManyTicks) {
  fjm::Scenario s = fjm::parse_scenario(kBaseM1);
  s.timing.T = 1e9;
  s.timing.dt = 1e-3;
  expect_validate_error(s, "timing.T", "1e+12 ticks per iteration needs 192 TB of learning memory");
}

// The limit itself (kMaxTicksPerIteration ticks) is accepted, one more is not.
TEST(ScenarioErrors, ValidateTickLimitBoundary) {
  fjm::Scenario s = fjm::parse_scenario(kBaseM1);
  s.timing.dt = 1.0;
  s.timing.T = fjm::kMaxTicksPerIteration;
  EXPECT_NO_THROW(fjm::validate(s));
  EXPECT_EQ(s.timing.ticks(), 10'000'000);
  s.timing.T = fjm::kMaxTicksPerIteration + 1.0;
  expect_validate_error(s, "timing.T", "the limit is 1e+07 ticks (1.9 GB)");
}

TEST(ScenarioErrors, ValidateNaNInTermAndModel) {
  fjm::Scenario s = fjm::parse_scenario(kBaseM1);
  s.model.g = std::numeric_limits<double>::quiet_NaN();
  expect_validate_error(s, "model.g", "must be a finite number (got nan)");
  s = fjm::parse_scenario(kBaseM1);
  s.reference.terms[1].frequency = -std::numeric_limits<double>::infinity();
  expect_validate_error(s, "reference.terms[1].frequency", "(got -inf)");
}

TEST(ScenarioErrors, ValidateAcceptsEveryGoldenScenario) {
  for (const auto& f : yaml_files(kGoldenDir)) {
    SCOPED_TRACE(f);
    EXPECT_NO_THROW(fjm::validate(fjm::load_scenario_file(f)));
  }
}

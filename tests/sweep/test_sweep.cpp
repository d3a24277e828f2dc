// fjm_sweep: keys by path, --vary / --spread, the plans, the runner, the CSV and the summary.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"
#include "fjm/sweep/sweep.hpp"

namespace sw = fjm::sweep;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The short scenario (T = 1 s, 3 iterations), shortened to T = 0.2 s for the runner tests.
fjm::Scenario short_scenario(bool shorter = false) {
  std::string text = read_file(std::string(FJM_SCENARIO_DIR) + "/short_m1_T1.yaml");
  if (shorter) {
    text.replace(text.find("  T: 1.0"), 8, "  T: 0.2");
    text.replace(text.find("  Ts: 0.9"), 9, "  Ts: 0.1");
  }
  return fjm::parse_scenario(text, "short_m1_T1.yaml");
}

fjm::Scenario m3_scenario() {
  return fjm::load_scenario_file(std::string(FJM_SCENARIO_DIR) + "/paper_m3_robust.yaml");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(SweepKeys, ResolvesEveryNumberOfTheCanonicalDump) {
  const sw::ScenarioTemplate t(short_scenario());
  EXPECT_EQ(t.resolve("plant.M").base, 2.0);
  EXPECT_EQ(t.resolve("model.K").base, 10.0);  // no model section: the dump writes the plant's
  EXPECT_EQ(t.resolve("controller.lambda[1]").base, 2.0);
  EXPECT_EQ(t.resolve("plant.initial_state[3]").base, -0.05);
  EXPECT_EQ(t.resolve("reference.terms[1].phase").base, 1.5707963267948966);
  EXPECT_EQ(t.resolve("controller.fuzzy_width").base, 0.01);  // a default, absent in the file
  EXPECT_TRUE(t.resolve("timing.iterations").integer);
  EXPECT_FALSE(t.resolve("timing.T").integer);
  const std::vector<sw::KeyInfo> keys = t.numeric_keys();
  std::set<std::string> names;
  for (const auto& k : keys) names.insert(k.key);
  for (const char* k : {"plant.M", "plant.u_max", "model.g", "reference.offset", "timing.dt",
                        "controller.kc", "controller.iota", "controller.lambda[2]"})
    EXPECT_TRUE(names.count(k)) << k;
  EXPECT_FALSE(names.count("name"));
  EXPECT_FALSE(names.count("controller.method"));
  // Every listed key resolves to the value listed.
  for (const auto& k : keys) EXPECT_EQ(t.resolve(k.key).base, k.base) << k.key;
}

TEST(SweepKeys, BadKeysSayWhy) {
  const sw::ScenarioTemplate t(short_scenario());
  auto err = [&](const std::string& k) { return error_of([&] { t.resolve(k); }); };
  EXPECT_EQ(err("plant.Q"), "plant.Q: unknown scenario key (fjm-sweep BASE --list-keys lists them)");
  EXPECT_EQ(err("foo.bar"), "foo: unknown scenario key (fjm-sweep BASE --list-keys lists them)");
  EXPECT_EQ(err("controller.method"), "controller.method: not a number (the base has 'M1')");
  EXPECT_EQ(err("controller.switching"), "controller.switching: not a number (the base has 'tanh')");
  EXPECT_EQ(err("name"), "name: not a number (the base has 'short-m1-T1')");
  EXPECT_EQ(err("plant.initial_state"),
            "plant.initial_state: a list of 4 numbers: name one, e.g. plant.initial_state[0]");
  EXPECT_EQ(err("plant.initial_state[4]"),
            "plant.initial_state[4]: index out of range (plant.initial_state has 4 elements)");
  EXPECT_EQ(err("reference.terms"),
            "reference.terms: a list of 2 sections: name a key of one, e.g. "
            "reference.terms[0].amplitude");
  EXPECT_EQ(err("plant"), "plant: a section, not a number (its keys: M, L, K, I, J, g, ...)");
  EXPECT_EQ(err("plant.M.x"), "plant.M.x: plant.M is a number, not a section");
  EXPECT_EQ(err("plant.initial_drift.seed"),
            "plant.initial_drift: not in the base scenario (write it in the base file to vary it)");
  for (const char* k : {"", "plant.", ".M", "plant..M", "plant.M[", "plant.M[x]", "plant.M[]", "1a"})
    EXPECT_NE(err(k).find("malformed key"), std::string::npos) << k;
  const sw::ScenarioTemplate m3(m3_scenario());
  EXPECT_EQ(error_of([&] { m3.resolve("controller.alpha"); }),
            "controller.alpha: not used by method M3");
}

TEST(SweepKeys, WithSetsOnlyTheGivenValues) {
  const fjm::Scenario base = short_scenario();
  const sw::ScenarioTemplate t(base);
  // The base's own values give the base (the same canonical dump and hash).
  const fjm::Scenario same = t.with({{t.resolve("plant.M"), 2.0}, {t.resolve("controller.kc"), 0.07}});
  EXPECT_EQ(fjm::scenario_to_yaml(same), fjm::scenario_to_yaml(base));
  const fjm::Scenario s = t.with({{t.resolve("plant.M"), 2.05},
                                  {t.resolve("controller.lambda[2]"), 2.5},
                                  {t.resolve("plant.initial_state[0]"), 0.45},
                                  {t.resolve("reference.terms[0].amplitude"), 0.55},
                                  {t.resolve("timing.iterations"), 5}});
  EXPECT_EQ(s.plant.M, 2.05);
  EXPECT_EQ(s.model.M, 2.0);  // the model stays the base's: a model-error study
  EXPECT_EQ(s.controller.lambda[2], 2.5);
  EXPECT_EQ(s.plant.initial_state[0], 0.45);
  EXPECT_EQ(s.reference.terms[0].amplitude, 0.55);
  EXPECT_EQ(s.timing.iterations, 5);
  EXPECT_EQ(s.name, base.name);
  // Exactly those lines of the dump differ.
  std::istringstream a(fjm::scenario_to_yaml(base)), b(fjm::scenario_to_yaml(s));
  int differ = 0;
  for (std::string la, lb; std::getline(a, la) && std::getline(b, lb);) differ += la != lb;
  EXPECT_EQ(differ, 5);
  // A value the validation refuses, an integer key given a fraction.
  EXPECT_EQ(error_of([&] { t.with({{t.resolve("plant.M"), -1.0}}); }), "plant.M: must be > 0 (got -1)");
  EXPECT_EQ(error_of([&] { t.with({{t.resolve("timing.iterations"), 2.5}}); }),
            "timing.iterations: an integer key, got 2.5");
  // Bit-exact doubles survive the text round trip.
  const double odd = std::nextafter(2.0, 3.0);
  EXPECT_EQ(t.with({{t.resolve("plant.M"), odd}}).plant.M, odd);
}

TEST(SweepVary, AbsoluteRelativeAndListForms) {
  const sw::ScenarioTemplate t(short_scenario());
  auto vals = [&](const std::string& arg) {
    std::vector<double> v;
    for (const auto& step : sw::parse_vary(arg, t).values) v.push_back(step.at(0));
    return v;
  };
  EXPECT_EQ(vals("plant.M=1.8:2.2:9"),
            (std::vector<double>{1.8, 1.85, 1.9, 1.95, 2.0, 2.05, 2.1, 2.15, 2.2}));
  EXPECT_EQ(vals("plant.M=1.9,2.0,2.1"), (std::vector<double>{1.9, 2.0, 2.1}));
  EXPECT_EQ(vals("plant.M=2.05"), (std::vector<double>{2.05}));
  EXPECT_EQ(vals("plant.M=2:2:1"), (std::vector<double>{2.0}));
  EXPECT_EQ(vals("plant.M=-10%:+10%:5"),
            (std::vector<double>{2.0 * (1 - 0.1), 2.0 * (1 - 0.05), 2.0, 2.0 * (1 + 0.05),
                                 2.0 * (1 + 0.1)}));
  EXPECT_EQ(vals("controller.kc=-50%,0%,+100%"), (std::vector<double>{0.07 * 0.5, 0.07, 0.07 * 2}));
  EXPECT_EQ(vals("timing.iterations=1:5:5"), (std::vector<double>{1, 2, 3, 4, 5}));
  // Linked keys: each relative to its own base.
  const sw::Axis a = sw::parse_vary("plant.K,model.K,controller.kc=-10%:10%:3", t);
  ASSERT_EQ(a.keys.size(), 3u);
  ASSERT_EQ(a.values.size(), 3u);
  EXPECT_EQ(a.values[0], (std::vector<double>{9.0, 9.0, 0.07 * 0.9}));
  EXPECT_EQ(a.values[2], (std::vector<double>{10.0 * 1.1, 10.0 * 1.1, 0.07 * 1.1}));
}

TEST(SweepVary, BadRangesAreOneLineErrors) {
  const sw::ScenarioTemplate t(short_scenario());
  auto err = [&](const std::string& arg) { return error_of([&] { sw::parse_vary(arg, t); }); };
  EXPECT_EQ(err("plant.M=2.2:1.8:3"), "--vary plant.M=2.2:1.8:3: START must be <= STOP");
  EXPECT_EQ(err("plant.M=1:2"), "--vary plant.M=1:2: expected START:STOP:COUNT (got 2 fields)");
  EXPECT_EQ(err("plant.M=1:2:0"), "--vary plant.M=1:2:0: COUNT '0' must be an integer in 1..10000");
  EXPECT_EQ(err("plant.M=1:2:2.5"), "--vary plant.M=1:2:2.5: COUNT '2.5' must be an integer in 1..10000");
  EXPECT_EQ(err("plant.M=1:2:1"), "--vary plant.M=1:2:1: COUNT 1 needs START == STOP (or give COUNT >= 2)");
  EXPECT_EQ(err("plant.M=2:2:3"), "--vary plant.M=2:2:3: START == STOP gives 3 equal values (use COUNT 1)");
  EXPECT_EQ(err("plant.M=1:x:3"), "--vary plant.M=1:x:3: STOP 'x' is not a number");
  EXPECT_EQ(err("plant.M=1:nan:3"), "--vary plant.M=1:nan:3: STOP 'nan' is not a number");
  EXPECT_EQ(err("plant.M=-10%:2:3"),
            "--vary plant.M=-10%:2:3: START and STOP must both be absolute or both relative (%)");
  EXPECT_EQ(err("plant.M=1,2%"), "--vary plant.M=1,2%: the values must all be absolute or all relative (%)");
  EXPECT_EQ(err("plant.M=1,,2"), "--vary plant.M=1,,2: value '' is not a number");
  EXPECT_EQ(err("plant.M=1,1.0"), "--vary plant.M=1,1.0: the values are not distinct");
  EXPECT_EQ(err("plant.M"), "--vary plant.M: expected KEY=START:STOP:COUNT, KEY=-10%:+10%:COUNT or KEY=V1,V2,...");
  EXPECT_EQ(err("=1:2:3"), "--vary =1:2:3: expected KEY=START:STOP:COUNT, KEY=-10%:+10%:COUNT or KEY=V1,V2,...");
  EXPECT_EQ(err("reference.offset=-10%:10%:3"),
            "--vary reference.offset=-10%:10%:3: a relative range needs a nonzero base value "
            "(reference.offset is 0.0): give absolute values");
  EXPECT_EQ(err("timing.iterations=1:2:3"),
            "--vary timing.iterations=1:2:3: timing.iterations is an integer key, the range gives 1.5");
  EXPECT_EQ(err("plant.Q=1:2:3"),
            "--vary plant.Q=1:2:3: plant.Q: unknown scenario key (fjm-sweep BASE --list-keys lists them)");
  EXPECT_EQ(err("plant.M,plant.M=1:2:3"), "--vary plant.M,plant.M=1:2:3: plant.M is given twice");
}

TEST(SweepPlan, GridIsTheCartesianProductLastAxisFastest) {
  const sw::ScenarioTemplate t(short_scenario());
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("plant.M=1.9:2.1:3", t),
                                       sw::parse_vary("controller.kc,model.K=0.06,0.08", t)});
  ASSERT_EQ(p.cases.size(), 6u);
  ASSERT_EQ(p.keys.size(), 3u);
  EXPECT_EQ(p.shape, (std::vector<int>{3, 2}));
  EXPECT_EQ(p.axis, (std::vector<int>{0, 1, 1}));
  const double M[] = {1.9, 1.9, 2.0, 2.0, 2.1, 2.1}, kc[] = {0.06, 0.08, 0.06, 0.08, 0.06, 0.08};
  for (int i = 0; i < 6; ++i) {
    const sw::Case& c = p.cases[std::size_t(i)];
    EXPECT_EQ(c.id, i);
    EXPECT_EQ(c.values, (std::vector<double>{M[i], kc[i], kc[i]}));
    EXPECT_EQ(c.scenario.plant.M, M[i]);
    EXPECT_EQ(*c.scenario.controller.kc, kc[i]);
    EXPECT_EQ(c.scenario.model.K, kc[i]);
    EXPECT_EQ(c.scenario.plant.K, 10.0);
  }
  // The first case the scenario refuses names the case, its values and the key.
  EXPECT_EQ(error_of([&] { sw::grid_plan(t, {sw::parse_vary("plant.M=1.0,2.0", t),
                                             sw::parse_vary("timing.Ts=0.5,1.0", t)}); }),
            "case 1 (plant.M=1.0, timing.Ts=1.0): timing.Ts: must be < T = 1 (got 1)");
  EXPECT_EQ(error_of([&] { sw::grid_plan(t, {sw::parse_vary("plant.M=1:2:3", t),
                                             sw::parse_vary("plant.M=3:4:3", t)}); }),
            "--vary plant.M: the key is given twice");
}

TEST(SweepPlan, RandomIsSeededReproducibleAndWithinTheSpread) {
  const sw::ScenarioTemplate t(short_scenario());
  std::vector<sw::Spread> sp = sw::parse_spread("plant.M,plant.K=15%", t);
  for (sw::Spread& s : sw::parse_spread("plant.initial_state[0]=0.01", t)) sp.push_back(s);
  const sw::Plan a = sw::random_plan(t, sp, 40, 7), b = sw::random_plan(t, sp, 40, 7);
  const sw::Plan few = sw::random_plan(t, sp, 5, 7), other = sw::random_plan(t, sp, 40, 8);
  ASSERT_EQ(a.cases.size(), 40u);
  EXPECT_TRUE(a.random);
  int differ = 0;
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(a.cases[i].values, b.cases[i].values);
    if (i < 5) {
      EXPECT_EQ(a.cases[i].values, few.cases[i].values);  // case i: (seed, i) only
    }
    differ += a.cases[i].values != other.cases[i].values;
    const auto& v = a.cases[i].values;
    EXPECT_GE(v[0], 2.0 * 0.85);
    EXPECT_LT(v[0], 2.0 * 1.15);
    EXPECT_GE(v[1], 10.0 * 0.85);
    EXPECT_LT(v[1], 10.0 * 1.15);
    EXPECT_GE(v[2], 0.5 - 0.01);
    EXPECT_LT(v[2], 0.5 + 0.01);
    EXPECT_NE(v[0], v[1] / 5.0);  // the keys are drawn independently
    EXPECT_EQ(a.cases[i].scenario.plant.M, v[0]);
    EXPECT_EQ(a.cases[i].scenario.plant.initial_state[0], v[2]);
  }
  EXPECT_EQ(differ, 40);
  // uniform01: in [0, 1), mean and spread of a uniform law.
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double u = sw::uniform01(3, i, 1);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sq += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.01);
  EXPECT_NEAR(sq / n - (sum / n) * (sum / n), 1.0 / 12, 0.003);
  auto err = [&](const std::string& arg) { return error_of([&] { sw::parse_spread(arg, t); }); };
  EXPECT_EQ(err("plant.M=0%"), "--spread plant.M=0%: the width must be > 0");
  EXPECT_EQ(err("plant.M"), "--spread plant.M: expected KEY[,KEY...]=W% (relative) or KEY[,KEY...]=W (absolute)");
  EXPECT_EQ(err("timing.iterations=5%"),
            "--spread timing.iterations=5%: timing.iterations is an integer key: a uniform spread draws real numbers");
  EXPECT_EQ(err("reference.offset=5%"),
            "--spread reference.offset=5%: reference.offset is 0 in the base: a relative spread gives 0; give an absolute width");
  EXPECT_EQ(err("plant.M,plant.X=5%"),
            "--spread plant.M,plant.X=5%: plant.X: unknown scenario key (fjm-sweep BASE --list-keys lists them)");
  const std::string wide = error_of([&] { sw::random_plan(t, sw::parse_spread("plant.M=150%", t), 20, 1); });
  EXPECT_EQ(wide.rfind("case ", 0), 0u) << wide;
  EXPECT_NE(wide.find("(plant.M=-"), std::string::npos) << wide;
  EXPECT_NE(wide.find("): plant.M: must be > 0"), std::string::npos) << wide;
}

TEST(SweepRun, EveryCaseIsTheSimulatorRunWhateverTheJobs) {
  const sw::ScenarioTemplate t(short_scenario(true));
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("plant.M=1.96:2.04:3", t),
                                       sw::parse_vary("controller.kc=0.05,0.07", t)});
  sw::Progress p1, p3;
  int reports = 0;
  const auto r1 = sw::run_cases(p, 1, 2, p1);
  const auto r3 = sw::run_cases(p, 3, 2, p3, [&](const sw::Progress&) { ++reports; }, 0.001);
  EXPECT_GE(reports, 1);
  EXPECT_EQ(p3.iterations_done.load(), 12);
  EXPECT_EQ(p3.iterations_total, 12);
  EXPECT_EQ(p3.cases_done.load(), 6);
  ASSERT_EQ(r1.size(), 6u);
  for (std::size_t c = 0; c < 6; ++c) {
    fjm::Simulator sim(p.cases[c].scenario);
    ASSERT_EQ(r1[c].figures.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      const std::string direct = fjm::figures_to_json(sim.run_iteration(k));
      EXPECT_EQ(r1[c].json[std::size_t(k)], direct) << "case " << c << " k " << k;
      EXPECT_EQ(r3[c].json[std::size_t(k)], direct) << "case " << c << " k " << k;
    }
    EXPECT_FALSE(r1[c].invalid);
  }
}

TEST(SweepRun, ANonFiniteCaseIsReportedInvalidAndStops) {
  const sw::ScenarioTemplate t(short_scenario(true));
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("plant.initial_state[1]=0.0,1e308", t)});
  sw::Progress pr;
  const auto r = sw::run_cases(p, 2, 3, pr);
  EXPECT_FALSE(r[0].invalid);
  EXPECT_EQ(r[0].figures.size(), 3u);
  EXPECT_TRUE(r[1].invalid);
  EXPECT_EQ(r[1].figures.size(), 1u);
  EXPECT_NE(r[1].error.find("non-finite numbers from tick 0"), std::string::npos) << r[1].error;
  EXPECT_EQ(pr.iterations_done.load(), 6);  // the invalid case's iterations count as done
  const std::string table = sw::summary_table(p, r);
  EXPECT_NE(table.find("invalid@k0"), std::string::npos) << table;
  EXPECT_NE(table.find("total: 2 cases, 1 with aborted iterations (1 aborted in the last iteration), 1 invalid"),
            std::string::npos)
      << table;
}

TEST(SweepOutput, FlatJsonFields) {
  fjm::IterationFigures f;
  f.iteration = 3;
  f.J = 0.07;
  f.violated = true;
  f.abort_tick = 17;
  f.delta_T = std::nan("");
  f.theta_T[10] = -2.5;
  const auto fields = sw::flat_json_fields(fjm::figures_to_json(f));
  ASSERT_EQ(fields.size(), 6u + 11u);
  EXPECT_EQ(fields[0], (std::pair<std::string, std::string>{"iteration", "3"}));
  EXPECT_EQ(fields[1], (std::pair<std::string, std::string>{"J", "0.07"}));
  EXPECT_EQ(fields[3], (std::pair<std::string, std::string>{"violated", "1"}));
  EXPECT_EQ(fields[4], (std::pair<std::string, std::string>{"delta_T", "NaN"}));
  EXPECT_EQ(fields[15], (std::pair<std::string, std::string>{"theta_T[10]", "-2.5"}));
  EXPECT_EQ(fields[16], (std::pair<std::string, std::string>{"abort_tick", "17"}));
  const auto nested = sw::flat_json_fields(R"({"a": {"b": [1, 2], "c": false}, "d": "x,y", "e": null})");
  EXPECT_EQ(nested, (std::vector<std::pair<std::string, std::string>>{
                        {"a.b[0]", "1"}, {"a.b[1]", "2"}, {"a.c", "0"}, {"d", "x;y"}, {"e", "NaN"}}));
  EXPECT_THROW(sw::flat_json_fields("{\"a\": 1"), std::runtime_error);
  EXPECT_THROW(sw::flat_json_fields("{\"a\" 1}"), std::runtime_error);
}

TEST(SweepOutput, CsvHasEveryFigureIncludingOnesAScenarioOptionAdds) {
  const sw::ScenarioTemplate t(short_scenario());
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("plant.M=1.9,2.1", t)});
  std::vector<sw::CaseResult> r(2);
  fjm::IterationFigures f;
  f.J = 0.1;
  f.theta_T[0] = 3;
  f.theta_T[1] = 4;
  r[0].figures = {f, f};
  r[0].json = {fjm::figures_to_json(f), fjm::figures_to_json(f)};
  // A figure a scenario option adds to the JSON line (e.g. the true-state J): a column of its own.
  std::string with_extra = fjm::figures_to_json(f);
  with_extra.insert(with_extra.size() - 1, ", \"J_true\": 0.25");
  f.abort_tick = 9;
  f.violated = true;
  r[1].figures = {f};
  r[1].json = {with_extra};
  std::FILE* tmp = std::tmpfile();
  sw::write_csv(tmp, p, r);
  std::rewind(tmp);
  std::string text;
  for (int ch; (ch = std::fgetc(tmp)) != EOF;) text += char(ch);
  std::fclose(tmp);
  EXPECT_EQ(text,
            "case,plant.M,k,J,violated,abort_tick,delta_T,theta_T_norm,status,max_abs_e1_after_Ts,J_true\n"
            "0,1.9,0,0.1,0,-1,0.0,5.0,ok,0.0,\n"
            "0,1.9,0,0.1,0,-1,0.0,5.0,ok,0.0,\n"
            "1,2.1,0,0.1,1,9,0.0,5.0,aborted,0.0,0.25\n");
  const std::string table = sw::summary_table(p, r);
  EXPECT_EQ(table,
            "case  plant.M  iters  aborted  first_abort      J_last       J_min  last_iteration\n"
            "   0  1.9          2        0            -  1.0000e-01  1.0000e-01  ok\n"
            "   1  2.1          1        1            0  1.0000e-01  1.0000e-01  aborted\n"
            "total: 2 cases, 1 with aborted iterations (1 aborted in the last iteration), 0 invalid; "
            "J_last from 1.0000e-01 (case 0) to 1.0000e-01 (case 0)\n");
}

TEST(SweepOutput, ProgressLine) {
  sw::Progress p;
  p.iterations_total = 20;
  p.cases_total = 4;
  EXPECT_EQ(sw::progress_line(p, 0.0, 10), "[..........]    0%  0/4 cases  0.0 s, ETA ?");
  p.iterations_done = 5;
  p.cases_done = 1;
  EXPECT_EQ(sw::progress_line(p, 2.0, 10), "[##........]   25%  1/4 cases  2.0 s, ETA 6.0 s");
  p.iterations_done = 20;
  p.cases_done = 4;
  EXPECT_EQ(sw::progress_line(p, 8.0, 0), "100%  4/4 cases  8.0 s, done");
}

TEST(SweepRun, StopEndsCasesBetweenIterations) {
  const sw::ScenarioTemplate t(short_scenario(true));
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("controller.kc=0.05,0.07,0.09", t)});
  sw::Progress before;
  before.stop = true;  // set before anything runs: no case starts
  for (const sw::CaseResult& r : sw::run_cases(p, 2, 3, before)) {
    EXPECT_TRUE(r.interrupted);
    EXPECT_TRUE(r.figures.empty());
  }
  // Set after the first iteration of a case: that case ends with one iteration.
  std::atomic<bool> stop{false};
  int calls = 0;
  const sw::CaseResult r = sw::run_case(p.cases[0].scenario, 3, [&] {
    if (++calls == 1) stop = true;
  }, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.figures.size(), 1u);
  std::atomic<bool> never{false};
  const sw::CaseResult full = sw::run_case(p.cases[0].scenario, 3, {}, &never);
  EXPECT_FALSE(full.interrupted);
  EXPECT_EQ(full.figures.size(), 3u);
  EXPECT_EQ(full.json[0], r.json[0]);
}

TEST(SweepKeys, AnOptionalKeyTheBaseLeavesOutTakesAbsoluteValues) {
  // M2 monitors kc only when given: without it, the dump has no controller.kc.
  std::string text = read_file(std::string(FJM_SCENARIO_DIR) + "/paper_m2_eta10.yaml");
  const std::size_t at = text.find("  kc: 0.07");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) + 1 - at);
  const fjm::Scenario base = fjm::parse_scenario(text, "m2.yaml");
  ASSERT_FALSE(base.controller.kc);
  const sw::ScenarioTemplate t(base);
  const sw::KeyInfo k = t.resolve("controller.kc");
  EXPECT_FALSE(k.in_base);
  EXPECT_FALSE(k.integer);
  EXPECT_TRUE(std::isnan(k.base));
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("controller.kc=0.05,0.1", t)});
  EXPECT_EQ(*p.cases[0].scenario.controller.kc, 0.05);
  EXPECT_EQ(*p.cases[1].scenario.controller.kc, 0.1);
  EXPECT_EQ(error_of([&] { sw::parse_vary("controller.kc=-10%:10%:3", t); }),
            "--vary controller.kc=-10%:10%:3: a relative range needs a nonzero base value "
            "(controller.kc is not in the base): give absolute values");
  EXPECT_EQ(error_of([&] { sw::parse_spread("controller.kc=10%", t); }),
            "--spread controller.kc=10%: controller.kc is not in the base scenario: a spread needs its base value");
  // Keys still refused: unknown, not used by the method, one that needs its section's others.
  EXPECT_EQ(error_of([&] { t.resolve("controller.kcc"); }),
            "controller.kcc: unknown scenario key (fjm-sweep BASE --list-keys lists them)");
  EXPECT_EQ(error_of([&] { t.resolve("plant.initial_drift.std[0]"); }),
            "plant.initial_drift: not in the base scenario (write it in the base file to vary it)");
}

TEST(SweepPlan, GridTimesRandomDrawsTheSamePlantsAtEveryGridPoint) {
  const sw::ScenarioTemplate t(short_scenario());
  const std::vector<sw::Spread> sp = sw::parse_spread("plant.M,plant.K=10%", t);
  const sw::Plan alone = sw::random_plan(t, sp, 4, 9);
  const sw::Plan p = sw::random_plan(t, sp, 4, 9, {sw::parse_vary("controller.kc=0.05,0.07,0.09", t)});
  ASSERT_EQ(p.cases.size(), 12u);
  EXPECT_TRUE(p.random);
  ASSERT_EQ(p.keys.size(), 3u);
  EXPECT_EQ(p.keys[0].key, "controller.kc");
  EXPECT_EQ(p.keys[2].key, "plant.K");
  const double kc[] = {0.05, 0.07, 0.09};
  for (int g = 0; g < 3; ++g)
    for (int r = 0; r < 4; ++r) {
      const sw::Case& c = p.cases[std::size_t(g * 4 + r)];
      EXPECT_EQ(c.id, g * 4 + r);
      EXPECT_EQ(c.values[0], kc[g]);
      EXPECT_EQ(c.values[1], alone.cases[std::size_t(r)].values[0]);  // draw r: (seed, r) only
      EXPECT_EQ(c.values[2], alone.cases[std::size_t(r)].values[1]);
      EXPECT_EQ(*c.scenario.controller.kc, kc[g]);
      EXPECT_EQ(c.scenario.plant.M, c.values[1]);
    }
  EXPECT_EQ(error_of([&] { sw::random_plan(t, sp, 4, 9, {sw::parse_vary("plant.M=1.9,2.0", t)}); }),
            "--spread plant.M: the key is given twice (or also in --vary)");
}

TEST(SweepKeys, OptionsDumpedOnlyAwayFromTheirDefaultAreStillKeys) {
  // The lasting-learning options are left out of the dump at their defaults.
  const sw::ScenarioTemplate t(short_scenario());
  const sw::KeyInfo d = t.resolve("controller.delta_max");
  EXPECT_FALSE(d.in_base);
  EXPECT_FALSE(d.integer);
  const sw::Plan p = sw::grid_plan(t, {sw::parse_vary("controller.delta_max=10,20", t)});
  EXPECT_EQ(p.cases[1].scenario.controller.delta_max, 20.0);
  EXPECT_EQ(error_of([&] { t.resolve("controller.learning_form"); }),
            "controller.learning_form: not a number (unknown learning_form 'x' (expected mixed or direct))");
}

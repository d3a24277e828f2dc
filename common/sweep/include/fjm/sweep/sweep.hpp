// fjm-sweep's library: robustness and tuning studies over any numeric scenario key.
//
// - ScenarioTemplate: the base scenario as its canonical dump (fjm/scenario_io/scenario_io.hpp: every key
//   explicit, written from the declarations of fjm/core/scenario_keys.hpp and the laws), so that any
//   number of it can be named by its dotted path ("plant.M", "controller.lambda[1]",
//   "reference.terms[0].amplitude", "plant.initial_state[0]") and set; each case is the dump
//   with its values, parsed and validated again by parse_scenario. A key added to the scenario
//   schema is a sweep key with no change here.
// - Axis / Spread: the --vary (grid) and --spread (Monte Carlo) specifications.
// - Plan: the cases (values and validated scenarios), made before anything runs.
// - run_cases: the cases in parallel, each an fjm::Simulator run (as fjm-sim), results in case
//   order whatever the number of jobs.
// - CSV, summary table, gnuplot figure (sweep_output.cpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fjm/core/controller.hpp"
#include "fjm/core/scenario.hpp"

namespace fjm::sweep {

// A bad --vary / --spread / key / case: one line, e.g. "--vary plant.Q=1:2:3: plant.Q: unknown
// scenario key". fjm-sweep exits kExitUsage with it.
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A number of the base scenario.
struct KeyInfo {
  std::string key;     // dotted path, e.g. "controller.lambda[1]"
  double base = 0;     // its value in the base scenario
  bool integer = false;  // an integer key (timing.iterations, plant.initial_drift.seed)
  // False for an optional key the base leaves out of its dump (e.g. controller.kc of an M2
  // scenario without one): base is NaN, only absolute values can be given.
  bool in_base = true;
};

class ScenarioTemplate {
 public:
  explicit ScenarioTemplate(const Scenario& base);
  ~ScenarioTemplate();
  ScenarioTemplate(const ScenarioTemplate&) = delete;
  ScenarioTemplate& operator=(const ScenarioTemplate&) = delete;

  const Scenario& base() const { return base_; }
  // Every number of the base's canonical dump, in dump order.
  std::vector<KeyInfo> numeric_keys() const;
  // The key's base value; throws SweepError "KEY: unknown scenario key", "KEY: not a number
  // (controller.method is 'M1')", "KEY: a list of 4 numbers: name one, e.g. KEY[0]", "KEY: index
  // out of range (4 elements)", "KEY: a section, not a number", "KEY: not in the base scenario
  // (add it to the base file to vary it)", "KEY: malformed key". A key the base leaves out
  // that parse_scenario accepts on its own (an optional one) resolves with in_base false.
  KeyInfo resolve(const std::string& key) const;
  // The base with `values` set (keys resolved before), parsed and validated: throws
  // ScenarioError for a value the scenario refuses and SweepError for a non-integer value of
  // an integer key.
  Scenario with(const std::vector<std::pair<KeyInfo, double>>& values) const;

 private:
  struct Impl;
  Scenario base_;
  std::unique_ptr<Impl> impl_;
};

// The text of a value as a case scenario holds it: the shortest decimal that reads back as the
// same double (integers without a fraction for integer keys).
std::string value_text(double v, bool integer = false);

// One --vary axis. Syntax of arg (KEYS=SPEC, KEYS = KEY or KEY,KEY,... moved together):
//   KEY=START:STOP:COUNT      COUNT values from START to STOP inclusive, evenly spaced
//   KEY=-10%:+10%:5           the same, relative to the base value: base * (1 + p / 100)
//   KEY=1.9,2.0,2.1           a list (each absolute, or each relative: -5%,0%,+5%)
//   KEY=2.05                  one value
//   plant.M,model.M=-5%:+5%:3 linked keys: the same values (each relative to its own base)
// Grid values are rounded to 15 significant digits (1.8:2.2:9 gives 1.85, 1.9 as typed).
struct Axis {
  std::vector<KeyInfo> keys;
  std::vector<std::vector<double>> values;  // values[i][j]: step i, key j
  std::string spec;  // the argument as given
};
Axis parse_vary(const std::string& arg, const ScenarioTemplate& t);

// One key of --spread KEY[,KEY...]=W: uniform in base * (1 +- W/100) for "W%", base +- W
// otherwise.
struct Spread {
  KeyInfo key;
  double width = 0;
  bool relative = false;
};
std::vector<Spread> parse_spread(const std::string& arg, const ScenarioTemplate& t);

// The uniform number in [0, 1) of (seed, case, key index): SplitMix64, 53 bits. Case i of a
// Monte Carlo study depends on (seed, i) alone: not on --jobs, nor on N.
double uniform01(std::uint64_t seed, int case_id, int key_index);

struct Case {
  int id = 0;
  std::vector<double> values;  // one per Plan::keys
  Scenario scenario;
};

struct Plan {
  std::vector<KeyInfo> keys;  // every varied key (linked keys each)
  std::vector<int> axis;      // grid: the axis of each grid key (the spread keys follow them)
  std::vector<Case> cases;
  bool random = false;
  std::vector<int> shape;  // grid: the number of steps of each axis (case id: last axis fastest)
  std::string base_name;   // the base scenario's name (figure titles)
};

constexpr int kMaxCases = 100000;

// The cartesian product of the axes (the last axis varies fastest; shape: steps per axis). Every case scenario is
// validated; the first one refused throws SweepError "case 3 (plant.M=-1, plant.K=10):
// plant.M: must be > 0 (got -1)".
Plan grid_plan(const ScenarioTemplate& t, const std::vector<Axis>& axes);
// n cases, each key drawn uniformly within its spread (uniform01(seed, r, key index) for draw
// r). With axes: n cases at every grid point, draw r the same at each (common random numbers),
// case id = grid point * n + r; keys: the grid's, then the spreads'.
Plan random_plan(const ScenarioTemplate& t, const std::vector<Spread>& spreads, int n,
                 std::uint64_t seed, const std::vector<Axis>& axes = {});

struct CaseResult {
  std::vector<IterationFigures> figures;  // iterations 0.. (the last one invalid if invalid)
  std::vector<std::string> json;          // figures_to_json of each (fjm-sim --json's lines)
  bool invalid = false;                   // a non-finite number ended the run (as fjm-sim)
  bool interrupted = false;               // Progress::stop ended it early (or before it began)
  std::string error;                      // nonfinite_message, or an exception's message
  double wall_s = 0;
};

// What a case's run reports (fjm-sim's loop without its output): iterations 0..last-1, last =
// iterations > 0 ? iterations : timing.iterations; stops at an invalid iteration.
// With `stop`, checked before each iteration: set, the case ends there (interrupted).
CaseResult run_case(const Scenario& s, int iterations,
                    const std::function<void()>& on_iteration = {},
                    const std::atomic<bool>* stop = nullptr);

struct Progress {
  std::atomic<long> iterations_done{0};
  std::atomic<int> cases_done{0};
  long iterations_total = 0;
  int cases_total = 0;
  // Set (e.g. from a SIGINT handler: lock-free) to stop: no case starts, running cases end
  // after their current iteration.
  std::atomic<bool> stop{false};
};

// Runs every case on `jobs` threads (>= 1); calls report() from the calling thread about every
// `report_every_s` seconds while they run. Results in case order.
std::vector<CaseResult> run_cases(const Plan& plan, int jobs, int iterations, Progress& progress,
                                  const std::function<void(const Progress&)>& report = {},
                                  double report_every_s = 0.2);

// ----------------------------------------------------------------------------------------------
// Output (sweep_output.cpp)

// "[#########...........]  45%  4/9 cases  12.3 s, ETA 15.0 s" (bar_width 0: no bar). The ETA
// is elapsed * (total - done) / done over iterations, "ETA ?" before the first one.
std::string progress_line(const Progress& p, double elapsed_s, int bar_width);

// A flat JSON object of numbers, booleans and arrays of numbers (figures_to_json's lines), as
// (name, value text) pairs in order; arrays as name[0], name[1], ... Booleans as 1 / 0.
std::vector<std::pair<std::string, std::string>> flat_json_fields(const std::string& line);

// The CSV: header case,<keys>,k,J,violated,abort_tick,delta_T,theta_T_norm,status,<extras>
// where extras are every other field of the iterations' JSON lines (max_abs_e1_after_Ts and any
// figure a scenario option adds), in order of first appearance; numbers in the shortest
// round-trip form (fjm-sim --json's digits), status ok | aborted | invalid.
void write_csv(std::FILE* f, const Plan& plan, const std::vector<CaseResult>& results);

// The summary table: per case its values (%.6g), iterations run, aborted iterations, the first
// aborted k, J of the last iteration, the least J, and the last iteration's outcome (ok,
// aborted, invalid@kK, interrupted@kK, not run); then the total line (cases, cases with aborted
// iterations, invalid, interrupted, the range of the last J).
std::string summary_table(const Plan& plan, const std::vector<CaseResult>& results);

// The figure: `png` (its data file and script next to it: STEM.dat, STEM.gp). A heat map of the
// final J (log colour scale) over 2 grid keys; otherwise the final J (log y) against each key,
// one panel per key. Aborted final iterations marked. Throws ExitError(kExitGnuplot) when
// gnuplot is missing or fails.
void plot(const std::string& gnuplot, const std::string& png, const Plan& plan,
          const std::vector<CaseResult>& results, int width = 1000, int height = 700);

}  // namespace fjm::sweep

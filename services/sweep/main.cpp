// fjm-sweep: a robustness or tuning study over any numeric scenario key: a grid (--vary) or
// Monte Carlo cases (--random / --spread) around a base scenario, each case run in process as
// fjm-sim runs it, in parallel (--jobs); a CSV per case and iteration, a summary table, a figure.
// The work is in fjm_sweep (common/sweep); this file parses the flags and wires it.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fjm/cli/cli.hpp"
#include "fjm/cli/gnuplot.hpp"
#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/sweep/sweep.hpp"

namespace {

namespace sw = fjm::sweep;

struct Options {
  std::string scenario_path, csv, plot, write_dir;
  std::vector<std::string> vary, spread;
  int random = 0, iterations = 0, jobs = 0, width = 1000, height = 700;
  std::uint64_t seed = 1;
  bool quiet = false, list_keys = false, dry_run = false;
};

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

// SIGINT / SIGTERM: no new case starts, running cases stop after their current iteration, the
// outputs hold what finished, exit 130.
std::atomic<bool>* g_stop = nullptr;
extern "C" void on_signal(int) {
  if (g_stop) g_stop->store(true);
}

File open_out(const std::string& path, const char* flag) {
  File f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw fjm::ExitError(fjm::kExitUsage, std::string(flag) + ": cannot open '" + path + "'");
  return f;
}

void close_out(File& f, const std::string& path, const char* flag) {
  if (std::ferror(f.get()) || std::fclose(f.release()) != 0)
    throw fjm::ExitError(fjm::kExitError, std::string(flag) + ": write to '" + path + "' failed");
}

fjm::Scenario load_base(const std::string& path) {
  try {
    return fjm::load_scenario_file(path);
  } catch (const std::exception& e) {
    throw fjm::ExitError(fjm::kExitUsage, e.what());
  }
}

void print_keys(const sw::ScenarioTemplate& tmpl) {
  for (const sw::KeyInfo& k : tmpl.numeric_keys())
    std::cout << k.key << " = " << sw::value_text(k.base, k.integer)
              << (k.integer ? "  (integer)" : "") << "\n";
}

// Every case, made and validated before anything runs (a bad flag: kExitUsage).
sw::Plan make_plan(const Options& o, const sw::ScenarioTemplate& tmpl) {
  try {
    std::vector<sw::Axis> axes;
    for (const std::string& v : o.vary) axes.push_back(sw::parse_vary(v, tmpl));
    if (o.random > 0) {
      std::vector<sw::Spread> spreads;
      for (const std::string& s : o.spread)
        for (sw::Spread& x : sw::parse_spread(s, tmpl)) spreads.push_back(std::move(x));
      return sw::random_plan(tmpl, spreads, o.random, o.seed, axes);
    }
    if (!o.spread.empty()) throw sw::SweepError("--spread needs --random N");
    if (o.vary.empty())
      throw sw::SweepError("nothing to vary: give --vary KEY=SPEC or --random N --spread KEY=W%");
    return sw::grid_plan(tmpl, axes);
  } catch (const sw::SweepError& e) {
    throw fjm::ExitError(fjm::kExitUsage, e.what());
  }
}

// --dry-run: the cases as CSV.
void print_cases(const sw::Plan& plan) {
  std::cout << "case";
  for (const sw::KeyInfo& k : plan.keys) std::cout << "," << k.key;
  std::cout << "\n";
  for (const sw::Case& c : plan.cases) {
    std::cout << c.id;
    for (std::size_t j = 0; j < c.values.size(); ++j)
      std::cout << "," << sw::value_text(c.values[j], plan.keys[j].integer);
    std::cout << "\n";
  }
}

// --plot's size checked and gnuplot found (before the run); "" without --plot.
std::string plot_program(const Options& o) {
  if (o.plot.empty()) return "";
  if (o.width < 100 || o.height < 100 || o.width > 10000 || o.height > 10000)
    throw fjm::ExitError(fjm::kExitUsage, "--width and --height must be within 100..10000 pixels");
  return fjm::find_gnuplot();
}

// --write-scenarios: DIR/case_NNNNN.yaml per case.
void write_scenarios(const std::string& dir, const sw::Plan& plan) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const sw::Case& c : plan.cases) {
    char name[32];
    std::snprintf(name, sizeof name, "case_%05d.yaml", c.id);
    const std::string path = (std::filesystem::path(dir) / name).string();
    File f = open_out(path, "--write-scenarios");
    std::fputs(fjm::scenario_to_yaml(c.scenario).c_str(), f.get());
    close_out(f, path, "--write-scenarios");
  }
}

// SIGINT / SIGTERM set `stop` while it is installed (the default action again after).
class StopOnSignal {
 public:
  explicit StopOnSignal(std::atomic<bool>& stop) {
    g_stop = &stop;
    set(on_signal);
  }
  ~StopOnSignal() { set(SIG_DFL); }

 private:
  static void set(void (*handler)(int)) {
    struct sigaction sa {};
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
  }
};

// Runs every case on `jobs` threads with a progress line on stderr (a bar on a terminal, a
// line every 5 s otherwise; none with --quiet), interruptible by SIGINT / SIGTERM.
std::vector<sw::CaseResult> run_all(const Options& o, const sw::Plan& plan, int jobs,
                                    sw::Progress& progress) {
  const bool tty = ::isatty(2) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  double last_plain = 0;
  auto report = [&](const sw::Progress& p) {
    if (o.quiet) return;
    const double t = elapsed();
    if (tty) {
      std::fprintf(stderr, "\r\033[Kfjm-sweep: %s", sw::progress_line(p, t, 30).c_str());
    } else if (t - last_plain >= 5.0 && p.iterations_done.load() < p.iterations_total) {
      last_plain = t;
      std::fprintf(stderr, "fjm-sweep: %s\n", sw::progress_line(p, t, 0).c_str());
    }
  };
  std::vector<sw::CaseResult> results;
  {
    const StopOnSignal signals(progress.stop);
    if (!o.quiet)
      std::fprintf(stderr, "fjm-sweep: %zu cases of %s on %d job%s\n", plan.cases.size(),
                   o.scenario_path.c_str(), jobs, jobs == 1 ? "" : "s");
    results = sw::run_cases(plan, jobs, o.iterations, progress, report);
  }
  if (!o.quiet) {
    if (tty) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "fjm-sweep: %zu cases (%ld iterations) in %.2f s on %d job%s\n",
                 plan.cases.size(), progress.iterations_total, elapsed(), jobs, jobs == 1 ? "" : "s");
  }
  return results;
}

// kExitInterrupted after a signal, kExitError when a case stopped on a non-finite number
// (aborts are results, as in fjm-sim).
void check_results(const Options& o, const sw::Plan& plan,
                   const std::vector<sw::CaseResult>& results, bool interrupted) {
  if (interrupted) {
    int done = 0;
    for (const auto& r : results) done += !r.interrupted;
    throw fjm::ExitError(fjm::kExitInterrupted,
                         "interrupted: " + std::to_string(done) + " of " +
                             std::to_string(results.size()) +
                             " cases finished (the summary" + (o.csv.empty() ? "" : " and the CSV") +
                             " hold every iteration that ran)");
  }
  std::string bad;
  int n_bad = 0;
  for (std::size_t c = 0; c < results.size(); ++c)
    if (results[c].invalid) {
      if (n_bad < 5) bad += (n_bad ? "; case " : "case ") + std::to_string(plan.cases[c].id) + ": " +
                            results[c].error;
      ++n_bad;
    }
  if (n_bad)
    throw fjm::ExitError(fjm::kExitError,
                         std::to_string(n_bad) + " of " + std::to_string(results.size()) +
                             " cases invalid (" + bad + (n_bad > 5 ? "; ..." : "") + ")");
}

int run(const Options& o) {
  const sw::ScenarioTemplate tmpl(load_base(o.scenario_path));
  if (o.list_keys) {
    print_keys(tmpl);
    return fjm::kExitOk;
  }
  const sw::Plan plan = make_plan(o, tmpl);
  if (o.dry_run) {
    print_cases(plan);
    return fjm::kExitOk;
  }
  // What could fail after the run fails now: gnuplot, the output files.
  const std::string gnuplot = plot_program(o);
  File csv(nullptr, &std::fclose);
  if (!o.csv.empty()) csv = open_out(o.csv, "--csv");
  if (!o.write_dir.empty()) write_scenarios(o.write_dir, plan);

  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  sw::Progress progress;
  const std::vector<sw::CaseResult> results = run_all(o, plan, jobs, progress);
  const bool interrupted = progress.stop.load();
  if (csv) {
    sw::write_csv(csv.get(), plan, results);
    close_out(csv, o.csv, "--csv");
  }
  std::cout << sw::summary_table(plan, results) << std::flush;
  if (!o.plot.empty() && !interrupted) sw::plot(gnuplot, o.plot, plan, results, o.width, o.height);
  check_results(o, plan, results, interrupted);
  return fjm::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-sweep: a robustness or tuning study around a base scenario. Runs a grid (--vary) or\n"
      "Monte Carlo cases (--random N --spread ...) of any numeric scenario key, each case in\n"
      "process exactly as fjm-sim runs it, in parallel (--jobs); prints a summary table per\n"
      "case, writes a CSV per case and iteration (--csv) and a figure (--plot, gnuplot).\n"
      "Keys are dotted paths of the scenario file (plant.M, model.K, controller.kc,\n"
      "controller.lambda[1], plant.initial_state[0], reference.terms[0].amplitude, ...):\n"
      "--list-keys lists every one of the base with its value. A case is the base's canonical\n"
      "dump (every key explicit) with its values set: varying plant.* leaves the controller's\n"
      "model (model.*) at the base's values, a model-error study; --vary plant.M,model.M=...\n"
      "moves both."};
  Options o;
  app.add_option("scenario", o.scenario_path, "Base scenario YAML file")->required();
  app.add_option("--vary", o.vary,
                 "KEY=START:STOP:COUNT (COUNT values, ends included), KEY=-10%:+10%:COUNT "
                 "(relative to the base value), KEY=V1,V2,... or KEY=-5%,0%,+5%; KEY,KEY,...=SPEC "
                 "moves several keys together; repeat for a grid (cartesian product, the last "
                 "--vary fastest)")
      ->allow_extra_args(false)
      ->take_all();
  app.add_option("--random", o.random,
                 "N Monte Carlo cases (with --spread); with --vary: N at every grid point, the "
                 "same N draws at each (common random numbers)")
      ->check(CLI::Range(1, sw::kMaxCases));
  app.add_option("--spread", o.spread,
                 "KEY[,KEY...]=W%: uniform within base * (1 +- W/100); KEY[,KEY...]=W: "
                 "base +- W (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  app.add_option("--seed", o.seed, "Seed of --random (default 1): case i depends on (seed, i) only");
  app.add_option("--iterations", o.iterations,
                 "Run iterations 0..N-1 of every case (default: its timing.iterations)")
      ->check(CLI::PositiveNumber);
  app.add_option("-j,--jobs", o.jobs, "Cases run at once (default: the hardware threads)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--csv", o.csv,
                 "Write one row per case and iteration: case,<keys>,k,J,violated,abort_tick,"
                 "delta_T,theta_T_norm,status,<other figures>");
  app.add_option("--plot", o.plot,
                 "Write a PNG (gnuplot): heat map of the last iteration's J over 2 grid keys, "
                 "else J against each key (its .dat and .gp are kept next to it)");
  app.add_option("--width", o.width, "--plot width in pixels (default 1000)");
  app.add_option("--height", o.height, "--plot height in pixels (default 700)");
  app.add_option("--write-scenarios", o.write_dir,
                 "Write each case's scenario as DIR/case_NNNNN.yaml (run one with fjm-sim)");
  app.add_flag("--list-keys", o.list_keys, "List the base scenario's numeric keys and exit");
  app.add_flag("--dry-run", o.dry_run, "Make and validate the cases, print them as CSV, run nothing");
  app.add_flag("-q,--quiet", o.quiet, "No progress on stderr");
  fjm::add_exit_code_footer(app);
  app.footer(std::string(
                 "Examples:\n"
                 "  fjm-sweep robust_m1.yaml --vary plant.M=1.8:2.2:9 --csv m.csv --plot m.png\n"
                 "  fjm-sweep BASE.yaml --vary plant.M=-10%:+10%:5 --vary plant.K=-10%:+10%:5 --plot mk.png\n"
                 "  fjm-sweep BASE.yaml --vary controller.kc=0.05,0.07,0.1 --iterations 20\n"
                 "  fjm-sweep BASE.yaml --random 50 --spread plant.M,plant.K,plant.I=15% --seed 7 --csv mc.csv\n"
                 "  fjm-sweep BASE.yaml --vary controller.kc=0.05,0.07 --random 20 --spread plant.M=5%\n"
                 "  fjm-sweep BASE.yaml --list-keys\n"
                 "Numbers in the CSV are the shortest decimals that read back as the same double\n"
                 "(fjm-sim --json's digits). Exit 0 when every case ran (aborted iterations are\n"
                 "results); 1 when a case stopped on a non-finite number (every output written);\n"
                 "2 for a bad key, range or case (before anything runs); 11 gnuplot missing;\n"
                 "130 on SIGINT / SIGTERM (running cases stop after their iteration, the summary\n"
                 "and the CSV hold every iteration that ran, no figure).\n\n") +
             app.get_footer());
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("fjm-sweep: error: ") + e.what() + " (see --help)\n";
  });
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return fjm::guarded_main("fjm-sweep", [&] { return run(o); });
}

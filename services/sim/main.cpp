// fjm-sim: runs a scenario in one process (plant and controller objects of the core library,
// driven tick by tick exactly as the distributed services drive them).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include "fjm/report.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/simulator.hpp"

namespace {

std::set<int> parse_int_list(const std::string& s) {
  std::set<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t pos = 0;
    int v = std::stoi(item, &pos);
    if (pos != item.size() || v < 0) throw std::invalid_argument(item);
    out.insert(v);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-sim: run an fjm-ailc scenario in process (plant + controller in one process).\n"
      "Prints one row per iteration (k, J, max |e1| after Ts, violated, delta_hat(T));\n"
      "--json prints the golden-format JSON lines instead."};
  std::string scenario_path, trace_path, trace_iters;
  int iterations = 0, trace_every = 1;
  bool json = false, quiet = false;
  app.add_option("scenario", scenario_path, "Scenario YAML file")->required();
  app.add_flag("--json", json, "One JSON object per iteration (the golden files' fields)");
  app.add_option("--iterations", iterations, "Override timing.iterations")
      ->check(CLI::PositiveNumber);
  app.add_option("--trace", trace_path,
                 "Write a per-tick CSV (t, y_d, x1, e1, e_r, eps1, lower, upper, u, sat(u))");
  app.add_option("--trace-iterations", trace_iters,
                 "Comma-separated iterations to trace (default: all)");
  app.add_option("--trace-every", trace_every, "Write every M-th tick to the trace (default 1)")
      ->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", quiet, "No progress on stderr");
  CLI11_PARSE(app, argc, argv);

  fjm::Scenario sc;
  try {
    sc = fjm::load_scenario_file(scenario_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fjm-sim: %s\n", e.what());
    return 2;
  }
  if (iterations > 0) sc.timing.iterations = iterations;

  std::set<int> traced;
  bool trace_all = trace_iters.empty();
  if (!trace_iters.empty()) {
    try {
      traced = parse_int_list(trace_iters);
    } catch (const std::exception&) {
      std::fprintf(stderr, "fjm-sim: --trace-iterations: expected a list like 0,6 (got '%s')\n",
                   trace_iters.c_str());
      return 2;
    }
  }
  std::ofstream trace;
  if (!trace_path.empty()) {
    trace.open(trace_path);
    if (!trace) {
      std::fprintf(stderr, "fjm-sim: --trace: cannot open '%s' for writing\n", trace_path.c_str());
      return 2;
    }
    trace << "iteration,tick,t,y_d,x1,e1,e_r,eps1,lower,upper,u,u_sat\n";
  }

  fjm::Simulator sim(sc);
  if (!json) std::cout << fjm::table_header() << "\n" << std::flush;
  const int n = sc.timing.ticks();
  for (int k = 0; k < sc.timing.iterations; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    fjm::Simulator::TickCallback cb;
    const bool tr = trace.is_open() && (trace_all || traced.count(k));
    char line[512];
    if (tr) {
      cb = [&](const fjm::TrackingSample& s) {
        if (s.tick % trace_every != 0 && s.tick != n) return;
        std::snprintf(line, sizeof line,
                      "%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k,
                      s.tick, s.t, s.y_d, s.x1, s.e1, s.e_r, s.eps1, s.lower, s.upper, s.u,
                      s.u_sat);
        trace << line;
      };
    }
    const fjm::IterationFigures f = sim.run_iteration(k, cb);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << (json ? fjm::figures_to_json(f) : fjm::table_row(f)) << "\n" << std::flush;
    if (!quiet)
      std::fprintf(stderr, "fjm-sim: iteration %d/%d done in %.2f s (%d ticks)\n", k + 1,
                   sc.timing.iterations, wall, n + 1);
  }
  if (trace.is_open()) {
    trace.close();
    if (!trace) {
      std::fprintf(stderr, "fjm-sim: --trace: write to '%s' failed\n", trace_path.c_str());
      return 1;
    }
  }
  return 0;
}

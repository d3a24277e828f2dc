// fjm-arm-study: the arm's robustness and endurance studies, printed as Markdown tables.
//   fjm-arm-study mass-error SCENARIO [--random N --seed S]   link masses and payload off by +-10%
//   fjm-arm-study long SCENARIO [--iterations N]               a fixed reference for N iterations
// The controller keeps the scenario's nominal model; the plant's masses change.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fjm/scenario_io/scenario_io.hpp"

namespace {

struct Outcome {
  int first_abort = -1, aborts_after_0 = 0, saturated = 0;
  std::vector<double> J0, J9;
};

Outcome run(const fjm::ArmScenario& s, int iterations) {
  fjm::ArmSimulator sim(s);
  Outcome o;
  for (int k = 0; k < iterations; ++k) {
    const fjm::ArmFigures f = sim.run_iteration(k);
    if (f.abort_tick >= 0 && o.first_abort < 0) o.first_abort = k;
    if (f.abort_tick >= 0 && k > 0) ++o.aborts_after_0;
    std::vector<double> J;
    for (const auto& j : f.joints) {
      J.push_back(j.J);
      o.saturated += j.saturated_ticks;
    }
    if (k == 0) o.J0 = J;
    o.J9 = J;
  }
  return o;
}

std::string list(const std::vector<double>& v) {
  std::string s;
  char buf[32];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%s%.2e", s.empty() ? "" : ", ", x);
    s += buf;
  }
  return s;
}

// The plant with link i's mass scaled (i = n: a payload at the last link's tip of `scale` - 1
// times that link's mass: its mass, centre of mass and inertia about the joint change).
fjm::ArmScenario with_mass(fjm::ArmScenario s, int i, double scale) {
  fjm::ArmParams& p = s.plant;
  if (i < p.n()) {
    fjm::Link& L = p.links[std::size_t(i)];
    L.m *= scale;
    L.I *= scale;
  } else {
    fjm::Link& L = p.links.back();
    const double mp = (scale - 1) * L.m;
    const double m = L.m + mp;
    L.lc = (L.m * L.lc + mp * L.l) / m;
    L.I += mp * L.l * L.l;
    L.m = m;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fjm-arm-study: robustness and endurance studies of an arm scenario (Markdown tables)"};
  app.require_subcommand(1);
  std::string path;
  int random = 30, iterations = 10, long_iterations = 1000;
  unsigned seed = 1;
  auto* me = app.add_subcommand("mass-error", "link masses and payload off by +-10%, one at a time, then random plants");
  me->add_option("scenario", path, "Arm scenario file")->required();
  me->add_option("--random", random, "Random plants (every mass uniform in +-10%)");
  me->add_option("--seed", seed, "Seed of the random plants");
  me->add_option("--iterations", iterations, "Iterations per plant");
  bool adapt = false, last_completed = false;
  double bounds_scale = 1;
  me->add_option("--bounds-scale", bounds_scale, "Scale every joint's torque bounds (default 1)");
  me->add_flag("--last-completed", last_completed, "controller.on_abort: last_completed");
  bool no_adapt = false;
  me->add_flag("--no-model-adaptation", no_adapt,
               "Remove controller.model_adaptation and set on_abort: hold (the nominal model)");
  me->add_flag("--model-adaptation", adapt,
               "Add controller.model_adaptation with its defaults when the scenario has none");
  auto* lg = app.add_subcommand("long", "a fixed reference (no growth per iteration) for many iterations");
  lg->add_option("scenario", path, "Arm scenario file")->required();
  lg->add_option("--iterations", long_iterations, "Iterations (default 1000)");
  CLI11_PARSE(app, argc, argv);
  fjm::ArmScenario base = fjm::load_arm_scenario_file(path);
  if (adapt && !base.controller.model_adaptation) base.controller.model_adaptation = fjm::ModelAdaptation{};
  if (last_completed) base.controller.on_abort = fjm::OnAbort::LastCompleted;
  if (no_adapt) {
    base.controller.model_adaptation.reset();
    base.controller.on_abort = fjm::OnAbort::Hold;
  }
  for (fjm::Link& L : base.plant.links) {
    L.u_min *= bounds_scale;
    L.u_max *= bounds_scale;
  }
  const int n = base.n();
  if (me->parsed()) {
    const Outcome nominal = run(base, iterations);
    std::printf("| plant | first abort | aborts k >= 1 | saturated ticks | J(0) | J(%d) | J(%d) / nominal J(%d), max |\n|---|---|---|---|---|---|---|\n",
                iterations - 1, iterations - 1, iterations - 1);
    const auto row = [&](const std::string& name, const Outcome& o) {
      double ratio = 0;
      for (std::size_t j = 0; j < o.J9.size(); ++j) ratio = std::max(ratio, o.J9[j] / nominal.J9[j]);
      std::printf("| %s | %s | %d | %d | %s | %s | %.2f |\n", name.c_str(),
                  o.first_abort < 0 ? "none" : std::to_string(o.first_abort).c_str(), o.aborts_after_0,
                  o.saturated, list(o.J0).c_str(), list(o.J9).c_str(), ratio);
      std::fflush(stdout);
    };
    row("nominal", nominal);
    for (int i = 0; i <= n; ++i)
      for (double sc : {0.9, 1.1}) {
        if (i == n && sc < 1) continue;  // a payload is added, never removed
        const std::string name = (i < n ? "m_" + std::to_string(i + 1) : std::string("payload")) +
                                 (sc > 1 ? " +10%" : " -10%");
        row(name, run(with_mass(base, i, sc), iterations));
      }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.9, 1.1);
    int clean = 0, held = 0, within2 = 0;
    double worst = 0;
    std::vector<double> ratios;
    for (int r = 0; r < random; ++r) {
      fjm::ArmScenario s = base;
      for (int i = 0; i < n; ++i) s = with_mass(s, i, u(rng));
      const Outcome o = run(s, iterations);
      if (o.first_abort < 0) ++clean;
      if (o.aborts_after_0 == 0) ++held;
      double r9 = 0;
      for (std::size_t j = 0; j < o.J9.size(); ++j) r9 = std::max(r9, o.J9[j] / nominal.J9[j]);
      worst = std::max(worst, r9);
      ratios.push_back(r9);
      if (r9 <= 2) ++within2;
    }
    std::sort(ratios.begin(), ratios.end());
    const double median = ratios.empty() ? 0 : ratios[ratios.size() / 2];
    std::printf("\n%d random plants (seed %u, every link mass uniform in +-10%%): %d without an abort, "
                "%d without an abort from k = 1 on; max_i J_i(%d) / nominal: median %.2f, worst %.2f, "
                "<= 2 on %d\n",
                random, seed, clean, held, iterations - 1, median, worst, within2);
    return 0;
  }
  iterations = long_iterations;
  fjm::ArmScenario s = base;
  for (auto& r : s.reference)
    for (auto& t : r.terms) t.amplitude_per_iteration = t.frequency_per_iteration = 0;
  fjm::ArmSimulator sim(s);
  std::vector<double> J10(std::size_t(n), 0), Jmax_after(std::size_t(n), 0), dmax(std::size_t(n), 0),
      thmax(std::size_t(n), 0);
  int aborts = 0;
  std::printf("| k | J per joint | delta_hat(T) per joint | max |theta_hat(T)| per joint |\n|---|---|---|---|\n");
  for (int k = 0; k < iterations; ++k) {
    const fjm::ArmFigures f = sim.run_iteration(k);
    if (f.abort_tick >= 0) ++aborts;
    std::vector<double> J, d, th;
    for (int j = 0; j < n; ++j) {
      const auto& g = f.joints[std::size_t(j)];
      J.push_back(g.J);
      d.push_back(g.delta_T);
      double m = 0;
      for (double x : g.theta_T) m = std::max(m, std::fabs(x));
      th.push_back(m);
      if (k == 10) J10[std::size_t(j)] = g.J;
      if (k > 10) Jmax_after[std::size_t(j)] = std::max(Jmax_after[std::size_t(j)], g.J);
      dmax[std::size_t(j)] = std::max(dmax[std::size_t(j)], g.delta_T);
      thmax[std::size_t(j)] = std::max(thmax[std::size_t(j)], m);
    }
    if (k < 3 || k == 10 || (k + 1) % 100 == 0)
      std::printf("| %d | %s | %s | %s |\n", k, list(J).c_str(), list(d).c_str(), list(th).c_str());
    std::fflush(stdout);
  }
  std::vector<double> ratio;
  for (int j = 0; j < n; ++j) ratio.push_back(Jmax_after[std::size_t(j)] / J10[std::size_t(j)]);
  std::printf("\n%d iterations: %d aborts; max J(k > 10) / J(10) per joint: %s; max delta_hat(T): %s; max |theta_hat(T)|: %s\n",
              iterations, aborts, list(ratio).c_str(), list(dmax).c_str(), list(thmax).c_str());
  return 0;
}

// ns per tick of the in-process simulator (controller step + plant RK4 step) for each law on the
// paper scenario (dt = 0.2 ms, T = 6 s: 30 001 ticks per iteration), plus the fuzzy basis alone.
//   fjm-bench-core --benchmark_format=json
#include <benchmark/benchmark.h>

#include <cmath>

#include "../arm/arm_cases.hpp"
#include "fjm/core/arm_controller.hpp"
#include "fjm/core/fuzzy.hpp"
#include "fjm/core/sensor.hpp"
#include "fjm/core/simulator.hpp"

namespace {

fjm::Scenario paper(fjm::Method m) {
  fjm::Scenario s;
  s.name = "bench";
  s.plant = {{2.0, 1.0, 10.0, 0.5, 2.0, 9.8}, -8.0, 20.0, {0.5, -0.02, 1.45, -0.05}, std::nullopt, std::nullopt};
  s.model = {2.0, 1.0, 10.0, 0.5, 2.0, 9.8};
  s.reference.terms.push_back({0.5, 0.01 / 7, 1.0, 0.01 / 7, 0.0});
  s.reference.terms.push_back({0.2, 0.0, 1.0, 0.0, 1.5707963267948966});
  s.timing = {6.0, 0.0002, 0.9, 7};
  auto& c = s.controller;
  c.method = m;
  c.iota = 12;
  c.kc = 0.07;
  if (m == fjm::Method::M1) {
    c.c1 = 2; c.lambda = {1, 2, 2}; c.zeta = 0.9; c.eta = 10; c.alpha = 0.9; c.beta = 2;
  } else {
    c.c1 = 5; c.lambda = {5, 5, 2}; c.zeta = 0.96; c.eta = m == fjm::Method::M2 ? 10 : 20;
    c.alpha = 0.9; c.beta = 2;
  }
  return s;
}

// One benchmark iteration = one full trial iteration of s (its 7 iterations in turn); the learning
// carries over, as in a run. ns_per_tick = time / (iterations * ticks), in ns.
void time_iterations(benchmark::State& state, const fjm::Scenario& s) {
  fjm::Simulator sim(s);
  int k = 0;
  const int ticks = s.timing.ticks() + 1;
  for (auto _ : state) {
    auto f = sim.run_iteration(k++ % 7);
    benchmark::DoNotOptimize(f);
  }
  state.counters["ns_per_tick"] = benchmark::Counter(
      ticks * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Tick(benchmark::State& state, fjm::Method m) { time_iterations(state, paper(m)); }
BENCHMARK_CAPTURE(BM_Tick, M1, fjm::Method::M1)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Tick, M2, fjm::Method::M2)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Tick, M3, fjm::Method::M3)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// M1 with plant.measurement (20-bit angles, velocity noise 1e-4 rad/s): the sensor model's cost
// is the difference to BM_Tick/M1 (the same run, same binary).
void BM_TickSensors(benchmark::State& state, fjm::VelocitySource v) {
  fjm::Scenario s = paper(fjm::Method::M1);
  fjm::Measurement m;
  m.angle_resolution = 2.0 * M_PI / 1048576.0;
  m.noise_std = {0.0, 1e-4, 0.0, 1e-4};
  m.seed = 1;
  m.velocity = v;
  s.plant.measurement = m;
  time_iterations(state, s);
}
BENCHMARK_CAPTURE(BM_TickSensors, M1_measured, fjm::VelocitySource::Measured)
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_TickSensors, M1_difference, fjm::VelocitySource::Difference)
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The sensor model alone: one measure() (quantise 2 angles, 2 Box-Muller pairs).
void BM_Sensor(benchmark::State& state) {
  fjm::Measurement m;
  m.angle_resolution = 2.0 * M_PI / 1048576.0;
  m.noise_std = {1e-6, 1e-4, 1e-6, 1e-4};
  fjm::Sensor sensor(m, 2e-4);
  fjm::State x{0.5, -0.02, 1.45, -0.05};
  int i = 0;
  for (auto _ : state) {
    auto y = sensor.measure(0, i++, x);
    benchmark::DoNotOptimize(y);
    x[0] += 1e-9;
  }
}
BENCHMARK(BM_Sensor);

// M1 with the lasting-learning options (deploy/docs/learning.md): `bounds` (delta_max,
// theta_max, theta_leakage_perp on the paper's mixed law) and `robust` (the recommended settings
// of deploy/scenarios/lasting_m1.yaml: direct form with its Q filter, fuzzy_width 0.3, the bounds,
// on_abort last_completed). Same task as BM_Tick/M1: ns_per_tick compares directly.
void BM_TickOptions(benchmark::State& state, bool direct) {
  fjm::Scenario s = paper(fjm::Method::M1);
  auto& c = s.controller;
  c.delta_max = 20;
  c.theta_max = 50;
  c.theta_leakage_perp = 1.0;
  if (direct) {
    c.learning_form = fjm::LearningForm::Direct;
    c.q_filter_tau = 0.01;
    c.fuzzy_width = 0.3;
    c.on_abort = fjm::OnAbort::LastCompleted;
  }
  time_iterations(state, s);
}
BENCHMARK_CAPTURE(BM_TickOptions, M1_bounds, false)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_TickOptions, M1_robust, true)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Basis(benchmark::State& state, bool fast) {
  const fjm::FuzzyBasis b;
  fjm::State x{0.5, -0.02, 1.45, -0.05};
  for (auto _ : state) {
    auto p = fast ? b(x) : b.reference(x);
    benchmark::DoNotOptimize(p);
    x[0] += 1e-9;
  }
}
BENCHMARK_CAPTURE(BM_Basis, fast, true);
BENCHMARK_CAPTURE(BM_Basis, formulas, false);

}  // namespace

// The arm (fjm/core/arm_controller.hpp) with n links on the test arms' scenario: controller tick
// and plant RK4 step, without and with model adaptation. BM_ArmTick/1 is the paper's link and
// gains through the arm's code (compare BM_Tick/M1: what the single-joint path's specialisation
// gains). ns per evaluated tick (the 6-link test arm aborts early in every iteration).
void arm_ticks(benchmark::State& state, bool adaptive) {
  const int n = int(state.range(0));
  fjm::ArmScenario s = fjm::testing::arm_scenario(n, 7);
  if (n == 1) {
    s = fjm::to_arm(paper(fjm::Method::M1));
    if (adaptive) s.controller.model_adaptation = fjm::ModelAdaptation{};
  } else if (!adaptive) {
    s.controller.model_adaptation.reset();
  }
  fjm::ArmSimulator sim(s);
  int k = 0;
  double ticks = 0;
  for (auto _ : state) {
    auto f = sim.run_iteration(k++ % 7, [&](int, const fjm::ArmState&, const fjm::ArmTick&) { ticks += 1; });
    benchmark::DoNotOptimize(f);
  }
  state.counters["ns_per_tick"] =
      benchmark::Counter(ticks * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_ArmTick(benchmark::State& state) { arm_ticks(state, false); }
void BM_ArmTickAdaptive(benchmark::State& state) { arm_ticks(state, true); }
BENCHMARK(BM_ArmTick)->Arg(1)->Arg(2)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ArmTickAdaptive)->Arg(1)->Arg(2)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->MinTime(2.0);

BENCHMARK_MAIN();

// Issue 9, model error: the model identifier (fjm/identifier.hpp) and controller.model_adaptation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fjm/controller.hpp"
#include "fjm/identifier.hpp"
#include "fjm/plant.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/simulator.hpp"

namespace {

using fjm::ModelAdaptation;
using fjm::ModelIdentifier;

// The paper's M1 scenario (kc 0.07) with the nominal model written out, the plant's M and K
// scaled, and an optional model_adaptation block.
std::string scenario_text(double M, double K, const std::string& adaptation, int iterations = 3,
                          double T = 6.0) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"(name: ident
plant: {M: %.17g, L: 1.0, K: %.17g, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,
        initial_state: [0.5, -0.02, 1.45, -0.05]}
model: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8}
reference:
  terms:
    - {amplitude: 0.5, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,
       frequency_per_iteration: 0.0014285714285714286}
    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
timing: {T: %.17g, dt: 0.0002, Ts: 0.9, iterations: %d}
controller:
  method: M1
  c1: 2.0
  lambda: [1.0, 2.0, 2.0]
  iota: 12.0
  zeta: 0.9
  eta: 10.0
  alpha: 0.9
  beta: 2.0
  kc: 0.07
%s)",
                M, K, T, iterations, adaptation.c_str());
  return buf;
}

// An open-loop experiment on the true plant: u(t) a sum of sines around the torque that holds
// x(0); the identifier sees the (optionally quantised, noisy) measured state.
struct Experiment {
  double a, b;  // true K/I, MgL/I
  std::vector<double> est;
};

Experiment identify_open_loop(double M, double K, double seconds, double angle_resolution,
                              double noise_std, const ModelAdaptation& p = {}) {
  fjm::PlantParams pp;
  pp.M = M; pp.L = 1.0; pp.K = K; pp.I = 0.5; pp.J = 2.0; pp.g = 9.8;
  pp.u_min = -8; pp.u_max = 20;
  const double dt = 2e-4;
  fjm::PlantSimulator plant(pp, dt);
  plant.reset({0.5, 0.0, 0.5 + pp.MgL_over_I() * std::sin(0.5) / pp.K_over_I(), 0.0});
  ModelIdentifier id(p, 10.0 / 0.5, 2.0 * 9.8 * 1.0 / 0.5, dt);
  id.begin_iteration(nullptr);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const int n = int(seconds / dt);
  const double u0 = pp.MgL_over_I() * std::sin(0.5) * pp.I;  // holds the link (gravity torque)
  for (int i = 0; i <= n; ++i) {
    fjm::State x = plant.state();
    if (angle_resolution > 0) {
      x[0] = angle_resolution * std::round(x[0] / angle_resolution);
      x[2] = angle_resolution * std::round(x[2] / angle_resolution);
    }
    for (double& v : x) v += noise_std * n01(rng);
    id.observe(i, x[0], x[0] - x[2], std::sin(x[0]));
    const double t = i * dt;
    plant.step(u0 + 3.0 * std::sin(2.0 * t) + 2.0 * std::sin(7.3 * t + 1.0));
  }
  return {pp.K_over_I(), pp.MgL_over_I(), id.state()};
}

TEST(Identifier, ConvergesOpenLoopPerfectSensors) {
  const Experiment e = identify_open_loop(2.2, 9.0, 6.0, 0, 0);
  std::printf("a %.9g (true %.9g)  b %.9g (true %.9g)\n", e.est[0], e.a, e.est[1], e.b);
  EXPECT_NEAR(e.est[0], e.a, 1e-4 * e.a);
  EXPECT_NEAR(e.est[1], e.b, 1e-4 * e.b);
}

TEST(Identifier, SimulatorCarriesTheModel) {
  const fjm::Scenario sc = fjm::parse_scenario(scenario_text(2.2, 9.0, "  model_adaptation: {}\n", 6));
  fjm::Simulator sim(sc);
  const double a = 9.0 / 0.5, b = 2.2 * 9.8 / 0.5;
  for (int k = 0; k < 6; ++k) {
    const fjm::IterationFigures f = sim.run_iteration(k);
    const auto& m = sim.previous()->model;
    ASSERT_EQ(m.size(), 5u);
    std::printf("k %d J %.4g abort %d  a %.6g (%.6g) b %.6g (%.6g)\n", k, f.J, f.abort_tick, m[0], a, m[1], b);
  }
}

}  // namespace

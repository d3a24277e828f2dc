// Prints the per-iteration figures of the test arms (a development probe, not a test).
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "arm_cases.hpp"

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 2;
  const int iters = argc > 2 ? std::atoi(argv[2]) : 10;
  const double kc = argc > 3 ? std::atof(argv[3]) : 0.07;
  fjm::ArmScenario s = fjm::testing::arm_scenario(n, iters, kc);
  const auto env = [](const char* k, double d) { const char* v = std::getenv(k); return v ? std::atof(v) : d; };
  s.controller.c1 = env("C1", s.controller.c1);
  s.controller.beta = env("BETA", s.controller.beta);
  s.controller.eta = env("ETA", s.controller.eta);
  s.controller.iota = env("IOTA", s.controller.iota);
  s.controller.alpha = env("ALPHA", s.controller.alpha);
  s.controller.zeta = env("ZETA", s.controller.zeta);
  s.controller.lambda = {env("L1", 1), env("L2", 2), env("L3", 2)};
  s.controller.delta_max = env("DMAX", s.controller.delta_max);
  s.channel_gain = env("GAIN", s.channel_gain);
  s.timing.Ts = env("TS", s.timing.Ts);
  if (env("FIXED", 0) > 0) for (auto& r : s.reference) for (auto& t : r.terms) t.amplitude_per_iteration = t.frequency_per_iteration = 0;
  fjm::validate(s);
  fjm::ArmSimulator sim(s);
  for (int k = 0; k < iters; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const fjm::ArmFigures f = sim.run_iteration(k);
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / (s.timing.ticks() + 1);
    std::printf("k %d abort %d joint %d  %.0f ns/tick", k, f.abort_tick, f.abort_joint, ns);
    for (const auto& j : f.joints) std::printf(" | J %.3e sat %d delta %.3f", j.J, j.saturated_ticks, j.delta_T);
    std::printf("\n");
  }
}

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

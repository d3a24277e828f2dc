#include <cmath>
#include <cstdint>

#include "fjm/core/fastmath.hpp"
#include "fjm/core/plant.hpp"

namespace fjm {

namespace {
// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed, portable generator. The stream of
// iteration k is seeded from (seed, k) alone, so a resumed run draws the same offsets.
struct SplitMix64 {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in (0, 1]: 53 random bits.
  double uniform() { return (double(next() >> 11) + 1.0) * 0x1.0p-53; }
};
}  // namespace

State initial_state_for_iteration(const PlantParams& p, int k) {
  State x = p.initial_state;
  if (!p.initial_drift) return x;
  SplitMix64 base{p.initial_drift->seed};
  SplitMix64 g{base.next() ^ (std::uint64_t(std::uint32_t(k)) * 0xD1B54A32D192ED03ull)};
  // Box-Muller: two uniforms give two independent N(0, 1).
  for (int j = 0; j < 4; j += 2) {
    const double r = std::sqrt(-2.0 * fm::log(g.uniform()));
    const fm::SinCosPair a = fm::sincos(2.0 * M_PI * g.uniform());
    x[j] += p.initial_drift->std[j] * r * a.cos;
    x[j + 1] += p.initial_drift->std[j + 1] * r * a.sin;
  }
  return x;
}

}  // namespace fjm

// The sensor model of plant.measurement (see fjm/core/sensor.hpp). Pure core: standard library only.
#include "fjm/core/sensor.hpp"

#include <cmath>
#include <cstdint>

#include "fjm/core/fastmath.hpp"

namespace fjm {

namespace {

constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;

// SplitMix64's output function (Steele, Lea, Flood 2014): a bijective, well-mixing 64-bit hash.
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

double quantise(double q, double R) { return R > 0 ? R * std::round(q / R) : q; }

NormalPair measurement_normals(std::uint64_t seed, int k, int tick, int pair) {
  // The key of (seed, k, tick, pair): one hash round per coordinate; then the SplitMix64 stream
  // started at that key gives the uniforms of Marsaglia's polar form of Box-Muller (no sin/cos:
  // a point (u, v) uniform in the unit disc, accepted with probability pi/4; the j-th attempt
  // uses the stream's outputs 2j + 1 and 2j + 2, so the draw depends on the key alone).
  std::uint64_t h = mix64(seed + kGolden);
  h = mix64(h ^ (std::uint64_t(std::uint32_t(k)) * 0xD1B54A32D192ED03ull + 1));
  h = mix64(h ^ ((std::uint64_t(std::uint32_t(tick)) << 1 | std::uint64_t(pair & 1)) *
                     0xAEF17502108EF2D9ull + 1));
  for (std::uint64_t j = 1;; j += 2) {
    // 53-bit uniforms in [-1, 1): (m + 0.5) 2^-52 - 1 is never exactly 0 or -1.
    const double u = (double(mix64(h + j * kGolden) >> 11) + 0.5) * 0x1.0p-52 - 1.0;
    const double v = (double(mix64(h + (j + 1) * kGolden) >> 11) + 0.5) * 0x1.0p-52 - 1.0;
    const double r2 = u * u + v * v;
    if (r2 >= 1.0 || r2 == 0.0) continue;
    const double f = std::sqrt(-2.0 * fm::log(r2) / r2);
    return {u * f, v * f};
  }
}

double measurement_normal(std::uint64_t seed, int k, int tick, int component) {
  // Pair 0: the angles (components 0 and 2), pair 1: the velocities (1 and 3).
  const NormalPair p = measurement_normals(seed, k, tick, component & 1);
  return component < 2 ? p.first : p.second;
}

Sensor::Sensor(const std::optional<Measurement>& m, double dt) : active_(m.has_value()), dt_(dt) {
  if (!m) return;
  m_ = *m;
  difference_ = m_.velocity == VelocitySource::Difference;
  noise_[0] = m_.noise_std[0] != 0 || m_.noise_std[2] != 0;  // the angles' pair
  noise_[1] = m_.noise_std[1] != 0 || m_.noise_std[3] != 0;  // the velocities' pair
}

State Sensor::measure(int k, int tick, const State& x) {
  if (!active_) return x;
  const double R = m_.angle_resolution;
  const double q1 = quantise(x[0], R), q2 = quantise(x[2], R);
  State y{q1, x[1], q2, x[3]};
  if (difference_) {
    if (tick == 0 || k != last_k_ || tick != last_tick_ + 1) {
      // Tick 0 (or a restart): the extrapolated previous angle q(0) - dt q'(0).
      prev_q1_ = quantise(x[0] - dt_ * x[1], R);
      prev_q2_ = quantise(x[2] - dt_ * x[3], R);
    }
    y[1] = (q1 - prev_q1_) / dt_;
    y[3] = (q2 - prev_q2_) / dt_;
    prev_q1_ = q1;
    prev_q2_ = q2;
    last_k_ = k;
    last_tick_ = tick;
  }
  // Pair p serves components p (q1 or q1') and p + 2 (q2 or q2'); a pair whose two std are 0
  // draws nothing (a draw depends on its coordinates alone). Encoders: velocity noise only costs
  // one Box-Muller a tick.
  for (int p = 0; p < 2; ++p) {
    if (!noise_[p]) continue;
    const NormalPair z = measurement_normals(m_.seed, k, tick, p);
    y[std::size_t(p)] += m_.noise_std[std::size_t(p)] * z.first;
    y[std::size_t(p + 2)] += m_.noise_std[std::size_t(p + 2)] * z.second;
  }
  return y;
}

}  // namespace fjm

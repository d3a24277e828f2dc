// The zero-phase low-pass Q filter of the direct learning form (controller.learning_form: direct):
// a first-order low-pass run forward, then backward, over a stored trajectory (an option beyond
// the paper; deploy/docs/learning.md).
//
//   a = 1 - exp(-dt / tau)
//   forward:   y_0 = x_0,  y_i = y_{i-1} + a (x_i - y_{i-1}),   i = 1..n
//   backward:  q_n = y_n,  q_i = q_{i+1} + a (y_i - q_{i+1}),   i = n-1..0
//
// Each pass is the exact discretisation (zero-order hold) of tau y' = x - y; the pair has the
// squared magnitude and no phase: |Q(jw)| = 1 / (1 + (w tau)^2) away from the ends, unit DC gain
// (a constant trajectory comes back exactly), a non-negative impulse response that sums to 1 (so
// Q maps a trajectory inside a convex set, such as the ball ||theta||_2 <= R, into it). Starting
// each pass from its first input keeps a constant exact at both ends. Pure, deterministic: the same
// input gives the same bits (the in-process and the distributed run filter the same stored prev).
#pragma once

#include <cstddef>

namespace fjm {

// out[i * width + j] = Q[in[. * width + j]](t_i) for i = 0..count-1 and every column j (row-major,
// `width` values per sample). out may equal in. tau > 0, dt > 0.
void zero_phase_lowpass(const double* in, double* out, std::size_t count, int width, double dt,
                        double tau);

}  // namespace fjm

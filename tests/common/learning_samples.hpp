// Deterministic learning samples and iteration figures for the learning memory's tests (the
// node's and the service's): the same numbers in every test that commits an iteration.
#pragma once

#include <cmath>
#include <cstddef>

#include "fjm/core/controller.hpp"
#include "fjm/core/learning_trajectory.hpp"

namespace fjm::testing {

// Iteration k's n + 1 learning samples: smooth values that differ per k, with the bit-exact
// awkward ones (-0.0, a whole number) that the store must keep.
inline LearningTrajectory learning_samples(int k, int n) {
  LearningTrajectory lt;
  lt.resize(n);
  lt.iteration = k;
  for (std::size_t i = 0; i < lt.theta.size(); ++i)
    lt.theta[i] = std::sin(0.013 * double(i) + k) * (1.0 + k);
  for (std::size_t i = 0; i < lt.delta.size(); ++i) lt.delta[i] = std::cos(0.07 * double(i)) + k;
  lt.theta[0] = -0.0;
  lt.theta[1] = 2.0;
  lt.delta[0] = -0.0;
  return lt;
}

// Finite figures of iteration k (J falls with k).
inline IterationFigures iteration_figures(int k) {
  IterationFigures f;
  f.iteration = k;
  f.J = 0.05 / (k + 1);
  f.max_abs_e1_after_Ts = 0.001;
  f.delta_T = 1.5;
  for (int j = 0; j < kRules; ++j) f.theta_T[std::size_t(j)] = 0.1 * j + k;
  return f;
}

}  // namespace fjm::testing

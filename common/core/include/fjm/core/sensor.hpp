// The sensor model of plant.measurement (fjm::Measurement, fjm/core/scenario.hpp): what the controller
// receives instead of the true state. It sits on the plant side (Simulator, PlantNode), so that
// the controller only ever receives measured states; the plant integrates the true state.
//
//   q_j^m(k, i)  = Q_R(q_j(t_i)) + n_j N_j(seed, k, i)                   j = q1, q2
//   q_j'^m(k, i) = q_j'(t_i)                   + n_j' N_j'(seed, k, i)   velocity: measured
//                = (Q_R(q_j(t_i)) - Q_R(q_j(t_{i-1}))) / dt + n_j' N_j'   velocity: difference
//
// Q_R(q) = R round(q / R) (round to nearest, halfway values away from zero: std::round; R = 0:
// Q_R(q) = q). With velocity: difference, tick 0 uses the extrapolated previous angle
// q_j(0) - dt q_j'(0) (as if the motion had continued before the trial): the difference then has
// the same quantisation error at tick 0 as at every other tick.
// N_j(seed, k, i) are N(0, 1) draws from a counter-based generator: a SplitMix64-style hash of
// (seed, k, i, pair) keys a SplitMix64 stream whose uniforms go through Marsaglia's polar form of
// Box-Muller (the rejection stays inside the key's own stream; no sin/cos). One pair gives two
// independent normals: pair 0 the angles (q1, q2), pair 1 the velocities (q1', q2'); a pair whose
// two std are 0 is not drawn. So a draw depends on (seed, k, tick, component) alone, never on how
// many draws came before: distributed, in-process and resumed runs reproduce it bit for bit (the
// same binary and libm: log and sqrt; no std::normal_distribution, whose output is
// implementation-defined).
#pragma once

#include <cstdint>
#include <optional>

#include "fjm/core/scenario.hpp"

namespace fjm {

// Q_R(q) = R round(q / R); R = 0 returns q unchanged.
double quantise(double q, double R);

// Two independent N(0, 1) draws of (seed, k, tick, pair): pair 0 is for the angles [q1, q2],
// pair 1 for the velocities [q1', q2'] (first = link's, second = motor's).
struct NormalPair {
  double first, second;
};
NormalPair measurement_normals(std::uint64_t seed, int k, int tick, int pair);
// The N(0, 1) draw of component j (0..3: q1, q1', q2, q2') at (seed, k, tick).
double measurement_normal(std::uint64_t seed, int k, int tick, int component);

class Sensor {
 public:
  // Without plant.measurement the sensor is inactive: measure() returns x itself.
  Sensor(const std::optional<Measurement>& m, double dt);
  bool active() const { return active_; }

  // The measured state of tick `tick` of iteration k from the true state x. With velocity:
  // difference the ticks of an iteration must come in order from 0 (tick 0 restarts the
  // differences; a tick that is not the one after the previous one is taken as a restart too).
  State measure(int k, int tick, const State& x);

 private:
  bool active_;
  Measurement m_{};
  double dt_;
  bool difference_ = false, noise_[2] = {false, false};
  int last_k_ = -1, last_tick_ = -1;
  double prev_q1_ = 0, prev_q2_ = 0;  // Q_R of the previous tick's angles
};

}  // namespace fjm

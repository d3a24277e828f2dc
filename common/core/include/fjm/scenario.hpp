// Scenario model: every parameter of one run (plant, controller-side model, reference, timing,
// controller). Plain data; parsing lives in fjm_scenario_io, checks in validate().
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fjm {

using State = std::array<double, 4>;  // [q1, q1', q2, q2']

// Optional per-iteration repositioning drift: N(0, std_j^2) added to the initial state of every
// iteration, drawn from a generator seeded from (seed, k) alone.
struct InitialDrift {
  std::array<double, 4> std{};
  std::uint64_t seed = 0;
};

struct PlantParams {
  double M = 0, L = 0, K = 0, I = 0, J = 0, g = 0;
  double u_min = 0, u_max = 0;
  State initial_state{};
  std::optional<InitialDrift> initial_drift;
};

// The controller's nominal model (transform (10)); each value defaults to the plant's.
struct ModelParams {
  double M = 0, L = 0, K = 0, I = 0, J = 0, g = 0;
};

struct ReferenceTerm {
  double amplitude = 0;
  double amplitude_per_iteration = 0;
  double frequency = 0;
  double frequency_per_iteration = 0;
  double phase = 0;
};

struct ReferenceSpec {
  double offset = 0;
  std::vector<ReferenceTerm> terms;
};

struct Timing {
  double T = 0;
  double dt = 0;
  double Ts = 0;
  int iterations = 0;
  // n = round(T / dt): ticks are 0..n.
  int ticks() const;
};

enum class Method { M1, M2, M3 };
enum class Switching { Tanh, Sign };      // sw(v) = tanh(v/iota) (default) or sign(v)
enum class DeltaLaw { Abs, Smooth };      // M1's (37): beta|s rho| (default) or beta s rho tanh(s rho/iota)
enum class ViolationPolicy { Abort, Monitor };  // M1 default: abort; M2/M3: monitor only

struct ControllerParams {
  Method method = Method::M1;
  double c1 = 0;
  std::array<double, 3> lambda{};  // s = l1 eps1 + l2 eps2 + l3 eps3 + eps4
  double iota = 0;
  double zeta = 0, eta = 0;        // theta (M1/M2) or f_hat (M3) learning law
  double alpha = 0, beta = 0;      // delta learning law (M1/M2)
  std::optional<double> kc;        // constraint half-width (required for M1)
  Switching switching = Switching::Tanh;
  DeltaLaw delta_law = DeltaLaw::Abs;
  ViolationPolicy on_violation = ViolationPolicy::Abort;  // only M1 aborts
  double fuzzy_width = 0.01;       // exponent factor of the Gaussian memberships (60)-(62)
};

struct Scenario {
  std::string name;
  PlantParams plant;
  ModelParams model;
  ReferenceSpec reference;
  Timing timing;
  ControllerParams controller;
};

const char* to_string(Method m);

// Thrown for an invalid scenario; what() is one line naming the key and the reason,
// e.g. "timing.dt: must be > 0 (got -0.001)".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& key, const std::string& reason)
      : std::runtime_error(key + ": " + reason), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Checks the semantic rules (values, not the YAML shape) and throws ScenarioError on the first
// violation: non-finite numbers, dt <= 0, T/dt not whole, Ts outside (0, T), iterations < 1,
// u_min >= u_max, kc <= 0 (or missing for M1), zeta/alpha outside (0,1), eta/beta <= 0,
// c1 <= 0, lambda not Hurwitz, iota <= 0, model parameters <= 0.
void validate(const Scenario& s);

}  // namespace fjm

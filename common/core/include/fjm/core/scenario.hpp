// Scenario model: every parameter of one run (plant, controller-side model, reference, timing,
// controller). Plain data; parsing lives in fjm_scenario_io, checks in validate().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <map>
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

// The flexible-joint parameters of (1)-(3): link mass M, link length L, joint stiffness K, link
// inertia I, motor inertia J, gravity g. The plant integrates with the true values (PlantParams),
// the controller's transform (10) uses the nominal ones (ModelParams); both read the link
// coefficients from here, and validate() checks both with the same rule (every value > 0).
struct FlexibleJointParams {
  double M = 0, L = 0, K = 0, I = 0, J = 0, g = 0;

  // K / I and M g L / I: q1'' = -(K/I)(q1 - q2) - (MgL/I) sin q1 (the same expression order
  // wherever they are used, so that plant and controller stay bit-identical).
  double K_over_I() const { return K / I; }
  double MgL_over_I() const { return M * g * L / I; }
};

// --- Measurement (plant.measurement, optional; fjm/core/sensor.hpp) ---------------------------------
// What the controller receives instead of the true state: q1, q2 quantised to multiples of
// angle_resolution (round to nearest, halfway values away from zero; 0: not quantised), the
// velocities either as the plant's (Measured) or as backward differences of the quantised angles
// over dt (Difference), and every component with N(0, noise_std_j^2) noise drawn from
// (seed, k, tick) alone. The plant integrates the true state.
enum class VelocitySource { Measured, Difference };
struct Measurement {
  double angle_resolution = 0;         // R [rad] >= 0 (0: exact angles)
  std::array<double, 4> noise_std{};   // >= 0, per component [q1, q1', q2, q2']
  std::uint64_t seed = 0;
  VelocitySource velocity = VelocitySource::Measured;
};
// --- end of measurement ------------------------------------------------------------------------

struct PlantParams : FlexibleJointParams {
  double u_min = 0, u_max = 0;
  State initial_state{};
  std::optional<InitialDrift> initial_drift;
  std::optional<Measurement> measurement;  // absent: the controller sees the true state
};

// The controller's nominal model (transform (10)); each value defaults to the plant's.
using ModelParams = FlexibleJointParams;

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
  // Option beyond the paper (a ramped first trial): N > 0 scales the motion of iteration k
  // about its start y_d,k(0) by r = min(1, (k + 1) / N) (fjm/core/reference.hpp); 0: the contract.
  int ramp_iterations = 0;
};

struct Timing {
  double T = 0;
  double dt = 0;
  double Ts = 0;
  int iterations = 0;
  // n = round(T / dt): ticks are 0..n.
  int ticks() const;
};

// The most ticks per iteration a scenario may have (validate(): timing.T). A run keeps two
// learning trajectories of n + 1 samples of 12 doubles each (the iteration's and the previous
// one's: kLearningBytesPerTick bytes a tick), so 1e7 ticks need 1.9 GB; beyond, the run cannot
// be held (T = 4e5 s at dt = 2e-4 would need 384 GB), or runs for minutes per iteration.
inline constexpr int kMaxTicksPerIteration = 10'000'000;
inline constexpr double kLearningBytesPerTick = 2.0 * 12 * sizeof(double);

// The control law of a scenario, by its registered name (controller.method: "M1"). A plain value
// (the name is copied, at most 15 characters); which names exist is the law registry's business
// (fjm/core/laws.hpp: registered_laws(), find_law()). M1, M2 and M3 name the built-in laws.
class Method {
 public:
  constexpr Method() : Method("M1") {}
  constexpr explicit Method(const char* name) {
    std::size_t i = 0;
    for (; name[i] != '\0' && i + 1 < sizeof name_; ++i) name_[i] = name[i];
    name_[i] = '\0';
  }
  const char* name() const { return name_; }
  friend bool operator==(const Method& a, const Method& b) {
    for (std::size_t i = 0; i < sizeof a.name_; ++i) {
      if (a.name_[i] != b.name_[i]) return false;
      if (a.name_[i] == '\0') return true;
    }
    return true;
  }
  friend bool operator!=(const Method& a, const Method& b) { return !(a == b); }

  static const Method M1, M2, M3;

 private:
  char name_[16]{};
};
inline constexpr Method Method::M1{"M1"};
inline constexpr Method Method::M2{"M2"};
inline constexpr Method Method::M3{"M3"};

std::ostream& operator<<(std::ostream& os, const Method& m);

enum class Switching { Tanh, Sign };      // sw(v) = tanh(v/iota) (default) or sign(v)
enum class DeltaLaw { Abs, Smooth };      // M1's (37): beta|s rho| (default) or beta s rho tanh(s rho/iota)
enum class ViolationPolicy { Abort, Monitor };  // M1 default: abort; M2/M3: monitor only
// Options beyond the paper (lasting learning; deploy/docs/learning.md):
enum class LearningForm { Mixed, Direct };  // theta law: the paper's (mixed, default) or direct
enum class OnAbort { Hold, LastCompleted };  // what the next iteration learns from after an abort
// Which iterations update the learned estimates (fjm/core/learning_mode.hpp): every one (Learn,
// the contract), none (Freeze: the previous iteration's trajectories played back unchanged), or
// until J stops improving (LearnUntil, then frozen; learning resumes when J rises).
enum class LearningMode { Learn, Freeze, LearnUntil };

// --- model adaptation: controller.model_adaptation (optional block; absent = the contract) ---
// Online identification of the controller-side model coefficients a = K/I and b = MgL/I
// (fjm/core/identifier.hpp: a state-variable filter on x1, x1 - x3 and sin x1, then recursive least
// squares), carried across iterations as learned state (LearningTrajectory::model), and used in
// transform (10) instead of the nominal model's K/I, MgL/I; optionally e_r re-anchored once.
struct ModelAdaptation {
  double filter_bandwidth = 100;  // w [rad/s]: double pole of the state-variable filter
  double prior_std = 0.3;         // relative std of the nominal a, b (RLS prior covariance)
  double accel_noise = 0.05;      // sigma [rad/s^2]: std of the filtered-acceleration residual
  double forgetting = 1.0;        // RLS forgetting factor per tick, in (0, 1]
  double reanchor_time = 0.0;     // [s]: e_r rebuilt from e(t_r) at t_r (0: never, the contract)
  // > 0: the re-anchoring happens only if the estimates moved since the iteration began,
  // max(|a(t_r) - a(0)| / a0, |b(t_r) - b(0)| / b0) > reanchor_threshold (0: always).
  double reanchor_threshold = 0.0;
};
// --- end of model adaptation ---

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
  // --- Options beyond the paper: lasting learning (every default is the paper's law) ---------
  // delta_max > 0: delta_hat projected onto [0, delta_max] after every step (0: no bound).
  double delta_max = 0;
  // theta_max > 0: theta_hat projected onto the ball ||theta_hat||_2 <= theta_max (0: no bound).
  double theta_max = 0;
  // sigma >= 0: the leakage term -sigma theta_hat in the theta law (0: none).
  double theta_leakage = 0;
  // sigma_perp >= 0: the leakage -sigma_perp theta_perp of the part of theta_hat orthogonal to
  // phi(t), theta_perp = theta_hat - (theta_hat.phi / phi.phi) phi (0: none).
  double theta_leakage_perp = 0;
  // Direct: theta_k(t) = Q[theta_{k-1}](t) + D_k(t), (1 - zeta) D' = -zeta D + eta s rho phi.
  LearningForm learning_form = LearningForm::Mixed;
  // Time constant [s] of the direct form's zero-phase first-order Q filter (forward-backward).
  double q_filter_tau = 0.01;
  // LastCompleted: an aborted iteration teaches nothing; the next one learns from the last
  // completed iteration (from zero if none). Hold: the contract (the aborted trial's held values).
  OnAbort on_abort = OnAbort::Hold;
  // Learn: every iteration learns (the contract). Freeze: theta_hat(t) = theta_prev(t),
  // delta_hat(t) = delta_prev(t), no Euler step, the model identification held. LearnUntil: learn
  // until J improved by less than learn_until_improvement % in learn_until_iterations
  // consecutive learning iterations, then freeze; a frozen iteration that aborts or whose J
  // exceeds learn_until_resume (> 0) makes the next one learn again.
  LearningMode learning_mode = LearningMode::Learn;
  double learn_until_improvement = 1.0;  // x [%] >= 0
  double learn_until_iterations = 3;     // m, a whole number >= 1
  double learn_until_resume = 0;         // J threshold >= 0 (0: only an abort resumes learning)
  // ---------------------------------------------------------------------------------------------
  // The values of the keys a law declares beyond the shared ones above (by key, e.g. "gamma");
  // read when the law is made, never per tick.
  std::map<std::string, double> law_values;
  std::optional<ModelAdaptation> model_adaptation;  // absent = the nominal model (contract)
};

struct Scenario {
  std::string name;
  PlantParams plant;
  ModelParams model;
  ReferenceSpec reference;
  Timing timing;
  ControllerParams controller;
};

// The law's name, "M1": points into m (valid while m is).
const char* to_string(const Method& m);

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
// violation. The rules are declared with the keys (fjm/core/scenario_keys.hpp, and each law's own keys
// in its file): non-finite numbers, dt <= 0, T/dt not whole, Ts outside (0, T), iterations < 1,
// u_min >= u_max, kc <= 0 (or missing for a law that enforces the constraint, M1), an
// unregistered method, zeta/alpha outside (0,1), eta/beta <= 0, c1 <= 0, lambda not Hurwitz,
// iota <= 0, plant/model parameters <= 0, more than kMaxTicksPerIteration ticks (T / dt).
// Keys the law does not use are not checked.
void validate(const Scenario& s);

}  // namespace fjm

// The error-tracking AILC on an n-link elastic-joint arm (fjm/core/arm.hpp), centralised: one
// transform on the controller's nominal model of the whole chain, then each joint's channel
// runs the paper's law (M1, M2 or M3, the registered laws) on its own errors, band and learned
// trajectories. Beyond the paper, which treats one joint:
//
//   z1 = q,  z2 = q',  z3 = Mh(q)^-1 (K (theta - q) - Ch(q, q') q' - gh(q))   (nominal M, C, g)
//   z4 = dz3/dt along (q', z3, theta')    (exact: dual numbers through the same dynamics code)
//   e_j = [q_j - y_dj, q_j' - y_dj', z3_j - y_dj'', z4_j - y_dj'''], e_r, eps, s per joint
//   v_j = law_j(eps1_j, s_j, phi(q_j, q_j', theta_j, theta_j'))          (kc_j per joint)
//   u   = J K^-1 Mh(q) D v,  D = diag(K_j / (J_j Mh_jj(0)))  (controller.channel_gain: D = c I)
//
// z4' = ... + Mh^-1 K J^-1 u, so joint j's channel sees D_j v_j: with one link D = K/(I J) and
// u = v, the paper's law. The default makes v a torque (u_j = v_j at q = 0 without coupling);
// channel_gain gives every joint the same loop gain instead, as the paper's gains expect of a
// channel (its link has K/(I J) = 10): a light distal link otherwise gets a loop gain of several
// hundred. M1 aborts the iteration when any joint leaves its band.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fjm/core/arm.hpp"
#include "fjm/core/arm_identifier.hpp"
#include "fjm/core/error_trajectory.hpp"
#include "fjm/core/fuzzy.hpp"
#include "fjm/core/laws.hpp"
#include "fjm/core/learning_trajectory.hpp"
#include "fjm/core/reference.hpp"
#include "fjm/core/scenario.hpp"

namespace fjm {

// Every parameter of an arm run. controller holds the gains every joint shares (its kc is not
// read: kc holds one band per joint).
struct ArmScenario {
  std::string name;
  ArmParams plant;
  ArmParams model;                       // the controller's nominal chain (same n)
  std::vector<ReferenceSpec> reference;  // one per joint
  Timing timing;
  ControllerParams controller;
  std::vector<double> kc;                // one per joint (required for M1)
  ArmState initial_state;
  // plant.initial_state.theta: balance: the motors hold the arm at rest against the plant's
  // gravity, theta = q + K^-1 g(q) of the true links (initial_state.th is ignored then).
  bool theta_balance = false;
  // > 0: every joint's channel gain D_j (controller.channel_gain); 0: torque units (default).
  double channel_gain = 0;
  int n() const { return plant.n(); }
};

// A single-joint scenario as a one-link arm (m = M, l = lc = L, I_1 = I; kc, bounds, initial
// state as given). plant.initial_drift and plant.measurement have no arm counterpart yet:
// std::invalid_argument names the first one present.
ArmScenario to_arm(const Scenario& s);

// Throws ScenarioError naming the key for an inconsistent arm scenario: list lengths that differ
// from the number of links, non-physical links (m, l, I, K, J <= 0, lc < 0; I is about the
// joint and may be below m lc^2, as the paper's link is),
// u_min >= u_max, a learning_mode other than learn or a reanchor_time (no arm counterpart), and
// the single-joint rules of validate(Scenario) for timing and gains.
void validate(const ArmScenario& s);

// The joints' balance of gravity: theta = q + K^-1 g(q) (link and motor at rest at q).
JointVec<double> gravity_balance(const ArmParams& p, const JointVec<double>& q);

struct JointFigures {
  double J = 0;                    // max |eps1_j| over the evaluated ticks
  double max_abs_e1_after_Ts = 0;  // max |e1_j| for t >= Ts
  double delta_T = 0;
  Basis theta_T{};
  int saturated_ticks = 0;         // ticks whose u_j was outside [u_min_j, u_max_j]
};

struct ArmFigures {
  int iteration = 0;
  bool violated = false;
  int abort_tick = -1;   // -1: not aborted
  int abort_joint = -1;  // the first joint outside its band at abort_tick
  int nonfinite_tick = -1;
  std::vector<JointFigures> joints;
};

struct ArmTick {
  bool abort = false;
  JointVec<double> u{};     // the commanded torques (before saturation)
  JointVec<double> y_d{}, e1{}, eps1{}, s{};
};

class ArmController {
 public:
  explicit ArmController(const ArmScenario& s);
  int n_joints() const { return nj_; }
  int n() const { return n_; }

  // Starts iteration k; prev: iteration k-1's learned trajectories, one per joint (nullptr:
  // all zero). Read, not copied: keep it alive and unchanged until done().
  void begin_iteration(int k, const std::vector<LearningTrajectory>* prev);
  // Tick i (in order 0..n) with the measured state: the control and the tick's sample.
  // @post done() after tick n, an abort or a non-finite number (then no control to apply).
  ArmTick control(int tick, const ArmState& x);
  // The estimates advance to t_{i+1} (nothing after an abort or a non-finite number).
  void advance();
  bool done() const { return done_; }
  const ArmFigures& figures() const { return fig_; }
  const std::vector<LearningTrajectory>& learning() const { return learn_; }
  void swap_learning(std::vector<LearningTrajectory>& other) { std::swap(learn_, other); }
  // The identifier (controller.model_adaptation), nullptr without it. Its state is carried in
  // learning()[0].model.
  const ArmIdentifier* identifier() const { return ident_ ? &*ident_ : nullptr; }

  // The transform (z3, z4 per joint) on the nominal model, for tests.
  void transform(const ArmState& x, JointVec<double>& z3, JointVec<double>& z4) const;

 private:
  void record(int i);
  void end(int i);

  ArmScenario sc_;
  int nj_, n_;
  double dt_, Ts_;
  ArmDynamics model_;
  ArmPlant sat_;  // for the bounds only
  std::optional<ArmIdentifier> ident_;  // controller.model_adaptation
  JointVec<double> K_{}, J_{}, D_{};
  FuzzyBasis basis_;
  std::vector<std::unique_ptr<ControlLaw>> laws_;
  std::vector<ReferenceStepper> ref_;
  std::vector<ErrorTrajectory> er_;
  std::vector<LearningTrajectory> learn_;
  std::vector<TickSignals> sig_;
  ArmFigures fig_;
  int next_tick_ = 0, pending_ = -1;
  bool done_ = true;
};

// In-process runs of an arm scenario: the controller on the true state, the plant by RK4.
class ArmSimulator {
 public:
  explicit ArmSimulator(const ArmScenario& s) : sc_(s), ctrl_(s), plant_(s.plant) {
    if (sc_.theta_balance) sc_.initial_state.th = gravity_balance(sc_.plant, sc_.initial_state.q);
  }
  // Runs iteration k from the previous iteration's learning (zero for the first);
  // controller.on_abort: last_completed: from the last completed iteration's, with the model
  // state (model adaptation) of the iteration run last.
  // on_tick(tick, x, out) is called for every evaluated tick.
  template <class F>
  ArmFigures run_iteration(int k, F&& on_tick);
  ArmFigures run_iteration(int k) {
    return run_iteration(k, [](int, const ArmState&, const ArmTick&) {});
  }
  const ArmPlant& plant() const { return plant_; }

 private:
  ArmScenario sc_;
  ArmController ctrl_;
  ArmPlant plant_;
  std::vector<LearningTrajectory> prev_;
  bool has_prev_ = false;
};

template <class F>
ArmFigures ArmSimulator::run_iteration(int k, F&& on_tick) {
  ArmState x = sc_.initial_state;
  ctrl_.begin_iteration(k, has_prev_ ? &prev_ : nullptr);
  const int n = ctrl_.n();
  const int nj = ctrl_.n_joints();
  for (int i = 0; i <= n; ++i) {
    const ArmTick out = ctrl_.control(i, x);
    on_tick(i, x, out);
    if (out.abort || ctrl_.done()) break;
    if (i < n) {
      JointVec<double> us{};
      for (int j = 0; j < nj; ++j) us[std::size_t(j)] = plant_.sat(j, out.u[std::size_t(j)]);
      x = plant_.rk4_step(x, us, sc_.timing.dt);
    }
    ctrl_.advance();
  }
  const ArmFigures& f = ctrl_.figures();
  if (sc_.controller.on_abort == OnAbort::LastCompleted && f.abort_tick >= 0) {
    // An aborted trial teaches the learning laws nothing: the next iteration learns from the last
    // completed one (zero if none), with this iteration's identified model.
    if (!has_prev_) {
      prev_.assign(std::size_t(nj), LearningTrajectory{});
      for (LearningTrajectory& lt : prev_) lt.resize(n);
      has_prev_ = true;
    }
    prev_[0].model = ctrl_.learning()[0].model;
    return f;
  }
  ctrl_.swap_learning(prev_);  // the old storage becomes the next iteration's buffer
  has_prev_ = true;
  return ctrl_.figures();
}

}  // namespace fjm

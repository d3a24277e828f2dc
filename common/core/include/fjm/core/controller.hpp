// Controller side of one trial (iteration): the tick order of deploy/docs/algorithm.md, driven one measured
// state at a time, so that it can run in-process (Simulator) or behind DDS (fjm-controller).
// It sees only what it would receive over the wire: the tick index and the measured state x(t_i).
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "fjm/core/error_trajectory.hpp"
#include "fjm/core/fuzzy.hpp"
#include "fjm/core/identifier.hpp"
#include "fjm/core/laws.hpp"
#include "fjm/core/learning_mode.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/core/reference.hpp"
#include "fjm/core/scenario.hpp"
#include "fjm/core/tracking_sample.hpp"  // TrackingSample
#include "fjm/core/trig.hpp"

namespace fjm {

// The true-state figures of an iteration with plant.measurement (simulation only: they need the
// true state, which a real robot does not have; Controller::observe_truth). eps1_true =
// x1_true - y_d - e_r with the controller's y_d and e_r (its e_r is built from the measured state).
struct TrueStateFigures {
  double J_true = 0;                    // max |eps1_true| over the ticks the controller stepped
  double max_abs_e1_true_after_Ts = 0;  // max |x1_true - y_d| for t >= Ts
  double max_abs_x1_error = 0;          // max |x1 (measured) - x1_true|
};

// Per-iteration figures, exactly the golden fields (and, with plant.measurement, `truth`).
struct IterationFigures {
  int iteration = 0;
  double J = 0;
  double max_abs_e1_after_Ts = 0;
  bool violated = false;
  int abort_tick = -1;  // -1: not aborted
  double delta_T = 0;
  Basis theta_T{};
  // Not a golden field: the first tick whose state, tracking error, estimates or control was not
  // finite (-1: every number of the iteration was finite). Such an iteration ended at that tick;
  // it is invalid, and so is the run: nothing of it may be committed (see nonfinite_message).
  int nonfinite_tick = -1;
  const char* nonfinite_what = "";  // e.g. "theta_hat NaN", "state x inf" (static text)
  bool invalid() const { return nonfinite_tick >= 0; }
  // controller.learning_mode other than learn (fjm/core/learning_mode.hpp): "learn" or "freeze",
  // the mode this iteration ran in; nullptr (the contract) otherwise, and then the JSON line and
  // the table row are exactly the golden ones.
  const char* learning = nullptr;
  // Set by Controller::observe_truth (scenarios with plant.measurement); absent otherwise, and
  // then the JSON line and the table row are exactly the golden ones.
  std::optional<TrueStateFigures> truth;
};

// "iteration 3: non-finite numbers from tick 17 (theta_hat NaN): the run is invalid" for an
// invalid iteration (f.invalid()); the one line fjm-sim and fjm-controller end the run with.
std::string nonfinite_message(const IterationFigures& f);

struct TickOutput {
  bool abort;  // M1 violation: no control; the plant stops
  double u;
  TrackingSample sample;
};

class Controller {
 public:
  explicit Controller(const Scenario& s);

  // Starts iteration k; prev = iteration k-1's learning samples (nullptr for the first iteration
  // or a fresh run: all estimates zero). prev is read during the iteration, not copied: keep it
  // alive and unchanged until done(). Whether it learns or plays prev back (frozen) is the
  // learning schedule's decision (controller.learning_mode, schedule()); every iteration that
  // ends is observed by it.
  void begin_iteration(int k, const LearningTrajectory* prev);
  // Whether the iteration begun last learns (false: frozen, prev played back).
  bool learns() const { return learns_; }
  const LearningSchedule& schedule() const { return schedule_; }
  // Resume: stored iteration k (its J and abort) observed by the schedule as if it had run here;
  // replay every stored iteration from the first, in order, before begin_iteration.
  void replay(int k, double J, bool aborted) { schedule_.observe(k, J, aborted); }
  // Tick i with the measured state x(t_i). Ticks must come in order 0..n; throws otherwise.
  TickOutput step(int tick, const State& x) { return step(tick, x, sincos_of(x[0])); }
  // The same with sc = sincos_of(x[0]) computed by the caller (the in-process simulator shares
  // it with the plant's RK4 step: one sincos less per tick, the same bits).
  TickOutput step(int tick, const State& x, const SinCos& sc) {
    TickOutput out = control(tick, x, sc);
    advance();
    return out;
  }
  // step() in two halves, for a caller that applies the control before the estimates advance:
  // control() is the tick up to u (and its sample), advance() the rest (the estimates to
  // t_{i+1}, or the end of the iteration after tick n; nothing after an abort or a non-finite
  // number, which control() already ended). The in-process simulator steps the plant in between:
  // the same bits as step(), and measured about 5 % faster than step() then the plant's step.
  // Every control() must be followed by advance() before the next one.
  TickOutput control(int tick, const State& x) { return control(tick, x, sincos_of(x[0])); }
  TickOutput control(int tick, const State& x, const SinCos& sc);
  void advance();
  // Simulation only (plant.measurement): the true state of the tick just stepped, `s` being
  // that step's sample. Updates figures().truth and nothing else: the control, the estimates and
  // every golden figure come from the measured state alone.
  void observe_truth(const TrackingSample& s, const State& x_true);
  // True after tick n, an abort, or a non-finite number (figures().invalid(): the iteration
  // ended at that tick, out.abort is false, no control to apply).
  bool done() const { return done_; }
  int next_tick() const { return next_tick_; }
  int iteration() const { return k_; }
  int n() const { return n_; }

  const IterationFigures& figures() const { return fig_; }
  const LearningTrajectory& learning() const { return learn_; }
  // Exchanges the iteration's learning samples with `other` (no copy; the next iteration reuses
  // other's storage, every sample of which it overwrites).
  void swap_learning(LearningTrajectory& other) { std::swap(learn_, other); }
  const ControlLaw& law() const { return *law_; }
  // The model identifier (controller.model_adaptation), nullptr without it.
  const ModelIdentifier* identifier() const { return ident_ ? &*ident_ : nullptr; }

 private:
  void record(int i);
  // The steps of control(): tracking (transform, errors, s, phi, figures, the sample) and the
  // constraint's abort.
  double track(int i, double t, const State& x, const SinCos& sc, TrackingSample& ts);
  void abort_at(int i, TickOutput& out);
  // The iteration ends (tick n, abort or non-finite): the identifier's state into learn_.model.
  void finish();
  // The cold path of step(): tick i had a non-finite number; ends the iteration (estimates held).
  // It fills out: every return of step() is its one `out`, built in the caller's storage.
  void nonfinite(int i, const State& x, double u, TickOutput& out);

  Scenario sc_;
  int n_;
  double dt_, Ts_;
  double K_over_I_, MgL_over_I_;
  PlantModel sat_model_;  // for sat(u) in traces only
  FuzzyBasis basis_;
  std::unique_ptr<ControlLaw> law_;
  ReferenceStepper ref_steps_;
  ErrorTrajectory er_;
  std::optional<ModelIdentifier> ident_;  // controller.model_adaptation
  LearningSchedule schedule_;             // controller.learning_mode
  bool learns_ = true;                    // the current iteration learns
  int reanchor_tick_ = -1;                // e_r rebuilt at this tick (-1: never)
  double reanchor_threshold_ = 0;         // ... if the estimates moved at least this much
  double er_t0_ = 0;                      // e_r's time origin (t_r after a re-anchoring)
  int k_ = -1;
  int next_tick_ = 0;
  bool done_ = true;
  IterationFigures fig_;
  LearningTrajectory learn_;
  TickSignals sig_{};            // tick pending_'s signals, from control() to advance()
  int pending_ = -1;             // the tick control() stepped and advance() has not (-1: none)
};

}  // namespace fjm

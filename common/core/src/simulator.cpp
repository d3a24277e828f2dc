#include "fjm/core/simulator.hpp"

#include <cmath>

namespace fjm {

Simulator::Simulator(const Scenario& s)
    : sc_(s), ctrl_(s), plant_(s.plant, s.timing.dt), sensor_(s.plant.measurement, s.timing.dt) {}

IterationFigures Simulator::run_iteration(int k, const TickCallback& on_tick) {
  plant_.reset(initial_state_for_iteration(sc_.plant, k));
  ctrl_.begin_iteration(k, prev_ ? &*prev_ : nullptr);
  const int n = ctrl_.n();
  const bool measuring = sensor_.active();
  State measured{};
  for (int i = 0; i <= n; ++i) {
    const State& x = plant_.state();  // the true state
    // sin x1 of the true state for the plant's first RK4 stage, and sin and cos for the controller
    // when it steps on the true state: one reduction, the bits of fm::sin (and of fm::sincos).
    const SinCos sc = sincos_of(x[0]);
    // The controller's step in its two halves with the plant's step in between: the same bits as
    // ctrl_.step then plant_.step, and measured about 5 % faster (the order lets the CPU overlap
    // more of the tick). The sample is initialised in place (no copy per tick).
    const TickOutput out = [&] {
      if (!measuring) return ctrl_.control(i, x, sc);
      measured = sensor_.measure(k, i, x);
      TickOutput o = ctrl_.control(i, measured);
      ctrl_.observe_truth(o.sample, x);
      return o;
    }();
    if (on_tick) on_tick(out.sample);
    if (out.abort || ctrl_.done()) break;  // an abort, or a non-finite number (invalid)
    if (i < n) plant_.step(out.u, sc.sin);
    ctrl_.advance();
  }
  const IterationFigures& f = ctrl_.figures();
  last_in_prev_ = !(sc_.controller.on_abort == OnAbort::LastCompleted && f.abort_tick >= 0);
  if (!last_in_prev_ && sc_.controller.model_adaptation && !f.invalid()) {
    // on_abort: last_completed with model_adaptation: the aborted trial teaches the learning law
    // nothing, but its identification data are valid: the next iteration learns from the last
    // completed one's theta_hat, delta_hat (zero if none) and from this iteration's model state
    // (carry_model_after_abort: the one trajectory that is committed for this iteration).
    const bool has_prev = prev_.has_value();
    if (!has_prev) prev_.emplace();
    carry_model_after_abort(*prev_, has_prev, ctrl_.learning());
    last_in_prev_ = true;
    return f;
  }
  if (last_in_prev_) {
    if (!prev_) prev_.emplace();
    ctrl_.swap_learning(*prev_);  // the old prev_ storage becomes the next iteration's buffer
  }
  return f;
}

}  // namespace fjm

#include "fjm/core/controller.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fjm {

Controller::Controller(const Scenario& s)
    : sc_(s),
      n_(s.timing.ticks()),
      dt_(s.timing.dt),
      Ts_(s.timing.Ts),
      K_over_I_(s.model.K_over_I()),
      MgL_over_I_(s.model.MgL_over_I()),
      sat_model_(s.plant),
      basis_(s.controller.fuzzy_width),
      law_(make_law(s.controller)),
      schedule_(s.controller) {
  if (const auto& ma = s.controller.model_adaptation) {
    ident_.emplace(*ma, K_over_I_, MgL_over_I_, dt_);
    if (ma->reanchor_time > 0) reanchor_tick_ = int(std::llround(ma->reanchor_time / dt_));
    reanchor_threshold_ = ma->reanchor_threshold;
  }
}

void Controller::begin_iteration(int k, const LearningTrajectory* prev) {
  learns_ = schedule_.learns();
  law_->begin_iteration(prev, n_, dt_, learns_);
  if (ident_) ident_->begin_iteration(prev ? &prev->model : nullptr);
  learn_.model.clear();
  er_t0_ = 0;
  ref_steps_ = ReferenceStepper(Reference(sc_.reference, k), dt_);
  k_ = k;
  next_tick_ = 0;
  pending_ = -1;
  done_ = false;
  fig_ = IterationFigures{};
  fig_.iteration = k;
  if (schedule_.mode() != LearningMode::Learn) fig_.learning = learns_ ? "learn" : "freeze";
  learn_.iteration = k;
  // Every sample 0..n is written during the iteration (held values after an abort).
  if (learn_.samples() != std::size_t(n_) + 1 || learn_.theta.size() != (std::size_t(n_) + 1) * kRules)
    learn_.resize(n_);
}

std::string nonfinite_message(const IterationFigures& f) {
  return "iteration " + std::to_string(f.iteration) + ": non-finite numbers from tick " +
         std::to_string(f.nonfinite_tick) + " (" + f.nonfinite_what + "): the run is invalid";
}

namespace {

// "NaN" / "inf" of the first non-finite value of v[0..count).
const char* nonfinite_kind(const double* v, int count) {
  for (int j = 0; j < count; ++j)
    if (!std::isfinite(v[j])) return std::isnan(v[j]) ? "NaN" : "inf";
  return nullptr;
}

}  // namespace

// What was not finite, in the order a NaN propagates: the measured state, then the estimates
// the control used, then the control itself, else the tracking error computed from the state.
void Controller::nonfinite(int i, const State& x, double u, TickOutput& out) {
  const Basis& th = law_->theta();
  const double d = law_->delta();
  const char* what = "tracking error NaN";
  if (const char* k = nonfinite_kind(x.data(), int(x.size())))
    what = *k == 'N' ? "state x NaN" : "state x inf";
  else if (const char* k = nonfinite_kind(th.data(), kRules))
    what = *k == 'N' ? "theta_hat NaN" : "theta_hat inf";
  else if (const char* k = nonfinite_kind(&d, 1))
    what = *k == 'N' ? "delta_hat NaN" : "delta_hat inf";
  else if (const char* k = nonfinite_kind(&u, 1))
    what = *k == 'N' ? "control u NaN" : "control u inf";
  else if (std::isinf(out.sample.eps1))
    what = "tracking error inf";
  for (int j = i; j <= n_; ++j) record(j);
  fig_.nonfinite_tick = i;
  fig_.nonfinite_what = what;
  fig_.delta_T = d;
  fig_.theta_T = th;
  done_ = true;
  finish();
  out.abort = false;
  out.u = out.sample.u = out.sample.u_sat = std::numeric_limits<double>::quiet_NaN();
}

void Controller::finish() {
  if (ident_) ident_->state_into(learn_.model);
  schedule_.observe(k_, fig_.J, fig_.abort_tick >= 0);
}

void Controller::record(int i) {
  const Basis& th = law_->theta();
  double* dst = learn_.theta_at(i);
  for (int l = 0; l < kRules; ++l) dst[l] = th[l];
  learn_.delta[std::size_t(i)] = law_->delta();
}

// Step 1 of the tick: transform (10) on the (identified) model, errors (12), the desired error
// trajectory, eps (24), s (25) and phi into sig_; the sample's tracking fields into ts. Returns
// |eps1| (non-finite when the state or the tracking error is).
double Controller::track(int i, double t, const State& x, const SinCos& sc, TrackingSample& ts) {
  const ReferenceSample r = ref_steps_.at_tick(i);
  const double d13 = x[0] - x[2];
  const double sin_x1 = sc.sin;
  double a = K_over_I_, b = MgL_over_I_;
  if (ident_) {  // the identified model (tick i's measurement included; held when frozen)
    if (learns_) ident_->observe(i, x[0], d13, sin_x1);
    a = ident_->a_used();
    b = ident_->b_used();
  }
  const double z3 = -a * d13 - b * sin_x1;
  const double z4 = -a * (x[1] - x[3]) - b * x[1] * sc.cos;
  const std::array<double, 4> e{x[0] - r.y, x[1] - r.yd, z3 - r.ydd, z4 - r.yddd};
  if (i == 0) er_ = ErrorTrajectory(e, Ts_);
  if (i == reanchor_tick_ && (reanchor_threshold_ <= 0 || ident_->moved() >= reanchor_threshold_)) {
    // e_r restarts from e(t_r), reaching 0 at Ts again (if the estimates moved)
    er_ = ErrorTrajectory(e, Ts_ - t);
    er_t0_ = t;
  }
  const std::array<double, 4> er = er_.at(t - er_t0_);
  const double eps1 = e[0] - er[0];
  const double eps2 = e[1] - er[1], eps3 = e[2] - er[2], eps4 = e[3] - er[3];
  const auto& lam = sc_.controller.lambda;
  // phi is built in place (no copy of the basis per tick), kept for advance().
  sig_ = TickSignals{eps1, lam[0] * eps1 + lam[1] * eps2 + lam[2] * eps3 + eps4, basis_(x)};

  const double a1 = std::fabs(eps1);
  if (a1 > fig_.J) fig_.J = a1;
  // A non-finite state or tracking error reaches eps1 (the state through e, er and z3, z4).
  if (t >= Ts_ - 1e-12 && std::fabs(e[0]) > fig_.max_abs_e1_after_Ts)
    fig_.max_abs_e1_after_Ts = std::fabs(e[0]);

  ts.tick = i;
  ts.t = t;
  ts.y_d = r.y;
  ts.x1 = x[0];
  ts.e1 = e[0];
  ts.e_r = er[0];
  ts.eps1 = eps1;
  ts.s = sig_.s;
  const auto& kc = sc_.controller.kc;
  if (kc) {
    ts.lower = r.y + er[0] - *kc;
    ts.upper = r.y + er[0] + *kc;
  } else {
    ts.lower = ts.upper = std::numeric_limits<double>::quiet_NaN();
  }
  return a1;
}

// Step 2, an enforcing law at |eps1| >= kc: the iteration ends at tick i with the estimates
// held for ticks i..n; no control (out.abort).
void Controller::abort_at(int i, TickOutput& out) {
  // (a frozen iteration commits what it would have applied: prev's trajectories)
  for (int j = i; j <= n_; ++j) {
    if (!learns_) law_->hold(j);
    record(j);
  }
  fig_.abort_tick = i;
  fig_.delta_T = law_->delta();
  fig_.theta_T = law_->theta();
  done_ = true;
  finish();
  // The held estimates were advanced from tick i - 1 and not used by a control yet.
  if (!std::isfinite(fig_.delta_T) || nonfinite_kind(fig_.theta_T.data(), kRules)) [[unlikely]] {
    fig_.nonfinite_tick = i;
    fig_.nonfinite_what = std::isfinite(fig_.delta_T)
                              ? (nonfinite_kind(fig_.theta_T.data(), kRules)[0] == 'N'
                                     ? "theta_hat NaN" : "theta_hat inf")
                              : (std::isnan(fig_.delta_T) ? "delta_hat NaN" : "delta_hat inf");
  }
  out.abort = true;
  out.u = out.sample.u = out.sample.u_sat = std::numeric_limits<double>::quiet_NaN();
}

TickOutput Controller::control(int i, const State& x, const SinCos& sc) {
  if (done_) throw std::logic_error("Controller::step: iteration is over");
  if (pending_ >= 0)
    throw std::logic_error("Controller::control: tick " + std::to_string(pending_) +
                           " was not advanced");
  if (i != next_tick_)
    throw std::logic_error("Controller::step: tick " + std::to_string(i) + ", expected " +
                           std::to_string(next_tick_));
  TickOutput out;
  out.abort = false;
  // 1. measure, transform, errors, eps, s, phi; the figures.
  const double a1 = track(i, i * dt_, x, sc, out.sample);
  if (!std::isfinite(a1)) [[unlikely]] {
    nonfinite(i, x, std::numeric_limits<double>::quiet_NaN(), out);
    return out;
  }
  // 2. constraint: a law that enforces it (M1) aborts at tick i (unless on_violation: monitor).
  const auto& kc = sc_.controller.kc;
  if (kc && a1 >= *kc) {
    fig_.violated = true;
    if (law_->aborts_on_violation()) {
      abort_at(i, out);
      return out;
    }
  }
  // 3. control from the estimates at t_i; record learning sample i.
  const double u = law_->control(sig_);
  // The estimates at t_i (theta_hat, delta_hat) all reach u: a non-finite one makes u non-finite.
  if (!std::isfinite(u)) [[unlikely]] {
    nonfinite(i, x, u, out);
    return out;
  }
  record(i);
  out.u = out.sample.u = u;
  out.sample.u_sat = sat_model_.sat(u);
  pending_ = i;
  return out;
}

void Controller::advance() {
  if (pending_ < 0) return;  // an abort or a non-finite number ended the iteration in control()
  const int i = pending_;
  pending_ = -1;
  // 4. estimates advance by explicit Euler (the plant integrates elsewhere).
  if (i < n_) {
    if (learns_)
      law_->advance(i, sig_, dt_);
    else
      law_->hold(i + 1);  // frozen: prev's estimates at t_{i+1}
    next_tick_ = i + 1;
  } else {
    fig_.delta_T = law_->delta();
    fig_.theta_T = law_->theta();
    done_ = true;
    finish();
  }
}

// Simulation only: the true-state figures (plant.measurement). Not part of the tick order above.
void Controller::observe_truth(const TrackingSample& s, const State& x_true) {
  TrueStateFigures& f = fig_.truth ? *fig_.truth : fig_.truth.emplace();
  const double e1 = x_true[0] - s.y_d;
  const double a = std::fabs(e1 - s.e_r);
  if (a > f.J_true) f.J_true = a;
  if (s.t >= Ts_ - 1e-12 && std::fabs(e1) > f.max_abs_e1_true_after_Ts)
    f.max_abs_e1_true_after_Ts = std::fabs(e1);
  const double d = std::fabs(s.x1 - x_true[0]);
  if (d > f.max_abs_x1_error) f.max_abs_x1_error = d;
}

}  // namespace fjm

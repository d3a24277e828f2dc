#include "fjm/core/arm_controller.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fjm {

namespace {

std::string link_key(int i, const char* field) {
  return "plant.links[" + std::to_string(i) + "]." + field;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void check_links(const ArmParams& p, const char* section) {
  const std::string sec = section;
  for (int i = 0; i < p.n(); ++i) {
    const Link& L = p.links[std::size_t(i)];
    const auto key = [&](const char* f) {
      return sec == "plant" ? link_key(i, f) : sec + ".links[" + std::to_string(i) + "]." + f;
    };
    const std::pair<const char*, double> positive[] = {
        {"m", L.m}, {"l", L.l}, {"I", L.I}, {"K", L.K}, {"J", L.J}};
    for (const auto& [f, v] : positive)
      if (!(std::isfinite(v) && v > 0)) throw ScenarioError(key(f), "must be > 0 (got " + num(v) + ")");
    if (!(std::isfinite(L.lc) && L.lc >= 0))
      throw ScenarioError(key("lc"), "must be >= 0 (got " + num(L.lc) + ")");
  }
  if (!(std::isfinite(p.g) && p.g > 0))
    throw ScenarioError(sec + ".g", "must be > 0 (got " + num(p.g) + ")");
}

}  // namespace

void validate(const ArmScenario& s) {
  const int n = s.n();
  if (n < 1 || n > kMaxJoints)
    throw ScenarioError("plant.links", "1 to " + std::to_string(kMaxJoints) + " links (got " +
                                           std::to_string(n) + ")");
  check_links(s.plant, "plant");
  if (s.model.n() != n)
    throw ScenarioError("model.links", std::to_string(s.model.n()) + " links, the plant has " +
                                           std::to_string(n));
  check_links(s.model, "model");
  for (int i = 0; i < n; ++i) {
    const Link& L = s.plant.links[std::size_t(i)];
    if (!(std::isfinite(L.u_min) && std::isfinite(L.u_max) && L.u_min < L.u_max))
      throw ScenarioError(link_key(i, "u_min"), "must be < u_max (got " + num(L.u_min) + " and " +
                                                     num(L.u_max) + ")");
  }
  if (int(s.reference.size()) != n)
    throw ScenarioError("reference", std::to_string(s.reference.size()) +
                                         " joint references, the plant has " + std::to_string(n) + " links");
  const LawSpec& law = law_spec(s.controller.method);
  if (!s.kc.empty() && int(s.kc.size()) != n)
    throw ScenarioError("controller.kc", std::to_string(s.kc.size()) + " bands, the plant has " +
                                             std::to_string(n) + " links");
  if (law.constraint == LawSpec::Constraint::Enforced && s.kc.empty())
    throw ScenarioError("controller.kc", std::string("required by method ") + law.name +
                                             " (one band per joint)");
  // Timing and the shared gains: the single-joint rules, on joint 1 and each joint's band.
  for (int j = 0; j < n; ++j) {
    Scenario one;
    const Link& L = s.plant.links[std::size_t(j)];
    one.plant.M = L.m;
    one.plant.L = L.lc;
    one.plant.K = L.K;
    one.plant.I = L.I;
    one.plant.J = L.J;
    one.plant.g = s.plant.g;
    one.plant.u_min = L.u_min;
    one.plant.u_max = L.u_max;
    one.model = one.plant;
    one.reference = s.reference[std::size_t(j)];
    one.timing = s.timing;
    one.controller = s.controller;
    if (!s.kc.empty()) one.controller.kc = s.kc[std::size_t(j)];
    try {
      validate(one);
    } catch (const ScenarioError& e) {
      if (e.key() == "controller.kc" && !s.kc.empty())
        throw ScenarioError("controller.kc[" + std::to_string(j) + "]",
                            std::string(e.what()).substr(e.key().size() + 2));
      if (e.key().rfind("reference", 0) == 0)
        throw ScenarioError("reference.joints[" + std::to_string(j) + "]" + e.key().substr(9),
                            std::string(e.what()).substr(e.key().size() + 2));
      throw;
    }
  }
  if (s.controller.learning_mode != LearningMode::Learn)
    throw ScenarioError("controller.learning_mode", "not available for arms (only learn)");
  if (s.controller.model_adaptation && s.controller.model_adaptation->reanchor_time > 0)
    throw ScenarioError("controller.model_adaptation.reanchor_time", "not available for arms");
  if (!(std::isfinite(s.channel_gain) && s.channel_gain >= 0))
    throw ScenarioError("controller.channel_gain", "must be > 0 (got " + num(s.channel_gain) + ")");
  const ArmState& x = s.initial_state;
  for (int j = 0; j < n; ++j) {
    const double v[4] = {x.q[std::size_t(j)], x.qd[std::size_t(j)], x.th[std::size_t(j)], x.thd[std::size_t(j)]};
    for (double c : v)
      if (!std::isfinite(c))
        throw ScenarioError("plant.initial_state", "joint " + std::to_string(j) + ": not finite");
  }
}

ArmScenario to_arm(const Scenario& s) {
  if (s.plant.initial_drift) throw std::invalid_argument("plant.initial_drift: not available for arms");
  if (s.plant.measurement) throw std::invalid_argument("plant.measurement: not available for arms");
  const auto link = [](const FlexibleJointParams& f, double u_min, double u_max) {
    return Link{f.M, f.L, f.L, f.I, f.K, f.J, u_min, u_max};
  };
  ArmScenario a;
  a.name = s.name;
  a.plant.g = s.plant.g;
  a.plant.links = {link(s.plant, s.plant.u_min, s.plant.u_max)};
  a.model.g = s.model.g;
  a.model.links = {link(s.model, s.plant.u_min, s.plant.u_max)};
  a.reference = {s.reference};
  a.timing = s.timing;
  a.controller = s.controller;
  if (s.controller.kc) a.kc = {*s.controller.kc};
  a.initial_state.q[0] = s.plant.initial_state[0];
  a.initial_state.qd[0] = s.plant.initial_state[1];
  a.initial_state.th[0] = s.plant.initial_state[2];
  a.initial_state.thd[0] = s.plant.initial_state[3];
  return a;
}

JointVec<double> gravity_balance(const ArmParams& p, const JointVec<double>& q) {
  const ArmDynamics dyn(p);
  const JointVec<double> g = dyn.inverse_dynamics(q, JointVec<double>{}, JointVec<double>{}, true);
  JointVec<double> th{};
  for (int j = 0; j < p.n(); ++j)
    th[std::size_t(j)] = q[std::size_t(j)] + g[std::size_t(j)] / p.links[std::size_t(j)].K;
  return th;
}

ArmController::ArmController(const ArmScenario& s)
    : sc_(s),
      nj_(s.n()),
      n_(s.timing.ticks()),
      dt_(s.timing.dt),
      Ts_(s.timing.Ts),
      model_(s.model),
      sat_(s.plant),
      basis_(s.controller.fuzzy_width) {
  const JointMat<double> M0 = model_.mass_matrix(JointVec<double>{});
  for (int j = 0; j < nj_; ++j) {
    const std::size_t k = std::size_t(j);
    K_[k] = s.model.links[k].K;
    J_[k] = s.model.links[k].J;
    D_[k] = s.channel_gain > 0 ? s.channel_gain : K_[k] / (J_[k] * M0[k][k]);
    ControllerParams p = s.controller;
    if (!s.kc.empty()) p.kc = s.kc[k];
    else p.kc.reset();
    laws_.push_back(make_law(p));
  }
  if (const auto& ma = s.controller.model_adaptation) ident_.emplace(*ma, s.model, dt_);
  ref_.resize(std::size_t(nj_));
  er_.resize(std::size_t(nj_));
  learn_.resize(std::size_t(nj_));
  sig_.resize(std::size_t(nj_));
}

void ArmController::transform(const ArmState& x, JointVec<double>& z3, JointVec<double>& z4) const {
  JointVec<double> tau{};
  for (int j = 0; j < nj_; ++j) {
    const std::size_t k = std::size_t(j);
    tau[k] = K_[k] * (x.th[k] - x.q[k]);
  }
  z3 = model_.forward_dynamics(x.q, x.qd, tau);
  // d/dt along q' = qd, q'' = z3, theta' = thd: the same code on dual numbers.
  JointVec<Dual> q{}, qd{}, td{};
  for (int j = 0; j < nj_; ++j) {
    const std::size_t k = std::size_t(j);
    q[k] = Dual{x.q[k], x.qd[k]};
    qd[k] = Dual{x.qd[k], z3[k]};
    td[k] = Dual{tau[k], K_[k] * (x.thd[k] - x.qd[k])};
  }
  const JointVec<Dual> z = model_.forward_dynamics(q, qd, td);
  for (int j = 0; j < nj_; ++j) z4[std::size_t(j)] = z[std::size_t(j)].d;
}

void ArmController::begin_iteration(int k, const std::vector<LearningTrajectory>* prev) {
  if (prev && int(prev->size()) != nj_)
    throw std::invalid_argument("ArmController: " + std::to_string(prev->size()) +
                                " learned trajectories for " + std::to_string(nj_) + " joints");
  if (int(learn_.size()) != nj_) learn_.resize(std::size_t(nj_));
  if (ident_) {
    ident_->begin_iteration(prev ? &(*prev)[0].model : nullptr);
    model_.set_inertial(ident_->used());
  }
  for (LearningTrajectory& lt : learn_) lt.model.clear();
  fig_ = ArmFigures{};
  fig_.iteration = k;
  fig_.joints.assign(std::size_t(nj_), JointFigures{});
  for (int j = 0; j < nj_; ++j) {
    const std::size_t q = std::size_t(j);
    laws_[q]->begin_iteration(prev ? &(*prev)[q] : nullptr, n_, dt_);
    ref_[q] = ReferenceStepper(Reference(sc_.reference[q], k), dt_);
    LearningTrajectory& lt = learn_[q];
    lt.iteration = k;
    if (lt.samples() != std::size_t(n_) + 1 || lt.theta.size() != (std::size_t(n_) + 1) * kRules)
      lt.resize(n_);
  }
  next_tick_ = 0;
  pending_ = -1;
  done_ = false;
}

void ArmController::record(int i) {
  for (int j = 0; j < nj_; ++j) {
    const ControlLaw& law = *laws_[std::size_t(j)];
    LearningTrajectory& lt = learn_[std::size_t(j)];
    const Basis& th = law.theta();
    double* dst = lt.theta_at(i);
    for (int l = 0; l < kRules; ++l) dst[l] = th[std::size_t(l)];
    lt.delta[std::size_t(i)] = law.delta();
  }
}

// The iteration ends at tick i: the estimates are held for ticks i..n.
void ArmController::end(int i) {
  for (int t = i; t <= n_; ++t) record(t);
  for (int j = 0; j < nj_; ++j) {
    fig_.joints[std::size_t(j)].delta_T = laws_[std::size_t(j)]->delta();
    fig_.joints[std::size_t(j)].theta_T = laws_[std::size_t(j)]->theta();
  }
  if (ident_) ident_->state_into(learn_[0].model);
  done_ = true;
}

ArmTick ArmController::control(int i, const ArmState& x) {
  if (done_) throw std::logic_error("ArmController::control: iteration is over");
  if (pending_ >= 0 || i != next_tick_)
    throw std::logic_error("ArmController::control: tick " + std::to_string(i) + ", expected " +
                           std::to_string(next_tick_));
  const double t = i * dt_;
  if (ident_) {  // the identified chain (tick i's measurement included)
    ident_->observe(i, x);
    model_.set_inertial(ident_->used());
  }
  JointVec<double> z3{}, z4{};
  transform(x, z3, z4);
  const auto& lam = sc_.controller.lambda;
  ArmTick out;
  bool finite = true;
  for (int j = 0; j < nj_; ++j) {
    const std::size_t k = std::size_t(j);
    const ReferenceSample r = ref_[k].at_tick(i);
    const std::array<double, 4> e{x.q[k] - r.y, x.qd[k] - r.yd, z3[k] - r.ydd, z4[k] - r.yddd};
    if (i == 0) er_[k] = ErrorTrajectory(e, Ts_);
    const std::array<double, 4> er = er_[k].at(t);
    const double eps1 = e[0] - er[0];
    const double s = lam[0] * eps1 + lam[1] * (e[1] - er[1]) + lam[2] * (e[2] - er[2]) + (e[3] - er[3]);
    sig_[k] = TickSignals{eps1, s, basis_(State{x.q[k], x.qd[k], x.th[k], x.thd[k]})};
    out.y_d[k] = r.y;
    out.e1[k] = e[0];
    out.eps1[k] = eps1;
    out.s[k] = s;
    JointFigures& f = fig_.joints[k];
    const double a1 = std::fabs(eps1);
    if (a1 > f.J) f.J = a1;
    if (t >= Ts_ - 1e-12 && std::fabs(e[0]) > f.max_abs_e1_after_Ts) f.max_abs_e1_after_Ts = std::fabs(e[0]);
    if (!std::isfinite(a1)) finite = false;
  }
  if (!finite) {
    fig_.nonfinite_tick = i;
    end(i);
    return out;
  }
  // The band of every joint: a law that enforces it (M1) aborts the iteration at tick i.
  if (!sc_.kc.empty()) {
    for (int j = 0; j < nj_; ++j) {
      if (std::fabs(out.eps1[std::size_t(j)]) < sc_.kc[std::size_t(j)]) continue;
      fig_.violated = true;
      if (laws_[std::size_t(j)]->aborts_on_violation()) {
        fig_.abort_tick = i;
        fig_.abort_joint = j;
        end(i);
        out.abort = true;
        return out;
      }
    }
  }
  JointVec<double> v{};
  for (int j = 0; j < nj_; ++j) v[std::size_t(j)] = D_[std::size_t(j)] * laws_[std::size_t(j)]->control(sig_[std::size_t(j)]);
  // M(q) D v is the chain's torque for the accelerations D v at rest (one Newton-Euler pass).
  const JointVec<double> Mv = model_.inverse_dynamics(x.q, JointVec<double>{}, v, false);
  for (int a = 0; a < nj_; ++a) {
    const double u = J_[std::size_t(a)] / K_[std::size_t(a)] * Mv[std::size_t(a)];
    out.u[std::size_t(a)] = u;
    if (!std::isfinite(u)) finite = false;
    if (sat_.sat(a, u) != u) ++fig_.joints[std::size_t(a)].saturated_ticks;
  }
  if (!finite) {
    fig_.nonfinite_tick = i;
    end(i);
    return out;
  }
  record(i);
  pending_ = i;
  return out;
}

void ArmController::advance() {
  if (pending_ < 0) return;
  const int i = pending_;
  pending_ = -1;
  if (i < n_) {
    for (int j = 0; j < nj_; ++j) laws_[std::size_t(j)]->advance(i, sig_[std::size_t(j)], dt_);
    next_tick_ = i + 1;
  } else {
    end(n_);
  }
}

}  // namespace fjm

#include "fjm/core/arm_identifier.hpp"

#include <cmath>

namespace fjm {

ArmIdentifier::ArmIdentifier(const ModelAdaptation& p, const ArmParams& nominal, double dt)
    : dyn_(nominal),
      n_(nominal.n()),
      np_(ArmDynamics::kParamsPerLink * nominal.n()),
      dt_(dt),
      c_(1.0 - std::exp(-p.filter_bandwidth * dt)),
      lambda_(p.forgetting),
      warmup_(int(std::ceil(10.0 / (p.filter_bandwidth * dt)))),
      pi0_(dyn_.inertial()) {
  for (double v : pi0_) prior_var_.push_back((p.prior_std * v) * (p.prior_std * v));
  const JointMat<double> M0 = dyn_.mass_matrix(JointVec<double>{});
  for (int j = 0; j < n_; ++j) {
    const double s = p.accel_noise * M0[std::size_t(j)][std::size_t(j)];
    sigma2_.push_back(s * s);
  }
  begin_iteration(nullptr);
}

void ArmIdentifier::begin_iteration(const std::vector<double>* carried) {
  const std::size_t np = std::size_t(np_);
  P_.assign(np * np, 0.0);
  if (carried && int(carried->size()) == state_dim()) {
    pi_.assign(carried->begin(), carried->begin() + np_);
    std::size_t k = np;
    for (std::size_t a = 0; a < np; ++a)
      for (std::size_t b = a; b < np; ++b) P_[a * np + b] = P_[b * np + a] = (*carried)[k++];
  } else {
    pi_ = pi0_;
    for (std::size_t a = 0; a < np; ++a) P_[a * np + a] = prior_var_[a];
  }
  used_ = pi_;
  last_tick_ = -1;
  fY_.assign(std::size_t(n_) * np, 0.0);
  ft_.assign(std::size_t(n_), 0.0);
}

void ArmIdentifier::observe(int tick, const ArmState& x) {
  if (tick != last_tick_ + 1) return;  // out of order: ignored
  last_tick_ = tick;
  if (tick >= 2) {
    JointVec<double> qdd{};
    for (int j = 0; j < n_; ++j)
      qdd[std::size_t(j)] = (x.qd[std::size_t(j)] - prev2_.qd[std::size_t(j)]) / (2.0 * dt_);
    const ArmDynamics::Regressor Y = dyn_.regressor(prev1_.q, prev1_.qd, qdd);
    const auto& links = dyn_.params().links;
    const std::size_t np = std::size_t(np_);
    const bool first = tick == 2;
    for (int j = 0; j < n_; ++j) {
      const std::size_t r = std::size_t(j);
      const double tau = links[r].K * (prev1_.th[r] - prev1_.q[r]);
      ft_[r] = first ? tau : ft_[r] + c_ * (tau - ft_[r]);
      for (std::size_t col = 0; col < np; ++col) {
        double& f = fY_[r * np + col];
        f = first ? Y[r][col] : f + c_ * (Y[r][col] - f);
      }
    }
    if (tick >= warmup_) {
      std::vector<double> g(np);
      for (int j = 0; j < n_; ++j) {
        const double* phi = &fY_[std::size_t(j) * np];
        double pred = 0, r = sigma2_[std::size_t(j)];
        for (std::size_t a = 0; a < np; ++a) {
          double v = 0;
          for (std::size_t b = 0; b < np; ++b) v += P_[a * np + b] * phi[b];
          g[a] = v;
          pred += phi[a] * pi_[a];
        }
        for (std::size_t a = 0; a < np; ++a) r += phi[a] * g[a];
        const double innov = (ft_[std::size_t(j)] - pred) / r;
        for (std::size_t a = 0; a < np; ++a) pi_[a] += g[a] * innov;
        for (std::size_t a = 0; a < np; ++a)
          for (std::size_t b = 0; b < np; ++b) P_[a * np + b] -= g[a] * g[b] / r;
      }
      if (lambda_ < 1)
        for (double& v : P_) v /= lambda_;
      for (std::size_t a = 0; a < np; ++a) {
        const double v0 = pi0_[a];
        const double v = pi_[a];
        used_[a] = v0 > 0 ? (v < 0.5 * v0 ? 0.5 * v0 : (v > 2 * v0 ? 2 * v0 : v)) : v;
      }
    }
  }
  prev2_ = prev1_;
  prev1_ = x;
}

void ArmIdentifier::state_into(std::vector<double>& out) const {
  out.assign(pi_.begin(), pi_.end());
  const std::size_t np = std::size_t(np_);
  for (std::size_t a = 0; a < np; ++a)
    for (std::size_t b = a; b < np; ++b) out.push_back(P_[a * np + b]);
}

}  // namespace fjm

// An n-link serial arm with elastic joints in a vertical plane (Spong's reduced model), vectors
// over joints:
//
//     M(q) q'' + C(q, q') q' + g(q) = K (theta - q)
//     J theta'' + K (theta - q)     = sat(u)
//
// q_i is joint i's angle relative to link i-1 (link 1: to the downward vertical, so that q = 0
// hangs down and g_1 = m g lc sin q for one link: the paper's plant (1)-(3) with m = M, lc = L,
// I_1 = I). The chain's dynamics are computed in closed form by the recursive Newton-Euler
// algorithm of a planar chain, templated on the scalar so that the same code gives exact time
// derivatives with dual numbers (the controller's z4). No allocation: at most kMaxJoints joints.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "fjm/core/fastmath.hpp"

namespace fjm {

inline constexpr int kMaxJoints = 7;

// One link and its joint: mass m, length l (joint to next joint), centre of mass lc from its
// joint, inertia I about its own joint (I >= m lc^2); joint stiffness K, motor inertia J, the
// motor torque's bounds.
struct Link {
  double m = 0, l = 0, lc = 0, I = 0, K = 0, J = 0;
  double u_min = 0, u_max = 0;
};

struct ArmParams {
  std::vector<Link> links;
  double g = 9.8;
  int n() const { return int(links.size()); }
};

template <class T>
using JointVec = std::array<T, kMaxJoints>;
template <class T>
using JointMat = std::array<std::array<T, kMaxJoints>, kMaxJoints>;

// A forward-mode dual number v + d eps (eps^2 = 0): d is the derivative along one direction.
struct Dual {
  double v = 0, d = 0;
  Dual() = default;
  Dual(double value, double deriv = 0) : v(value), d(deriv) {}
};
inline Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator-(Dual a) { return {-a.v, -a.d}; }
inline Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
inline Dual dual_sqrt(Dual a) {
  const double r = std::sqrt(a.v);
  return {r, a.d / (2.0 * r)};
}

struct ScalarSinCos {
  template <class T>
  struct Result {
    T s, c;
  };
  static Result<double> of(double x) {
    const auto p = fm::sincos(x);
    return {p.sin, p.cos};
  }
  static Result<Dual> of(const Dual& x) {
    const auto p = fm::sincos(x.v);
    return {Dual{p.sin, p.cos * x.d}, Dual{p.cos, -p.sin * x.d}};
  }
};
inline double scalar_sqrt(double x) { return std::sqrt(x); }
inline Dual scalar_sqrt(const Dual& x) { return dual_sqrt(x); }

// The rigid chain's inverse dynamics and mass matrix (no joint elasticity, no motors).
class ArmDynamics {
 public:
  explicit ArmDynamics(const ArmParams& p);
  int n() const { return n_; }
  const ArmParams& params() const { return p_; }

  // tau = M(q) qdd + C(q, qd) qd + gravity * g(q) (the recursive Newton-Euler algorithm).
  // @pre q, qd, qdd hold n() entries (the rest is not read).
  template <class T>
  JointVec<T> inverse_dynamics(const JointVec<T>& q, const JointVec<T>& qd,
                               const JointVec<T>& qdd, bool gravity) const;
  // M(q), symmetric positive definite (columns from inverse_dynamics with unit accelerations).
  template <class T>
  JointMat<T> mass_matrix(const JointVec<T>& q) const;
  // q'' = M(q)^-1 (tau - C(q, qd) qd - g(q)) by the articulated-body algorithm (O(n), no M).
  template <class T>
  JointVec<T> forward_dynamics(const JointVec<T>& q, const JointVec<T>& qd,
                               const JointVec<T>& tau) const;
  // Kinetic plus gravitational potential energy of the rigid chain (potential 0 at q = 0).
  double energy(const JointVec<double>& q, const JointVec<double>& qd) const;

  // x = A^-1 b for a symmetric positive definite A (Cholesky; n x n).
  template <class T>
  static JointVec<T> solve_spd(JointMat<T> A, JointVec<T> b, int n);

  // The dynamics are linear in the inertial parameters pi = (m_i, m_i lc_i, I_i) of every link
  // (3 n values, link 1 first): tau = Y(q, qd, qdd) pi, gravity included.
  static constexpr int kParamsPerLink = 3;
  std::vector<double> inertial() const;
  // @pre pi.size() == 3 n(); lengths, joints and gravity stay.
  void set_inertial(const std::vector<double>& pi);
  // Y, n rows of 3 n columns: row j, column 3 i + c is joint j's torque per unit of link i's
  // parameter c (m, m lc, I).
  using Regressor = std::array<std::array<double, kParamsPerLink * kMaxJoints>, kMaxJoints>;
  Regressor regressor(const JointVec<double>& q, const JointVec<double>& qd,
                      const JointVec<double>& qdd) const;

 private:
  ArmParams p_;
  int n_;
  // Per link: mass, first moment m lc, inertia about the joint.
  std::array<double, kMaxJoints> m_{}, h_{}, I_{};
};

// The arm's state: q, q', theta, theta' of every joint.
struct ArmState {
  JointVec<double> q{}, qd{}, th{}, thd{};
};

// The plant: the elastic-joint arm integrated by classic RK4 with sat(u) held over the step.
class ArmPlant {
 public:
  explicit ArmPlant(const ArmParams& p) : dyn_(p) {}
  int n() const { return dyn_.n(); }
  const ArmDynamics& dynamics() const { return dyn_; }
  double sat(int j, double u) const {
    const Link& L = dyn_.params().links[std::size_t(j)];
    return u < L.u_min ? L.u_min : (u > L.u_max ? L.u_max : u);
  }
  // x' for held (already saturated) torques.
  ArmState derivative(const ArmState& x, const JointVec<double>& u_sat) const;
  ArmState rk4_step(const ArmState& x, const JointVec<double>& u_sat, double dt) const;
  // Total energy: the chain's, the springs' and the motors' kinetic energy.
  double energy(const ArmState& x) const;

 private:
  ArmDynamics dyn_;
};

}  // namespace fjm

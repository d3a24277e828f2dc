#include "fjm/core/arm.hpp"

#include <cmath>
#include <string>

namespace fjm {

ArmDynamics::ArmDynamics(const ArmParams& p) : p_(p), n_(p.n()) {
  if (n_ < 1 || n_ > kMaxJoints)
    throw std::invalid_argument("ArmDynamics: 1 to " + std::to_string(kMaxJoints) +
                                " links, got " + std::to_string(n_));
  for (int i = 0; i < n_; ++i) {
    const Link& L = p_.links[std::size_t(i)];
    m_[std::size_t(i)] = L.m;
    h_[std::size_t(i)] = L.m * L.lc;
    I_[std::size_t(i)] = L.I;
  }
}

std::vector<double> ArmDynamics::inertial() const {
  std::vector<double> pi;
  for (int i = 0; i < n_; ++i) {
    pi.push_back(m_[std::size_t(i)]);
    pi.push_back(h_[std::size_t(i)]);
    pi.push_back(I_[std::size_t(i)]);
  }
  return pi;
}

void ArmDynamics::set_inertial(const std::vector<double>& pi) {
  for (int i = 0; i < n_; ++i) {
    m_[std::size_t(i)] = pi[std::size_t(3 * i)];
    h_[std::size_t(i)] = pi[std::size_t(3 * i + 1)];
    I_[std::size_t(i)] = pi[std::size_t(3 * i + 2)];
  }
}

// Planar recursive Newton-Euler. Link i's direction u_i = (sin phi_i, -cos phi_i) with phi_i the
// sum of the joint angles up to i (q = 0 hangs down); a point r along link i accelerates with
// a_o + r t_i, t_i = alpha_i n_i - w_i^2 u_i, n_i = (cos phi_i, sin phi_i). Gravity enters as an
// upward acceleration g of the base. Link i's inertial force is F_i = m_i a_o + h_i t_i and its
// moment about its joint I_i alpha_i + h_i u_i x a_o (h = m lc; I about the joint); backward,
// f_i = f_{i+1} + F_i and tau_i = tau_{i+1} + l_i u_i x f_{i+1} + that moment.
template <class T>
JointVec<T> ArmDynamics::inverse_dynamics(const JointVec<T>& q, const JointVec<T>& qd,
                                          const JointVec<T>& qdd, bool gravity) const {
  std::array<T, kMaxJoints> s{}, c{}, Fx{}, Fy{}, mo{};
  T phi = T(0), w = T(0), alpha = T(0);
  T aox = T(0), aoy = T(gravity ? p_.g : 0.0);
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = std::size_t(i);
    phi = phi + q[k];
    w = w + qd[k];
    alpha = alpha + qdd[k];
    const auto sc = ScalarSinCos::of(phi);
    s[k] = sc.s;
    c[k] = sc.c;
    const T w2 = w * w;
    const T tx = alpha * sc.c - w2 * sc.s;  // alpha n - w^2 u
    const T ty = alpha * sc.s + w2 * sc.c;
    // u x v = u_x v_y - u_y v_x = s v_y + c v_x for u = (s, -c).
    Fx[k] = T(m_[k]) * aox + T(h_[k]) * tx;
    Fy[k] = T(m_[k]) * aoy + T(h_[k]) * ty;
    mo[k] = T(I_[k]) * alpha + T(h_[k]) * (sc.s * aoy + sc.c * aox);
    const double l = p_.links[k].l;
    aox = aox + T(l) * tx;
    aoy = aoy + T(l) * ty;
  }
  JointVec<T> tau{};
  T fx = T(0), fy = T(0), tn = T(0);
  for (int i = n_ - 1; i >= 0; --i) {
    const std::size_t k = std::size_t(i);
    const T t = tn + T(p_.links[k].l) * (s[k] * fy + c[k] * fx) + mo[k];
    tau[k] = t;
    fx = fx + Fx[k];
    fy = fy + Fy[k];
    tn = t;
  }
  return tau;
}

ArmDynamics::Regressor ArmDynamics::regressor(const JointVec<double>& q, const JointVec<double>& qd,
                                              const JointVec<double>& qdd) const {
  std::array<double, kMaxJoints> s{}, c{}, ax{}, ay{}, tx{}, ty{}, al{};
  double phi = 0, w = 0, alpha = 0, aox = 0, aoy = p_.g;
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = std::size_t(i);
    phi += q[k];
    w += qd[k];
    alpha += qdd[k];
    const auto sc = fm::sincos(phi);
    s[k] = sc.sin;
    c[k] = sc.cos;
    ax[k] = aox;
    ay[k] = aoy;
    tx[k] = alpha * sc.cos - w * w * sc.sin;
    ty[k] = alpha * sc.sin + w * w * sc.cos;
    al[k] = alpha;
    aox += p_.links[k].l * tx[k];
    aoy += p_.links[k].l * ty[k];
  }
  Regressor Y{};
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = std::size_t(i);
    // Link i's force and moment per unit of m, h, I.
    const double F[3][2] = {{ax[k], ay[k]}, {tx[k], ty[k]}, {0, 0}};
    const double M[3] = {0, s[k] * ay[k] + c[k] * ax[k], al[k]};
    for (int p = 0; p < kParamsPerLink; ++p) {
      const std::size_t col = std::size_t(kParamsPerLink * i + p);
      double t = M[p];
      Y[k][col] = t;
      for (int j = i - 1; j >= 0; --j) {
        const std::size_t b = std::size_t(j);
        t += p_.links[b].l * (s[b] * F[p][1] + c[b] * F[p][0]);
        Y[b][col] = t;
      }
    }
  }
  return Y;
}

template <class T>
JointMat<T> ArmDynamics::mass_matrix(const JointVec<T>& q) const {
  JointMat<T> M{};
  const JointVec<T> zero{};
  for (int j = 0; j < n_; ++j) {
    JointVec<T> e{};
    e[std::size_t(j)] = T(1);
    const JointVec<T> col = inverse_dynamics(q, zero, e, false);
    for (int i = 0; i < n_; ++i) M[std::size_t(i)][std::size_t(j)] = col[std::size_t(i)];
  }
  // Exactly symmetric (the columns agree to rounding): the lower triangle is mirrored.
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j) M[std::size_t(i)][std::size_t(j)] = M[std::size_t(j)][std::size_t(i)];
  return M;
}

template <class T>
JointVec<T> ArmDynamics::solve_spd(JointMat<T> A, JointVec<T> b, int n) {
  // A = L L^T in place (lower triangle), then forward and back substitution.
  for (int j = 0; j < n; ++j) {
    T d = A[std::size_t(j)][std::size_t(j)];
    for (int k = 0; k < j; ++k) d = d - A[std::size_t(j)][std::size_t(k)] * A[std::size_t(j)][std::size_t(k)];
    const T r = scalar_sqrt(d);
    A[std::size_t(j)][std::size_t(j)] = r;
    for (int i = j + 1; i < n; ++i) {
      T v = A[std::size_t(i)][std::size_t(j)];
      for (int k = 0; k < j; ++k) v = v - A[std::size_t(i)][std::size_t(k)] * A[std::size_t(j)][std::size_t(k)];
      A[std::size_t(i)][std::size_t(j)] = v / r;
    }
  }
  for (int i = 0; i < n; ++i) {
    T v = b[std::size_t(i)];
    for (int k = 0; k < i; ++k) v = v - A[std::size_t(i)][std::size_t(k)] * b[std::size_t(k)];
    b[std::size_t(i)] = v / A[std::size_t(i)][std::size_t(i)];
  }
  for (int i = n - 1; i >= 0; --i) {
    T v = b[std::size_t(i)];
    for (int k = i + 1; k < n; ++k) v = v - A[std::size_t(k)][std::size_t(i)] * b[std::size_t(k)];
    b[std::size_t(i)] = v / A[std::size_t(i)][std::size_t(i)];
  }
  return b;
}

// The articulated-body algorithm of a planar chain in ground coordinates: every motion vector
// (w, v_O) and force vector (n_O, f) is taken about the world origin O. Joint i at p_i has the
// motion subspace S_i = (1, p_y, -p_x); link i's spatial inertia about O, with h = m lc and I
// about its joint, is [[I + m |p|^2 + 2 h p.u, -(m p_y + h u_y), m p_x + h u_x], [., m, 0],
// [., 0, m]] (linear in m, h, I). Gravity is an upward acceleration g of the base. O(n).
template <class T>
JointVec<T> ArmDynamics::forward_dynamics(const JointVec<T>& q, const JointVec<T>& qd,
                                          const JointVec<T>& tau) const {
  using V3 = std::array<T, 3>;
  using M3 = std::array<V3, 3>;
  std::array<V3, kMaxJoints> S{}, c{}, pA{}, U{};
  std::array<M3, kMaxJoints> IA{};
  std::array<T, kMaxJoints> D{}, u{};
  // Motion x motion and motion x* force, planar (w along z; linear parts in the plane).
  const auto crm = [](const V3& v, const V3& m) {
    return V3{T(0), v[2] * m[0] - v[0] * m[2], v[0] * m[1] - v[1] * m[0]};
  };
  const auto crf = [](const V3& v, const V3& f) {
    return V3{v[1] * f[2] - v[2] * f[1], -(v[0] * f[2]), v[0] * f[1]};
  };
  const auto mul = [](const M3& A, const V3& x) {
    V3 r{};
    for (int a = 0; a < 3; ++a) r[a] = A[a][0] * x[0] + A[a][1] * x[1] + A[a][2] * x[2];
    return r;
  };
  T phi = T(0), px = T(0), py = T(0);
  V3 v{T(0), T(0), T(0)};
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = std::size_t(i);
    phi = phi + q[k];
    const auto sc = ScalarSinCos::of(phi);
    const T ux = sc.s, uy = T(0) - sc.c;
    S[k] = V3{T(1), py, T(0) - px};
    const V3 vj{S[k][0] * qd[k], S[k][1] * qd[k], S[k][2] * qd[k]};
    v = V3{v[0] + vj[0], v[1] + vj[1], v[2] + vj[2]};
    c[k] = crm(v, vj);
    const T m = T(m_[k]), h = T(h_[k]);
    const T mcx = m * px + h * ux, mcy = m * py + h * uy;
    const T Io = T(I_[k]) + m * (px * px + py * py) + T(2) * h * (px * ux + py * uy);
    IA[k] = M3{V3{Io, T(0) - mcy, mcx}, V3{T(0) - mcy, m, T(0)}, V3{mcx, T(0), m}};
    pA[k] = crf(v, mul(IA[k], v));
    const double l = p_.links[k].l;
    px = px + T(l) * ux;
    py = py + T(l) * uy;
  }
  for (int i = n_ - 1; i >= 0; --i) {
    const std::size_t k = std::size_t(i);
    U[k] = mul(IA[k], S[k]);
    D[k] = S[k][0] * U[k][0] + S[k][1] * U[k][1] + S[k][2] * U[k][2];
    u[k] = tau[k] - (S[k][0] * pA[k][0] + S[k][1] * pA[k][1] + S[k][2] * pA[k][2]);
    if (i == 0) break;
    M3 Ia = IA[k];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) Ia[a][b] = Ia[a][b] - U[k][a] * U[k][b] / D[k];
    const V3 Iac = mul(Ia, c[k]);
    const T ud = u[k] / D[k];
    for (int a = 0; a < 3; ++a) {
      pA[k - 1][a] = pA[k - 1][a] + pA[k][a] + Iac[a] + U[k][a] * ud;
      for (int b = 0; b < 3; ++b) IA[k - 1][a][b] = IA[k - 1][a][b] + Ia[a][b];
    }
  }
  JointVec<T> qdd{};
  V3 a{T(0), T(0), T(p_.g)};
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = std::size_t(i);
    const V3 ap{a[0] + c[k][0], a[1] + c[k][1], a[2] + c[k][2]};
    qdd[k] = (u[k] - (U[k][0] * ap[0] + U[k][1] * ap[1] + U[k][2] * ap[2])) / D[k];
    a = V3{ap[0] + S[k][0] * qdd[k], ap[1] + S[k][1] * qdd[k], ap[2] + S[k][2] * qdd[k]};
  }
  return qdd;
}

double ArmDynamics::energy(const JointVec<double>& q, const JointVec<double>& qd) const {
  const JointMat<double> M = mass_matrix(q);
  double kin = 0;
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) kin += 0.5 * qd[std::size_t(i)] * M[std::size_t(i)][std::size_t(j)] * qd[std::size_t(j)];
  // Height of each centre of mass above its height at q = 0 (hanging down).
  double pot = 0, phi = 0, base = 0, base0 = 0;
  for (int i = 0; i < n_; ++i) {
    const Link& L = p_.links[std::size_t(i)];
    phi += q[std::size_t(i)];
    const double y = base - L.lc * std::cos(phi), y0 = base0 - L.lc;
    pot += L.m * p_.g * (y - y0);
    base -= L.l * std::cos(phi);
    base0 -= L.l;
  }
  return kin + pot;
}

template JointVec<double> ArmDynamics::inverse_dynamics(const JointVec<double>&, const JointVec<double>&,
                                                        const JointVec<double>&, bool) const;
template JointVec<Dual> ArmDynamics::inverse_dynamics(const JointVec<Dual>&, const JointVec<Dual>&,
                                                      const JointVec<Dual>&, bool) const;
template JointMat<double> ArmDynamics::mass_matrix(const JointVec<double>&) const;
template JointMat<Dual> ArmDynamics::mass_matrix(const JointVec<Dual>&) const;
template JointVec<double> ArmDynamics::forward_dynamics(const JointVec<double>&, const JointVec<double>&,
                                                        const JointVec<double>&) const;
template JointVec<Dual> ArmDynamics::forward_dynamics(const JointVec<Dual>&, const JointVec<Dual>&,
                                                      const JointVec<Dual>&) const;
template JointVec<double> ArmDynamics::solve_spd(JointMat<double>, JointVec<double>, int);
template JointVec<Dual> ArmDynamics::solve_spd(JointMat<Dual>, JointVec<Dual>, int);

ArmState ArmPlant::derivative(const ArmState& x, const JointVec<double>& u_sat) const {
  const int n = dyn_.n();
  const auto& links = dyn_.params().links;
  JointVec<double> spring{};
  for (int i = 0; i < n; ++i)
    spring[std::size_t(i)] = links[std::size_t(i)].K * (x.th[std::size_t(i)] - x.q[std::size_t(i)]);
  ArmState d;
  d.q = x.qd;
  d.qd = dyn_.forward_dynamics(x.q, x.qd, spring);
  d.th = x.thd;
  for (int i = 0; i < n; ++i)
    d.thd[std::size_t(i)] = (u_sat[std::size_t(i)] - spring[std::size_t(i)]) / links[std::size_t(i)].J;
  return d;
}

namespace {
ArmState axpy(const ArmState& x, double h, const ArmState& k, int n) {
  ArmState r;
  for (int i = 0; i < n; ++i) {
    const std::size_t j = std::size_t(i);
    r.q[j] = x.q[j] + h * k.q[j];
    r.qd[j] = x.qd[j] + h * k.qd[j];
    r.th[j] = x.th[j] + h * k.th[j];
    r.thd[j] = x.thd[j] + h * k.thd[j];
  }
  return r;
}
double rk4_sum(double x, double h6, double a, double b, double c, double d) {
  return x + h6 * (a + 2.0 * b + 2.0 * c + d);
}
}  // namespace

ArmState ArmPlant::rk4_step(const ArmState& x, const JointVec<double>& u_sat, double dt) const {
  const int n = dyn_.n();
  const double h2 = 0.5 * dt, h6 = dt / 6.0;
  const ArmState k1 = derivative(x, u_sat);
  const ArmState k2 = derivative(axpy(x, h2, k1, n), u_sat);
  const ArmState k3 = derivative(axpy(x, h2, k2, n), u_sat);
  const ArmState k4 = derivative(axpy(x, dt, k3, n), u_sat);
  ArmState r;
  for (int i = 0; i < n; ++i) {
    const std::size_t j = std::size_t(i);
    r.q[j] = rk4_sum(x.q[j], h6, k1.q[j], k2.q[j], k3.q[j], k4.q[j]);
    r.qd[j] = rk4_sum(x.qd[j], h6, k1.qd[j], k2.qd[j], k3.qd[j], k4.qd[j]);
    r.th[j] = rk4_sum(x.th[j], h6, k1.th[j], k2.th[j], k3.th[j], k4.th[j]);
    r.thd[j] = rk4_sum(x.thd[j], h6, k1.thd[j], k2.thd[j], k3.thd[j], k4.thd[j]);
  }
  return r;
}

double ArmPlant::energy(const ArmState& x) const {
  double e = dyn_.energy(x.q, x.qd);
  const auto& links = dyn_.params().links;
  for (int i = 0; i < dyn_.n(); ++i) {
    const std::size_t j = std::size_t(i);
    const double d = x.th[j] - x.q[j];
    e += 0.5 * links[j].K * d * d + 0.5 * links[j].J * x.thd[j] * x.thd[j];
  }
  return e;
}

}  // namespace fjm

// The n-link elastic-joint arm (fjm/core/arm.hpp): the chain's dynamics against the textbook
// 2-link formulas, the mass matrix's symmetry and definiteness, M' - 2C skew-symmetric, energy
// conservation without torque, and one link against the paper's plant (1)-(3).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "arm_cases.hpp"
#include "fjm/core/arm.hpp"
#include "fjm/core/plant.hpp"

namespace {

using fjm::ArmDynamics;
using fjm::ArmParams;
using fjm::Dual;
using fjm::JointMat;
using fjm::JointVec;

JointVec<double> random_vec(std::mt19937_64& rng, int n, double a) {
  std::uniform_real_distribution<double> u(-a, a);
  JointVec<double> v{};
  for (int i = 0; i < n; ++i) v[std::size_t(i)] = u(rng);
  return v;
}

TEST(ArmDynamics, TwoLinkMatchesTheTextbookFormulas) {
  const ArmParams p = fjm::testing::arm_links(2);
  const ArmDynamics dyn(p);
  const fjm::Link& a = p.links[0];
  const fjm::Link& b = p.links[1];
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVec<double> q = random_vec(rng, 2, 3.0), qd = random_vec(rng, 2, 2.0);
    const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    // M with I_i about joint i: M11 = I1 + I2 + m2 l1^2 + 2 m2 l1 lc2 cos q2, M12 = I2 + m2 l1 lc2 cos q2.
    const double h = b.m * a.l * b.lc;
    const double M11 = a.I + b.I + b.m * a.l * a.l + 2 * h * c2, M12 = b.I + h * c2, M22 = b.I;
    const JointMat<double> M = dyn.mass_matrix(q);
    EXPECT_NEAR(M[0][0], M11, 1e-12);
    EXPECT_NEAR(M[0][1], M12, 1e-12);
    EXPECT_NEAR(M[1][0], M12, 1e-12);
    EXPECT_NEAR(M[1][1], M22, 1e-12);
    // C q' = [-h s2 (2 q1' q2' + q2'^2), h s2 q1'^2]; g with q = 0 hanging down.
    const JointVec<double> cq = dyn.inverse_dynamics(q, qd, JointVec<double>{}, false);
    EXPECT_NEAR(cq[0], -h * s2 * (2 * qd[0] * qd[1] + qd[1] * qd[1]), 1e-12);
    EXPECT_NEAR(cq[1], h * s2 * qd[0] * qd[0], 1e-12);
    const JointVec<double> g = dyn.inverse_dynamics(q, JointVec<double>{}, JointVec<double>{}, true);
    const double s1 = std::sin(q[0]), s12 = std::sin(q[0] + q[1]);
    EXPECT_NEAR(g[0], (a.m * a.lc + b.m * a.l) * p.g * s1 + b.m * b.lc * p.g * s12, 1e-12);
    EXPECT_NEAR(g[1], b.m * b.lc * p.g * s12, 1e-12);
  }
}

class ArmByLinks : public ::testing::TestWithParam<int> {};

TEST_P(ArmByLinks, MassMatrixIsSymmetricPositiveDefinite) {
  const int n = GetParam();
  const ArmDynamics dyn(fjm::testing::arm_links(n));
  std::mt19937_64 rng(11 + n);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVec<double> q = random_vec(rng, n, 3.0);
    const JointMat<double> M = dyn.mass_matrix(q);
    // The columns come from separate Newton-Euler passes: symmetric before mirroring to 1e-12.
    JointVec<double> e{};
    for (int j = 0; j < n; ++j) {
      e = {};
      e[std::size_t(j)] = 1;
      const JointVec<double> col = dyn.inverse_dynamics(q, JointVec<double>{}, e, false);
      for (int i = 0; i < n; ++i) EXPECT_NEAR(col[std::size_t(i)], M[std::size_t(j)][std::size_t(i)], 1e-12);
    }
    // x^T M x > 0 and M^-1 (M x) == x.
    const JointVec<double> x = random_vec(rng, n, 1.0);
    JointVec<double> Mx{};
    double xMx = 0, xx = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) Mx[std::size_t(i)] += M[std::size_t(i)][std::size_t(j)] * x[std::size_t(j)];
      xMx += x[std::size_t(i)] * Mx[std::size_t(i)];
      xx += x[std::size_t(i)] * x[std::size_t(i)];
    }
    EXPECT_GT(xMx, 1e-3 * xx);
    const JointVec<double> back = ArmDynamics::solve_spd(M, Mx, n);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(back[std::size_t(i)], x[std::size_t(i)], 1e-12);
  }
}

// C from the Christoffel symbols of M (dM/dq_k by dual numbers): C q' equals the Newton-Euler
// velocity terms, and x^T (M' - 2C) x = 0 for every x.
TEST_P(ArmByLinks, MdotMinusTwoCIsSkewSymmetric) {
  const int n = GetParam();
  const ArmDynamics dyn(fjm::testing::arm_links(n));
  std::mt19937_64 rng(23 + n);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVec<double> q = random_vec(rng, n, 3.0), qd = random_vec(rng, n, 2.0);
    // dM[k] = dM/dq_k.
    std::array<JointMat<double>, fjm::kMaxJoints> dM{};
    for (int k = 0; k < n; ++k) {
      JointVec<Dual> qq{};
      for (int i = 0; i < n; ++i) qq[std::size_t(i)] = Dual{q[std::size_t(i)], i == k ? 1.0 : 0.0};
      const JointMat<Dual> M = dyn.mass_matrix(qq);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) dM[std::size_t(k)][std::size_t(i)][std::size_t(j)] = M[std::size_t(i)][std::size_t(j)].d;
    }
    JointMat<double> C{}, Md{};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const auto I = std::size_t(i), J = std::size_t(j), K = std::size_t(k);
          C[I][J] += 0.5 * (dM[K][I][J] + dM[J][I][K] - dM[I][J][K]) * qd[K];
          Md[I][J] += dM[K][I][J] * qd[K];
        }
    const JointVec<double> h = dyn.inverse_dynamics(q, qd, JointVec<double>{}, false);
    for (int i = 0; i < n; ++i) {
      double cq = 0;
      for (int j = 0; j < n; ++j) cq += C[std::size_t(i)][std::size_t(j)] * qd[std::size_t(j)];
      EXPECT_NEAR(cq, h[std::size_t(i)], 1e-11);
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const auto I = std::size_t(i), J = std::size_t(j);
        EXPECT_NEAR(Md[I][J] - 2 * C[I][J], -(Md[J][I] - 2 * C[J][I]), 1e-11);
      }
  }
}

// With u = 0 the arm conserves its energy; RK4 at dt = 0.2 ms keeps it to 1e-10 over 6 s up to
// three links (the light rods of links 4-7 make the chain stiffer: 1e-6).
TEST_P(ArmByLinks, EnergyIsConservedWithoutTorque) {
  const int n = GetParam();
  const fjm::ArmPlant plant(fjm::testing::arm_links(n));
  fjm::ArmState x = fjm::testing::arm_initial_state(fjm::testing::arm_links(n));
  const double e0 = plant.energy(x);
  double worst = 0;
  const double dt = 2e-4;
  for (int i = 0; i < 30000; ++i) {
    x = plant.rk4_step(x, JointVec<double>{}, dt);
    if (i % 100 == 99) worst = std::max(worst, std::fabs(plant.energy(x) - e0) / std::fabs(e0));
  }
  EXPECT_LE(worst, n <= 3 ? 1e-10 : 1e-6) << "relative energy drift over 6 s";
  EXPECT_GT(e0, 0.01);
}

// The dynamics are linear in the inertial parameters: Y(q, qd, qdd) pi is the Newton-Euler torque.
TEST_P(ArmByLinks, RegressorTimesParametersIsTheTorque) {
  const int n = GetParam();
  const ArmDynamics dyn(fjm::testing::arm_links(n));
  const std::vector<double> pi = dyn.inertial();
  ASSERT_EQ(int(pi.size()), 3 * n);
  std::mt19937_64 rng(31 + n);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVec<double> q = random_vec(rng, n, 3.0), qd = random_vec(rng, n, 2.0),
                           qdd = random_vec(rng, n, 5.0);
    const JointVec<double> tau = dyn.inverse_dynamics(q, qd, qdd, true);
    const ArmDynamics::Regressor Y = dyn.regressor(q, qd, qdd);
    for (int j = 0; j < n; ++j) {
      double t = 0;
      for (int c = 0; c < 3 * n; ++c) t += Y[std::size_t(j)][std::size_t(c)] * pi[std::size_t(c)];
      EXPECT_NEAR(t, tau[std::size_t(j)], 1e-11 * (1 + std::fabs(tau[std::size_t(j)])));
    }
  }
  // set_inertial moves the dynamics with the parameters.
  ArmDynamics other = dyn;
  std::vector<double> twice = pi;
  for (double& v : twice) v *= 2;
  other.set_inertial(twice);
  const JointVec<double> q = random_vec(rng, n, 1.0);
  const JointVec<double> a = dyn.inverse_dynamics(q, q, q, true), b = other.inverse_dynamics(q, q, q, true);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(b[std::size_t(j)], 2 * a[std::size_t(j)], 1e-12);
}

// The articulated-body forward dynamics solve M(q) q'' = tau - C q' - g (Cholesky of M).
TEST_P(ArmByLinks, ForwardDynamicsSolvesTheMassMatrix) {
  const int n = GetParam();
  const ArmDynamics dyn(fjm::testing::arm_links(n));
  std::mt19937_64 rng(41 + n);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVec<double> q = random_vec(rng, n, 3.0), qd = random_vec(rng, n, 2.0),
                           tau = random_vec(rng, n, 10.0);
    const JointVec<double> h = dyn.inverse_dynamics(q, qd, JointVec<double>{}, true);
    JointVec<double> rhs{};
    for (int i = 0; i < n; ++i) rhs[std::size_t(i)] = tau[std::size_t(i)] - h[std::size_t(i)];
    const JointVec<double> want = ArmDynamics::solve_spd(dyn.mass_matrix(q), rhs, n);
    const JointVec<double> got = dyn.forward_dynamics(q, qd, tau);
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(got[std::size_t(i)], want[std::size_t(i)], 1e-10 * (1 + std::fabs(want[std::size_t(i)])));
  }
}

INSTANTIATE_TEST_SUITE_P(Links, ArmByLinks, ::testing::Values(1, 2, 3, 6, 7));

// One link: the arm's derivative is the paper's plant (1)-(3) with m = M, lc = L, I_1 = I.
TEST(ArmDynamics, OneLinkIsThePapersPlant) {
  fjm::PlantParams pp;
  pp.M = 2; pp.L = 1; pp.K = 10; pp.I = 0.5; pp.J = 2; pp.g = 9.8; pp.u_min = -8; pp.u_max = 20;
  const fjm::PlantModel paper(pp);
  ArmParams p;
  p.g = 9.8;
  p.links = {fjm::Link{2, 1, 1, 0.5, 10, 2, -8, 20}};
  const fjm::ArmPlant arm(p);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const JointVec<double> v = random_vec(rng, 4, 2.0);
    const fjm::State x{v[0], v[1], v[2], v[3]};
    const double u = v[0] * 5;
    const fjm::State d = paper.derivative(x, u);
    fjm::ArmState ax;
    ax.q[0] = x[0]; ax.qd[0] = x[1]; ax.th[0] = x[2]; ax.thd[0] = x[3];
    const fjm::ArmState ad = arm.derivative(ax, JointVec<double>{u});
    EXPECT_NEAR(ad.q[0], d[0], 1e-14);
    EXPECT_NEAR(ad.qd[0], d[1], 1e-13);
    EXPECT_NEAR(ad.th[0], d[2], 1e-14);
    EXPECT_NEAR(ad.thd[0], d[3], 1e-13);
  }
}

}  // namespace

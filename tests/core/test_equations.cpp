// Unit tests of the equations: desired error trajectory (17)-(18), RK4 order, fuzzy basis,
// reference derivatives, transform, drift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "fjm/core/error_trajectory.hpp"
#include "fjm/core/fuzzy.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/core/reference.hpp"

namespace {

fjm::PlantParams paper_plant() {
  fjm::PlantParams p;
  p.M = 2.0; p.L = 1.0; p.K = 10.0; p.I = 0.5; p.J = 2.0; p.g = 9.8;
  p.u_min = -8.0; p.u_max = 20.0;
  p.initial_state = {0.5, -0.02, 1.45, -0.05};
  return p;
}

// --- desired error trajectory ---------------------------------------------------------------

class ErrorTrajectoryBoundary : public ::testing::TestWithParam<double> {};

TEST_P(ErrorTrajectoryBoundary, MatchesInitialErrorAndVanishesAtTs) {
  const double Ts = GetParam();
  const std::array<double, 4> e0{0.31, -1.7, 4.2, -9.5};
  const fjm::ErrorTrajectory er(e0, Ts);
  // At 0: e_r^(m)(0) = e_{m+1}(0) for m = 0..3, and e_r''''(0) = 0 (gamma_4 = 0).
  for (int m = 0; m < 4; ++m) EXPECT_NEAR(er.derivative(m, 0.0), e0[m], 1e-12) << "m=" << m;
  EXPECT_EQ(er.derivative(4, 0.0), 0.0);
  const auto at0 = er.at(0.0);
  for (int m = 0; m < 4; ++m) EXPECT_DOUBLE_EQ(at0[m], e0[m]);
  // At Ts: value and derivatives 1..4 vanish (relative to the size of the terms involved).
  for (int m = 0; m <= 4; ++m) {
    const double scale = 10.0 * std::pow(1.0 / Ts, m) + 1.0;
    EXPECT_NEAR(er.derivative(m, Ts), 0.0, 1e-9 * scale) << "m=" << m << " Ts=" << Ts;
  }
  // Fifth derivative is not forced to zero: the polynomial really is degree 9.
  EXPECT_GT(std::fabs(er.derivative(5, Ts)), 1e-6);
  // Zero after Ts.
  const auto after = er.at(Ts * (1 + 1e-12) + 1e-12);
  for (double v : after) EXPECT_EQ(v, 0.0);
}

INSTANTIATE_TEST_SUITE_P(SeveralTs, ErrorTrajectoryBoundary, ::testing::Values(0.3, 0.9, 2.5));

TEST(ErrorTrajectory, AtAgreesWithGeneralDerivative) {
  const fjm::ErrorTrajectory er({0.1, 0.2, -0.3, 0.4}, 0.9);
  for (double t : {0.0, 0.13, 0.5, 0.8999}) {
    const auto a = er.at(t);
    for (int m = 0; m < 4; ++m) EXPECT_NEAR(a[m], er.derivative(m, t), 1e-12 * (1 + std::fabs(a[m])));
  }
}

TEST(ErrorTrajectory, DerivativesAreConsistentWithFiniteDifferences) {
  const fjm::ErrorTrajectory er({0.1, 0.2, -0.3, 0.4}, 0.9);
  const double h = 1e-6;
  for (double t : {0.1, 0.45, 0.7}) {
    for (int m = 0; m < 4; ++m) {
      const double fd = (er.derivative(m, t + h) - er.derivative(m, t - h)) / (2 * h);
      EXPECT_NEAR(fd, er.derivative(m + 1, t), 1e-4 * (1 + std::fabs(fd))) << "m=" << m;
    }
  }
}

// --- plant and RK4 ----------------------------------------------------------------------------

fjm::State integrate(const fjm::PlantModel& m, fjm::State x, double u, double T, int steps) {
  const double h = T / steps;
  for (int i = 0; i < steps; ++i) x = m.rk4_step(x, u, h);
  return x;
}

TEST(Plant, Rk4IsFourthOrder) {
  const fjm::PlantModel m(paper_plant());
  const fjm::State x0{0.5, -0.02, 1.45, -0.05};
  const double T = 1.0, u = 3.0;
  const fjm::State ref = integrate(m, x0, u, T, 20000);
  double prev_err = 0;
  for (int steps : {200, 400, 800, 1600}) {
    const fjm::State x = integrate(m, x0, u, T, steps);
    double err = 0;
    for (int j = 0; j < 4; ++j) err = std::max(err, std::fabs(x[j] - ref[j]));
    if (prev_err > 0) {
      const double order = std::log2(prev_err / err);
      EXPECT_NEAR(order, 4.0, 0.15) << "steps=" << steps << " err=" << err;
    }
    prev_err = err;
  }
}

// The stage sines computed ahead (PlantModel::rk4_sines, before the torque is known) give the
// bits of the classic step that evaluates each stage's derivative in turn, for any state, torque
// and step: the textbook RK4 on derivative() is the reference, compared bit for bit.
TEST(Plant, Rk4WithSinesAheadIsTheClassicStepBitForBit) {
  const fjm::PlantModel m(paper_plant());
  std::mt19937_64 rng(12453);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-20.0, 20.0), torque(-8.0, 20.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const fjm::State x{angle(rng), rate(rng), angle(rng), rate(rng)};
    const double u = torque(rng), h = trial % 2 ? 0.0002 : 0.001 * (1 + trial % 7);
    const fjm::State k1 = m.derivative(x, u);
    fjm::State xt;
    for (int j = 0; j < 4; ++j) xt[j] = x[j] + 0.5 * h * k1[j];
    const fjm::State k2 = m.derivative(xt, u);
    for (int j = 0; j < 4; ++j) xt[j] = x[j] + 0.5 * h * k2[j];
    const fjm::State k3 = m.derivative(xt, u);
    for (int j = 0; j < 4; ++j) xt[j] = x[j] + h * k3[j];
    const fjm::State k4 = m.derivative(xt, u);
    fjm::State want;
    for (int j = 0; j < 4; ++j)
      want[j] = x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    const fjm::State got = m.rk4_step(x, u, h, m.rk4_sines(x, h, fjm::fm::sin(x[0])));
    ASSERT_EQ(std::memcmp(got.data(), want.data(), sizeof want), 0)
        << "trial " << trial << ": x1 " << got[0] << " vs " << want[0];
    const fjm::State plain = m.rk4_step(x, u, h);
    ASSERT_EQ(std::memcmp(plain.data(), want.data(), sizeof want), 0) << "trial " << trial;
  }
}

TEST(Plant, DerivativeIsEquations1To3) {
  const auto p = paper_plant();
  const fjm::PlantModel m(p);
  const fjm::State x{0.3, -0.4, 0.9, 1.1};
  const double u = 2.5;
  const auto d = m.derivative(x, u);
  EXPECT_DOUBLE_EQ(d[0], x[1]);
  EXPECT_NEAR(d[1], -(p.K / p.I) * (x[0] - x[2]) - (p.M * p.g * p.L / p.I) * std::sin(x[0]), 1e-13);
  EXPECT_DOUBLE_EQ(d[2], x[3]);
  EXPECT_NEAR(d[3], (p.K / p.J) * (x[0] - x[2]) + u / p.J, 1e-13);
}

TEST(Plant, SaturationClampsToLimits) {
  const fjm::PlantModel m(paper_plant());
  EXPECT_EQ(m.sat(-100.0), -8.0);
  EXPECT_EQ(m.sat(100.0), 20.0);
  EXPECT_EQ(m.sat(1.25), 1.25);
  fjm::PlantSimulator sim(paper_plant(), 1e-3);
  sim.reset({0, 0, 0, 0});
  EXPECT_EQ(sim.step(50.0), 20.0);
}

TEST(Plant, DriftIsSeededByIterationAlone) {
  auto p = paper_plant();
  EXPECT_EQ(fjm::initial_state_for_iteration(p, 3), p.initial_state);  // no drift configured
  p.initial_drift = fjm::InitialDrift{{0.01, 0.02, 0.0, 0.04}, 42};
  const auto a3 = fjm::initial_state_for_iteration(p, 3);
  const auto b3 = fjm::initial_state_for_iteration(p, 3);
  const auto a4 = fjm::initial_state_for_iteration(p, 4);
  EXPECT_EQ(a3, b3);
  EXPECT_NE(a3, a4);
  EXPECT_EQ(a3[2], p.initial_state[2]);  // std 0: no offset
  auto q = p;
  q.initial_drift->seed = 43;
  EXPECT_NE(fjm::initial_state_for_iteration(q, 3), a3);
  // Sample statistics of the offsets over many iterations: mean ~0, std ~ as configured.
  double s1 = 0, s2 = 0;
  const int N = 4000;
  for (int k = 0; k < N; ++k) {
    const double d = fjm::initial_state_for_iteration(p, k)[3] - p.initial_state[3];
    s1 += d;
    s2 += d * d;
  }
  const double mean = s1 / N, sd = std::sqrt(s2 / N - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.04 / std::sqrt(double(N)));
  EXPECT_NEAR(sd, 0.04, 0.04 * 0.05);
}

// --- reference --------------------------------------------------------------------------------

TEST(Reference, ClosedFormDerivativesAndIterationSteps) {
  fjm::ReferenceSpec spec;
  spec.offset = 0.1;
  spec.terms.push_back({0.5, 0.01 / 7, 1.0, 0.01 / 7, 0.0});
  spec.terms.push_back({0.2, 0.0, 1.0, 0.0, M_PI / 2});
  const int k = 3;
  const fjm::Reference ref(spec, k);
  const double a = 0.5 + 0.01 / 7 * k, w = 1.0 + 0.01 / 7 * k;
  for (double t : {0.0, 0.7, 3.3}) {
    const auto r = ref.at(t);
    EXPECT_NEAR(r.y, 0.1 + a * std::sin(w * t) + 0.2 * std::cos(t), 1e-14);
    EXPECT_NEAR(r.yd, a * w * std::cos(w * t) - 0.2 * std::sin(t), 1e-14);
    EXPECT_NEAR(r.ydd, -a * w * w * std::sin(w * t) - 0.2 * std::cos(t), 1e-14);
    EXPECT_NEAR(r.yddd, -a * w * w * w * std::cos(w * t) + 0.2 * std::sin(t), 1e-14);
  }
}

// --- fuzzy basis ------------------------------------------------------------------------------

TEST(FuzzyBasis, PositiveAndSumsToOne) {
  const fjm::FuzzyBasis basis;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-8.0, 8.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const fjm::State x{U(rng), U(rng), U(rng), U(rng)};
    const auto phi = basis(x);
    double sum = 0;
    for (double v : phi) {
      EXPECT_GT(v, 0.0);
      EXPECT_LE(v, 1.0);
      sum += v;
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);
  }
}

TEST(FuzzyBasis, FastFormEqualsTheFormulas) {
  for (double width : {0.01, 0.2}) {
    const fjm::FuzzyBasis basis(width);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(-6.0, 6.0);
    for (int trial = 0; trial < 2000; ++trial) {
      const fjm::State x{U(rng), U(rng), U(rng), U(rng)};
      const auto a = basis(x), b = basis.reference(x);
      for (int l = 0; l < fjm::kRules; ++l)
        EXPECT_NEAR(a[l], b[l], 1e-13 * b[l] + 1e-300) << "l=" << l << " width=" << width;
    }
  }
}

TEST(FuzzyBasis, MembershipShapesAtKnownPoints) {
  // At x = 0 the unnormalised rule strengths are known in closed form.
  const fjm::FuzzyBasis basis;
  const auto phi = basis.reference({0, 0, 0, 0});
  // Gaussian rule with c = 0 (index 5) over c = 1 (index 4): exp(-0.01 * 4 * (0 - 1)).
  EXPECT_NEAR(phi[5] / phi[4], std::exp(0.04), 1e-13);
  // Sigmoid rules: (1/(1+e^20))^4 and (1/(1+e^30))^4 relative to the c = 0 rule (strength 1).
  EXPECT_NEAR(phi[0] / phi[5] / std::pow(1 / (1 + std::exp(20.0)), 4), 1.0, 1e-13);
  EXPECT_NEAR(phi[10] / phi[5] / std::pow(1 / (1 + std::exp(30.0)), 4), 1.0, 1e-13);
  // Symmetry of the Gaussians: c = +2 and c = -2 rules are equal at x = 0.
  EXPECT_DOUBLE_EQ(phi[3], phi[7]);
}

TEST(FuzzyBasis, ExtremeInputsStayFinite) {
  const fjm::FuzzyBasis basis;
  for (double v : {-400.0, -50.0, 50.0, 400.0}) {
    const auto phi = basis({v, v, v, v});
    double sum = 0;
    for (double p : phi) {
      EXPECT_TRUE(std::isfinite(p));
      sum += p;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12) << v;
  }
}

}  // namespace

// plant.measurement: the quantiser, the counter-based Gaussian noise, the
// Sensor (velocity: measured | difference), the Simulator stepping the controller on the measured
// state only, the true-state figures, and the scenario keys (parse, defaults, dump, errors).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "fjm/core/controller.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/sensor.hpp"
#include "fjm/core/simulator.hpp"

namespace {

using ::testing::HasSubstr;

constexpr double kTwentyBit = 2.0 * M_PI / 1048576.0;  // 2 pi / 2^20

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// The paper's M1 with T = 1 s (short_m1_T1.yaml), plus `extra` lines in the plant section.
std::string short_m1(const std::string& measurement_block) {
  return "name: sensors\n"
         "plant:\n"
         "  M: 2.0\n  L: 1.0\n  K: 10.0\n  I: 0.5\n  J: 2.0\n  g: 9.8\n"
         "  u_min: -8.0\n  u_max: 20.0\n"
         "  initial_state: [0.5, -0.02, 1.45, -0.05]\n" +
         measurement_block +
         "reference:\n"
         "  terms:\n"
         "    - {amplitude: 0.5, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,\n"
         "       frequency_per_iteration: 0.0014285714285714286}\n"
         "    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}\n"
         "timing: {T: 1.0, dt: 0.0002, Ts: 0.9, iterations: 3}\n"
         "controller: {method: M1, c1: 2.0, lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9,\n"
         "             eta: 10.0, alpha: 0.9, beta: 2.0, kc: 0.07}\n";
}

const std::string kSensors =
    "  measurement: {angle_resolution: 5.992112452678286e-06, noise_std: [0.0, 1e-4, 0.0, 1e-4],"
    " seed: 11}\n";

void expect_error(const std::string& yaml, const std::string& key, const std::string& reason) {
  try {
    fjm::parse_scenario(yaml);
    ADD_FAILURE() << "no error for " << key;
  } catch (const fjm::ScenarioError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(reason));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Quantiser

TEST(Quantiser, ExactMultiplesStay) {
  for (const double R : {0.25, 1e-3, kTwentyBit}) {
    for (long m = -200000; m <= 200000; m += 997) {
      const double q = double(m) * R;
      EXPECT_EQ(bits(fjm::quantise(q, R)), bits(q)) << "R " << R << " m " << m;
    }
  }
}

TEST(Quantiser, RoundsToNearestHalfwayAwayFromZero) {
  const double R = 0.5;  // a power of two: q / R is exact
  EXPECT_EQ(fjm::quantise(0.25, R), 0.5);
  EXPECT_EQ(fjm::quantise(-0.25, R), -0.5);
  EXPECT_EQ(fjm::quantise(0.75, R), 1.0);
  EXPECT_EQ(fjm::quantise(-0.75, R), -1.0);
  EXPECT_EQ(fjm::quantise(1.25, R), 1.5);
  EXPECT_EQ(fjm::quantise(std::nextafter(0.25, 0.0), R), 0.0);
  EXPECT_EQ(fjm::quantise(std::nextafter(0.25, 1.0), R), 0.5);
  EXPECT_EQ(fjm::quantise(0.74, R), 0.5);
  EXPECT_EQ(fjm::quantise(-0.76, R), -1.0);
}

TEST(Quantiser, ErrorAtMostHalfAStepAndResultIsAMultiple) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-7.0, 7.0);
  for (int i = 0; i < 100000; ++i) {
    const double q = u(g);
    const double y = fjm::quantise(q, kTwentyBit);
    EXPECT_LE(std::fabs(y - q), 0.5 * kTwentyBit * (1 + 1e-9));
    const double m = y / kTwentyBit;
    EXPECT_NEAR(m, std::round(m), 1e-6);
  }
}

TEST(Quantiser, ZeroResolutionPassesThrough) {
  for (const double q : {0.0, -0.0, 1e-300, -3.5, 0.1, 6.283185307179586, 1e300})
    EXPECT_EQ(bits(fjm::quantise(q, 0.0)), bits(q)) << q;
  EXPECT_TRUE(std::isnan(fjm::quantise(std::numeric_limits<double>::quiet_NaN(), 0.0)));
}

// ---------------------------------------------------------------------------------------------
// Noise: N(0, 1) from (seed, k, tick, component) alone

TEST(MeasurementNoise, MeanStdWithinConfidenceBounds) {
  const int N = 200000;
  for (int j = 0; j < 4; ++j) {
    double sum = 0, sum2 = 0;
    int within1 = 0, beyond2 = 0, beyond3 = 0;
    double sum3 = 0, sum4 = 0;
    for (int i = 0; i < N; ++i) {
      const double z = fjm::measurement_normal(42, 3, i, j);
      sum += z;
      sum2 += z * z;
      sum3 += z * z * z;
      sum4 += z * z * z * z;
      within1 += std::fabs(z) < 1.0;
      beyond2 += std::fabs(z) > 2.0;
      beyond3 += std::fabs(z) > 3.0;
    }
    // The tails and the shape: P(|Z| > 2), P(|Z| > 3), skewness 0 (sd sqrt(6/N)), kurtosis 3
    // (sd sqrt(96/N)).
    for (const auto& [count, p] : {std::pair<int, double>{beyond2, 0.04550026389635842},
                                   std::pair<int, double>{beyond3, 0.0026997960632601866}})
      EXPECT_LT(std::fabs(double(count) / N - p), 5.0 * std::sqrt(p * (1 - p) / N)) << j;
    EXPECT_LT(std::fabs(sum3 / N), 5.0 * std::sqrt(6.0 / N)) << j;
    EXPECT_LT(std::fabs(sum4 / N - 3.0), 5.0 * std::sqrt(96.0 / N)) << j;
    const double mean = sum / N, var = sum2 / N - mean * mean;
    // 5 sigma bounds: the mean's sigma is 1/sqrt(N), the variance's sqrt(2/N).
    EXPECT_LT(std::fabs(mean), 5.0 / std::sqrt(double(N))) << "component " << j;
    EXPECT_LT(std::fabs(var - 1.0), 5.0 * std::sqrt(2.0 / N)) << "component " << j;
    const double p = 0.6826894921370859;  // P(|Z| < 1)
    EXPECT_LT(std::fabs(double(within1) / N - p), 5.0 * std::sqrt(p * (1 - p) / N)) << j;
  }
}

TEST(MeasurementNoise, ComponentsAndTicksUncorrelated) {
  const int N = 200000;
  const double bound = 5.0 / std::sqrt(double(N));
  std::vector<std::array<double, 4>> z(N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < 4; ++j) z[std::size_t(i)][std::size_t(j)] = fjm::measurement_normal(7, 0, i, j);
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) {
      double c = 0;
      for (int i = 0; i < N; ++i) c += z[std::size_t(i)][std::size_t(a)] * z[std::size_t(i)][std::size_t(b)];
      EXPECT_LT(std::fabs(c / N), bound) << "components " << a << ", " << b;
    }
    double lag1 = 0, sq = 0;  // consecutive ticks; also of the squares (Box-Muller's radius)
    for (int i = 1; i < N; ++i) {
      lag1 += z[std::size_t(i)][std::size_t(a)] * z[std::size_t(i - 1)][std::size_t(a)];
      sq += (z[std::size_t(i)][std::size_t(a)] * z[std::size_t(i)][std::size_t(a)] - 1) *
            (z[std::size_t(i - 1)][std::size_t(a)] * z[std::size_t(i - 1)][std::size_t(a)] - 1);
    }
    EXPECT_LT(std::fabs(lag1 / N), bound) << "component " << a;
    EXPECT_LT(std::fabs(sq / N / 2.0), bound) << "component " << a;  // Var(z^2 - 1) = 2
  }
  // Consecutive iterations at the same tick.
  double ck = 0;
  for (int i = 0; i < N; ++i)
    ck += fjm::measurement_normal(7, 0, i, 1) * fjm::measurement_normal(7, 1, i, 1);
  EXPECT_LT(std::fabs(ck / N), bound);
}

TEST(MeasurementNoise, SameCoordinatesSameValueWhateverCameBefore) {
  std::vector<double> forward, backward;
  for (int i = 0; i < 1000; ++i) forward.push_back(fjm::measurement_normal(9, 4, i, 3));
  for (int i = 999; i >= 0; --i) {
    fjm::measurement_normal(123, i, i, 0);  // unrelated draws in between change nothing
    backward.push_back(fjm::measurement_normal(9, 4, i, 3));
  }
  for (int i = 0; i < 1000; ++i)
    EXPECT_EQ(bits(forward[std::size_t(i)]), bits(backward[std::size_t(999 - i)])) << i;
  // The pairs: 0 = the angles (q1, q2), 1 = the velocities (q1', q2').
  const fjm::NormalPair a = fjm::measurement_normals(9, 4, 17, 0);
  const fjm::NormalPair v = fjm::measurement_normals(9, 4, 17, 1);
  EXPECT_EQ(bits(a.first), bits(fjm::measurement_normal(9, 4, 17, 0)));
  EXPECT_EQ(bits(a.second), bits(fjm::measurement_normal(9, 4, 17, 2)));
  EXPECT_EQ(bits(v.first), bits(fjm::measurement_normal(9, 4, 17, 1)));
  EXPECT_EQ(bits(v.second), bits(fjm::measurement_normal(9, 4, 17, 3)));
}

TEST(MeasurementNoise, EveryCoordinateChangesTheDraw) {
  int same_seed = 0, same_k = 0, same_tick = 0, same_pair = 0;
  for (int i = 0; i < 2000; ++i) {
    const double z = fjm::measurement_normal(1, 2, i, 0);
    same_seed += z == fjm::measurement_normal(2, 2, i, 0);
    same_k += z == fjm::measurement_normal(1, 3, i, 0);
    same_tick += z == fjm::measurement_normal(1, 2, i + 1, 0);
    same_pair += z == fjm::measurement_normal(1, 2, i, 1);
  }
  EXPECT_EQ(same_seed, 0);
  EXPECT_EQ(same_k, 0);
  EXPECT_EQ(same_tick, 0);
  EXPECT_EQ(same_pair, 0);
  // Seeds far apart in bits and negative (wrapped) ticks / iterations are fine too.
  EXPECT_NE(fjm::measurement_normal(0, 0, 0, 0), fjm::measurement_normal(~0ull, 0, 0, 0));
  EXPECT_TRUE(std::isfinite(fjm::measurement_normal(5, -1, -1, 1)));
}

// ---------------------------------------------------------------------------------------------
// Sensor

TEST(Sensor, InactiveWithoutMeasurementReturnsTheTrueState) {
  fjm::Sensor s(std::nullopt, 2e-4);
  EXPECT_FALSE(s.active());
  const fjm::State x{0.1, -0.2, 0.3, -0.4};
  EXPECT_EQ(s.measure(0, 0, x), x);
}

TEST(Sensor, ExactMeasurementSectionIsTheTrueState) {
  fjm::Sensor s(fjm::Measurement{}, 2e-4);  // all defaults: R 0, no noise, measured velocity
  EXPECT_TRUE(s.active());
  const fjm::State x{0.123456789, -0.2, 1.3, -0.4};
  EXPECT_EQ(s.measure(2, 5, x), x);
}

TEST(Sensor, QuantisedAnglesPlusNoiseOnEveryComponent) {
  fjm::Measurement m;
  m.angle_resolution = kTwentyBit;
  m.noise_std = {1e-6, 1e-4, 2e-6, 3e-4};
  m.seed = 77;
  fjm::Sensor s(m, 2e-4);
  const fjm::State x{0.5, -0.02, 1.45, -0.05};
  for (int i = 0; i < 50; ++i) {
    const fjm::State y = s.measure(3, i, x);
    EXPECT_EQ(bits(y[0]), bits(fjm::quantise(x[0], kTwentyBit) + 1e-6 * fjm::measurement_normal(77, 3, i, 0)));
    EXPECT_EQ(bits(y[1]), bits(x[1] + 1e-4 * fjm::measurement_normal(77, 3, i, 1)));
    EXPECT_EQ(bits(y[2]), bits(fjm::quantise(x[2], kTwentyBit) + 2e-6 * fjm::measurement_normal(77, 3, i, 2)));
    EXPECT_EQ(bits(y[3]), bits(x[3] + 3e-4 * fjm::measurement_normal(77, 3, i, 3)));
  }
}

TEST(Sensor, DifferenceVelocitiesOfTheQuantisedAngles) {
  fjm::Measurement m;
  m.angle_resolution = 1.0 / 1024;  // a power of two: exact arithmetic
  m.velocity = fjm::VelocitySource::Difference;
  const double dt = 0.25;
  fjm::Sensor s(m, dt);
  const double R = m.angle_resolution;
  // Tick 0: the previous angle is extrapolated, q(0) - dt q'(0).
  fjm::State x{0.5, -0.02, 1.45, -0.05};
  fjm::State y = s.measure(0, 0, x);
  EXPECT_EQ(y[0], fjm::quantise(0.5, R));
  EXPECT_EQ(y[1], (fjm::quantise(0.5, R) - fjm::quantise(0.5 - dt * -0.02, R)) / dt);
  EXPECT_EQ(y[3], (fjm::quantise(1.45, R) - fjm::quantise(1.45 - dt * -0.05, R)) / dt);
  // Tick 1: the backward difference of the quantised angles; the true velocities are ignored.
  fjm::State x1{0.53, 123.0, 1.40, -456.0};
  y = s.measure(0, 1, x1);
  EXPECT_EQ(y[1], (fjm::quantise(0.53, R) - fjm::quantise(0.5, R)) / dt);
  EXPECT_EQ(y[3], (fjm::quantise(1.40, R) - fjm::quantise(1.45, R)) / dt);
  // A new iteration (tick 0) restarts the differences: the same as a fresh sensor.
  fjm::Sensor fresh(m, dt);
  EXPECT_EQ(s.measure(1, 0, x1), fresh.measure(1, 0, x1));
  // Below the resolution the velocity reads 0.
  y = s.measure(1, 1, fjm::State{fjm::quantise(x1[0], R) + R / 4, 9.0,
                                 fjm::quantise(x1[2], R) - R / 4, 9.0});
  EXPECT_EQ(y[1], 0.0);
  EXPECT_EQ(y[3], 0.0);
}

TEST(Sensor, ARunResumedAtAnyIterationMeasuresTheSame) {
  fjm::Measurement m;
  m.angle_resolution = kTwentyBit;
  m.noise_std = {0.0, 1e-4, 0.0, 1e-4};
  m.velocity = fjm::VelocitySource::Difference;
  m.seed = 3;
  fjm::Sensor a(m, 2e-4), b(m, 2e-4);
  std::vector<fjm::State> first;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 20; ++i) {
      const fjm::State y = a.measure(k, i, fjm::State{0.5 + 1e-5 * i, 0.1, 1.45 - 1e-5 * i, 0.2});
      if (k == 2) first.push_back(y);
    }
  for (int i = 0; i < 20; ++i)  // b starts at iteration 2
    EXPECT_EQ(b.measure(2, i, fjm::State{0.5 + 1e-5 * i, 0.1, 1.45 - 1e-5 * i, 0.2}),
              first[std::size_t(i)]);
}

// ---------------------------------------------------------------------------------------------
// Simulator and Controller: the controller steps on the measured state only

TEST(SensorSimulator, ControllerStepsOnTheMeasuredStateOnly) {
  const fjm::Scenario sc = fjm::parse_scenario(short_m1(kSensors));
  ASSERT_TRUE(sc.plant.measurement);
  fjm::Simulator sim(sc);
  std::vector<fjm::TrackingSample> got;
  std::vector<double> x1_true;
  const fjm::IterationFigures f =
      sim.run_iteration(0, [&](const fjm::TrackingSample& s) {
        got.push_back(s);
        x1_true.push_back(sim.true_state()[0]);
      });

  // The same loop by hand: a bare Controller fed the Sensor's output, never the true state.
  fjm::Controller ctrl(sc);
  fjm::PlantSimulator plant(sc.plant, sc.timing.dt);
  fjm::Sensor sensor(sc.plant.measurement, sc.timing.dt);
  plant.reset(fjm::initial_state_for_iteration(sc.plant, 0));
  ctrl.begin_iteration(0, nullptr);
  std::size_t i = 0, differs = 0;
  double J_true = 0, max_err = 0;
  for (; i <= std::size_t(ctrl.n()); ++i) {
    const fjm::State truth = plant.state();
    const fjm::TickOutput out = ctrl.step(int(i), sensor.measure(0, int(i), truth));
    ASSERT_LT(i, got.size());
    EXPECT_EQ(bits(out.sample.u), bits(got[i].u)) << "tick " << i;
    EXPECT_EQ(bits(out.sample.x1), bits(got[i].x1)) << "tick " << i;
    EXPECT_EQ(bits(truth[0]), bits(x1_true[i])) << "tick " << i;
    // The controller's x1 is a multiple of the resolution (no angle noise here), the truth is not.
    const double m = got[i].x1 / sc.plant.measurement->angle_resolution;
    EXPECT_NEAR(m, std::round(m), 1e-6);
    differs += got[i].x1 != truth[0];
    J_true = std::max(J_true, std::fabs(truth[0] - got[i].y_d - got[i].e_r));
    max_err = std::max(max_err, std::fabs(got[i].x1 - truth[0]));
    if (out.abort || ctrl.done()) break;
    plant.step(out.u);
  }
  EXPECT_EQ(i + 1 == got.size() || i == got.size(), true);
  EXPECT_GT(differs, got.size() / 2);
  EXPECT_EQ(bits(ctrl.figures().J), bits(f.J));
  EXPECT_EQ(bits(ctrl.figures().delta_T), bits(f.delta_T));
  EXPECT_FALSE(ctrl.figures().truth.has_value());  // observe_truth never called on it
  ASSERT_TRUE(f.truth.has_value());
  EXPECT_EQ(f.truth->J_true, J_true);
  EXPECT_EQ(f.truth->max_abs_x1_error, max_err);
  EXPECT_LE(max_err, 0.5 * sc.plant.measurement->angle_resolution * (1 + 1e-9));
  EXPECT_GT(max_err, 0.0);
}

TEST(SensorSimulator, ObserveTruthChangesNeitherControlNorGoldenFigures) {
  const fjm::Scenario sc = fjm::parse_scenario(short_m1(kSensors));
  fjm::Controller a(sc), b(sc);
  fjm::PlantSimulator plant(sc.plant, sc.timing.dt);
  plant.reset(sc.plant.initial_state);
  a.begin_iteration(0, nullptr);
  b.begin_iteration(0, nullptr);
  for (int i = 0; i <= 2000; ++i) {
    const fjm::TickOutput oa = a.step(i, plant.state());
    const fjm::TickOutput ob = b.step(i, plant.state());
    b.observe_truth(ob.sample, fjm::State{1e3, -1e3, 5.0, 7.0});  // a wild "true" state
    ASSERT_EQ(bits(oa.u), bits(ob.u)) << i;
    plant.step(oa.u);
  }
  EXPECT_EQ(bits(a.figures().J), bits(b.figures().J));
  EXPECT_EQ(bits(a.learning().delta[2000]), bits(b.learning().delta[2000]));
  ASSERT_TRUE(b.figures().truth);
  EXPECT_GT(b.figures().truth->J_true, 900.0);
}

TEST(SensorSimulator, NoMeasurementSectionNoTruthFigures) {
  const fjm::Scenario sc = fjm::parse_scenario(short_m1(""));
  fjm::Simulator sim(sc);
  const fjm::IterationFigures f = sim.run_iteration(0);
  EXPECT_FALSE(f.truth.has_value());
  EXPECT_THAT(fjm::figures_to_json(f), ::testing::Not(HasSubstr("J_true")));
  EXPECT_EQ(fjm::table_row(f).size(), fjm::table_header().size());
}

TEST(SensorSimulator, ExactMeasurementSectionEqualsNoSection) {
  // An empty measurement block: the controller sees the true state, so every golden figure is
  // the same bit for bit, and J_true == J.
  fjm::Simulator with(fjm::parse_scenario(short_m1("  measurement: {}\n")));
  fjm::Simulator without(fjm::parse_scenario(short_m1("")));
  for (int k = 0; k < 2; ++k) {
    const fjm::IterationFigures a = with.run_iteration(k), b = without.run_iteration(k);
    EXPECT_EQ(bits(a.J), bits(b.J));
    EXPECT_EQ(bits(a.delta_T), bits(b.delta_T));
    EXPECT_EQ(a.abort_tick, b.abort_tick);
    ASSERT_TRUE(a.truth);
    EXPECT_EQ(bits(a.truth->J_true), bits(a.J));
    EXPECT_EQ(a.truth->max_abs_x1_error, 0.0);
    EXPECT_EQ(bits(a.truth->max_abs_e1_true_after_Ts), bits(a.max_abs_e1_after_Ts));
    // The JSON line is the golden one plus the three true-state keys at the end.
    const std::string ja = fjm::figures_to_json(a), jb = fjm::figures_to_json(b);
    EXPECT_EQ(ja.substr(0, jb.size() - 1), jb.substr(0, jb.size() - 1));
    EXPECT_THAT(ja, HasSubstr(", \"J_true\": "));
    EXPECT_THAT(ja, HasSubstr(", \"max_abs_e1_true_after_Ts\": "));
    EXPECT_THAT(ja, HasSubstr(", \"max_abs_x1_error\": 0.0}"));
    EXPECT_EQ(fjm::table_row(a).size(), fjm::table_header(true).size());
  }
}

TEST(SensorSimulator, ResumedSimulatorMeasuresTheSame) {
  const fjm::Scenario sc = fjm::parse_scenario(short_m1(kSensors));
  fjm::Simulator full(sc);
  full.run_iteration(0);
  const fjm::LearningTrajectory after0 = *full.previous();
  const fjm::IterationFigures f1 = full.run_iteration(1);
  fjm::Simulator resumed(sc);
  resumed.set_previous(after0);
  const fjm::IterationFigures r1 = resumed.run_iteration(1);
  EXPECT_EQ(fjm::figures_to_json(f1), fjm::figures_to_json(r1));
}

// ---------------------------------------------------------------------------------------------
// Scenario keys

TEST(MeasurementScenario, DefaultsOfAnEmptyBlock) {
  for (const char* block : {"  measurement: {}\n", "  measurement:\n"}) {
    const fjm::Scenario s = fjm::parse_scenario(short_m1(block));
    ASSERT_TRUE(s.plant.measurement) << block;
    EXPECT_EQ(s.plant.measurement->angle_resolution, 0.0);
    EXPECT_EQ(s.plant.measurement->noise_std, (std::array<double, 4>{0, 0, 0, 0}));
    EXPECT_EQ(s.plant.measurement->seed, 0u);
    EXPECT_EQ(s.plant.measurement->velocity, fjm::VelocitySource::Measured);
  }
  EXPECT_FALSE(fjm::parse_scenario(short_m1("")).plant.measurement);
}

TEST(MeasurementScenario, ValuesDumpAndRoundTrip) {
  const fjm::Scenario s = fjm::parse_scenario(short_m1(
      "  measurement:\n    angle_resolution: 5.992112452678286e-06\n"
      "    noise_std: [1e-7, 1e-4, 0.0, 2e-4]\n    seed: 18446744073709551615\n"
      "    velocity: difference\n"));
  const fjm::Measurement& m = *s.plant.measurement;
  EXPECT_EQ(m.angle_resolution, 5.992112452678286e-06);
  EXPECT_EQ(m.noise_std, (std::array<double, 4>{1e-7, 1e-4, 0.0, 2e-4}));
  EXPECT_EQ(m.seed, 18446744073709551615ull);
  EXPECT_EQ(m.velocity, fjm::VelocitySource::Difference);
  const std::string dump = fjm::scenario_to_yaml(s);
  EXPECT_THAT(dump, HasSubstr("  measurement:\n    angle_resolution: 5.9921124526782858e-06\n"
                              "    noise_std: [9.9999999999999995e-08, 0.0001, 0.0, 0.00020000000000000001]\n"
                              "    seed: 18446744073709551615\n    velocity: difference\n"));
  const fjm::Scenario back = fjm::parse_scenario(dump);
  EXPECT_EQ(fjm::scenario_to_yaml(back), dump);
  EXPECT_EQ(fjm::scenario_hash(back), fjm::scenario_hash(s));
  // Every value is part of the hash; no section differs from an exact one.
  fjm::Scenario other = s;
  other.plant.measurement->seed = 1;
  EXPECT_NE(fjm::scenario_hash(other), fjm::scenario_hash(s));
  other = s;
  other.plant.measurement->velocity = fjm::VelocitySource::Measured;
  EXPECT_NE(fjm::scenario_hash(other), fjm::scenario_hash(s));
  other = s;
  other.plant.measurement.reset();
  EXPECT_EQ(fjm::scenario_to_yaml(other).find("measurement"), std::string::npos);
  EXPECT_NE(fjm::scenario_hash(fjm::parse_scenario(short_m1("  measurement: {}\n"))),
            fjm::scenario_hash(fjm::parse_scenario(short_m1(""))));
}

TEST(MeasurementScenario, Errors) {
  const std::string k = "plant.measurement";
  expect_error(short_m1("  measurement: {angle_resolution: -1e-6}\n"), k + ".angle_resolution",
               "must be >= 0 (got -1e-06)");
  expect_error(short_m1("  measurement: {angle_resolution: .nan}\n"), k + ".angle_resolution",
               "must be a finite number (got nan)");
  expect_error(short_m1("  measurement: {angle_resolution: .inf}\n"), k + ".angle_resolution",
               "must be a finite number (got inf)");
  expect_error(short_m1("  measurement: {noise_std: [0.0, 0.0, -1e-4, 0.0]}\n"),
               k + ".noise_std[2]", "must be >= 0 (got -1e-04)");
  expect_error(short_m1("  measurement: {noise_std: [0.0, .inf, 0.0, 0.0]}\n"),
               k + ".noise_std[1]", "must be a finite number");
  expect_error(short_m1("  measurement: {noise_std: [0.0, 0.0]}\n"), k + ".noise_std",
               "expected a sequence of 4 numbers, got a sequence of 2");
  expect_error(short_m1("  measurement: {seed: -1}\n"), k + ".seed",
               "expected an unsigned 64-bit integer, got '-1'");
  expect_error(short_m1("  measurement: {velocity: filtered}\n"), k + ".velocity",
               "unknown velocity 'filtered' (expected measured or difference)");
  expect_error(short_m1("  measurement: {bits: 20}\n"), k + ".bits", "unknown key");
  expect_error(short_m1("  measurement: 20\n"), k, "expected a mapping");
  expect_error(short_m1("  measurement: {angle_resolution: x}\n"), k + ".angle_resolution",
               "expected a number, got 'x'");
}

TEST(MeasurementScenario, ValidateChecksProgrammaticValues) {
  fjm::Scenario s = fjm::parse_scenario(short_m1(kSensors));
  s.plant.measurement->noise_std[3] = std::numeric_limits<double>::quiet_NaN();
  try {
    fjm::validate(s);
    ADD_FAILURE() << "no error";
  } catch (const fjm::ScenarioError& e) {
    EXPECT_EQ(e.key(), "plant.measurement.noise_std[3]");
  }
}

}  // namespace

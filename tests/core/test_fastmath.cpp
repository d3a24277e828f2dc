// fjm/core/fastmath.hpp: the core's exp, expm1, sin, cos, tanh and log. Errors in ulps against x87 long
// double references (64-bit significand: their own error is ~2^-11 ulp of a double), on seeded
// random inputs over the ranges the core uses and beyond, near multiples of pi/2, at the edges of
// the fast ranges and at special values; and the bit-for-bit agreements the in-process and
// distributed runs rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>

#include "fjm/core/fastmath.hpp"
#include "fjm/core/trig.hpp"

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// |got - ref| in units of the last place of the double nearest ref.
double ulps(double got, long double ref) {
  const double r = static_cast<double>(ref);
  if (std::isnan(r)) return std::isnan(got) ? 0.0 : 1e300;
  if (std::isinf(r)) return got == r ? 0.0 : 1e300;
  if (r == 0.0) return got == 0.0 ? 0.0 : 1e300;
  int e = 0;
  std::frexp(r, &e);
  const long double ulp = std::ldexp(1.0L, std::max(e - 53, -1074));
  return static_cast<double>(std::fabs(static_cast<long double>(got) - ref) / ulp);
}

struct Worst {
  double err = 0.0, at = 0.0;
  void add(double e, double x) {
    if (e > err) err = e, at = x;
  }
};

template <class F, class R>
Worst sweep(F f, R ref, double lo, double hi, int n, std::uint64_t seed, bool log_scale = false) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> d(lo, hi);
  Worst w;
  for (int i = 0; i < n; ++i) {
    double x = d(g);
    if (log_scale) x = std::copysign(std::exp(x), (g() & 1) ? 1.0 : -1.0);
    w.add(ulps(f(x), ref(x)), x);
  }
  return w;
}

std::string where(const Worst& w) {
  char b[96];
  std::snprintf(b, sizeof b, "max %.3f ulp at %.17g", w.err, w.at);
  return b;
}

class Fastmath : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::numeric_limits<long double>::digits < 64)
      GTEST_SKIP() << "long double has no extended precision here: no reference";
  }
};

constexpr int kN = 400000;

// A sampled range: uniform on [lo, hi], or with log_scale |x| = e^u, u uniform on [lo, hi], and
// a random sign.
struct Range {
  double lo, hi;
  bool log_scale = false;
};

// f against ref on every range (its own seed each); the worst error must stay below bound ulps.
template <class F, class R>
void expect_within(const char* name, F f, R ref, std::initializer_list<Range> ranges, double bound,
                   std::uint64_t seed) {
  for (const Range& g : ranges) {
    const Worst w = sweep(f, ref, g.lo, g.hi, kN, seed++, g.log_scale);
    std::printf("%s on [%g, %g]%s: %s\n", name, g.lo, g.hi, g.log_scale ? " (log scale)" : "",
                where(w).c_str());
    EXPECT_LT(w.err, bound) << name << " on [" << g.lo << ", " << g.hi << "]: " << where(w);
  }
}

TEST_F(Fastmath, ExpWithinHalfAnUlpAndAHair) {
  expect_within(
      "exp", [](double x) { return fjm::fm::exp(x); },
      [](double x) { return std::exp(static_cast<long double>(x)); },
      {{-708.0, 708.0}, {-40.0, 40.0}, {-60.0, -0.5, true}}, 0.52, 1);  // log: 1e-26 .. 0.6
}

TEST_F(Fastmath, Expm1WithinAnUlp) {
  expect_within(
      "expm1", [](double x) { return fjm::fm::expm1(x); },
      [](double x) { return std::expm1(static_cast<long double>(x)); },
      {{-5.0, 5.0}, {-708.0, 708.0}, {-60.0, 0.0, true}}, 1.0, 4);
}

TEST_F(Fastmath, SinAndCosWithinAnUlp) {
  const std::initializer_list<Range> ranges = {
      {-0.785, 0.785}, {-3.5, 3.5}, {-64.0, 64.0}, {-4095.0, 4095.0}, {-60.0, 1.0, true}};
  expect_within(
      "sin", [](double x) { return fjm::fm::sin(x); },
      [](double x) { return std::sin(static_cast<long double>(x)); }, ranges, 0.8, 7);
  expect_within(
      "cos", [](double x) { return fjm::fm::sincos(x).cos; },
      [](double x) { return std::cos(static_cast<long double>(x)); }, ranges, 0.8, 17);
}

// Where the reduced argument cancels: 2 000 consecutive doubles either side of k pi/2 for k up to
// the fast range's end (all k up to 64, then a seeded sample).
TEST_F(Fastmath, SinAndCosNearMultiplesOfHalfPi) {
  std::mt19937_64 g(11);
  std::uniform_int_distribution<int> kd(65, 2607);
  Worst w;
  for (int i = 1; i <= 128; ++i) {
    const int k = i <= 64 ? i : kd(g);
    const long double c = k * 1.57079632679489661923132169163975144L;
    for (const int sign : {1, -1}) {
      double x = static_cast<double>(sign * c);
      for (int j = 0; j < 2000; ++j) x = std::nextafter(x, -sign * 1e9);
      for (int j = 0; j < 4000; ++j, x = std::nextafter(x, sign * 1e9)) {
        const fjm::fm::SinCosPair p = fjm::fm::sincos(x);
        w.add(ulps(p.sin, std::sin(static_cast<long double>(x))), x);
        w.add(ulps(p.cos, std::cos(static_cast<long double>(x))), x);
      }
    }
  }
  std::printf("sin, cos near k pi/2: %s\n", where(w).c_str());
  EXPECT_LT(w.err, 0.8) << where(w);
}

TEST_F(Fastmath, LogWithinAnUlp) {
  expect_within(
      "log", [](double x) { return fjm::fm::log(x); },
      [](double x) { return std::log(static_cast<long double>(x)); },
      {{0.0, 1.0}, {0.5, 2.0}, {-700.0, 700.0, true}}, 1.0, 20);  // (0, 1]: the Box-Muller draws
}

TEST_F(Fastmath, TanhWithinThreeUlps) {
  expect_within(
      "tanh", [](double x) { return fjm::fm::tanh(x); },
      [](double x) { return std::tanh(static_cast<long double>(x)); },
      {{-2.0, 2.0}, {-30.0, 30.0}, {-60.0, 1.2, true}}, 3.0, 12);
}

TEST(FastmathSpecial, EdgesAndSpecialValues) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  namespace fm = fjm::fm;
  // exp: the fast range ends at |x| = 708; beyond it the C library answers (overflow, subnormal).
  EXPECT_TRUE(same_bits(fm::exp(709.5), std::exp(709.5)));
  EXPECT_EQ(fm::exp(710.0), inf);
  EXPECT_EQ(fm::exp(-800.0), 0.0);
  EXPECT_TRUE(same_bits(fm::exp(-740.0), std::exp(-740.0)));  // subnormal
  EXPECT_EQ(fm::exp(-inf), 0.0);
  EXPECT_EQ(fm::exp(inf), inf);
  EXPECT_TRUE(std::isnan(fm::exp(nan)));
  EXPECT_EQ(fm::exp(0.0), 1.0);
  EXPECT_EQ(fm::exp(-0.0), 1.0);
  EXPECT_LT(ulps(fm::exp(708.0), std::exp(708.0L)), 0.52);
  EXPECT_LT(ulps(fm::exp(-708.0), std::exp(-708.0L)), 0.52);
  // expm1 keeps -0, is exactly x for tiny x and -1 far below.
  EXPECT_TRUE(same_bits(fm::expm1(-0.0), -0.0));
  EXPECT_EQ(fm::expm1(1e-300), 1e-300);
  EXPECT_EQ(fm::expm1(-50.0), -1.0);
  EXPECT_EQ(fm::expm1(-inf), -1.0);
  EXPECT_TRUE(std::isnan(fm::expm1(nan)));
  // sin, cos: signed zero, tiny arguments, the pi/4 and fast-range edges, large arguments.
  EXPECT_TRUE(same_bits(fm::sin(-0.0), -0.0));
  EXPECT_TRUE(same_bits(fm::sincos(-0.0).sin, -0.0));
  EXPECT_EQ(fm::sincos(-0.0).cos, 1.0);
  EXPECT_EQ(fm::sin(1e-20), 1e-20);
  EXPECT_EQ(fm::sincos(1e-20).cos, 1.0);
  for (const double x : {0x1.921fb54442d18p-1, std::nextafter(0x1.921fb54442d18p-1, 1.0), 4095.99,
                         4096.0, 1e6, -1e300}) {
    EXPECT_LT(ulps(fm::sin(x), std::sin(static_cast<long double>(x))), 0.8) << x;
    EXPECT_LT(ulps(fm::sincos(x).cos, std::cos(static_cast<long double>(x))), 0.8) << x;
  }
  EXPECT_TRUE(same_bits(fm::sin(1e6), std::sin(1e6)));  // beyond the fast range: the C library
  EXPECT_TRUE(std::isnan(fm::sin(inf)) && std::isnan(fm::sincos(-inf).cos));
  EXPECT_TRUE(std::isnan(fm::sin(nan)));
  // log: exact at 1, the C library for zero, negatives, subnormals, infinity and NaN.
  EXPECT_TRUE(same_bits(fm::log(1.0), 0.0));
  EXPECT_EQ(fm::log(0.0), -inf);
  EXPECT_TRUE(std::isnan(fm::log(-1.0)) && std::isnan(fm::log(nan)));
  EXPECT_TRUE(same_bits(fm::log(1e-310), std::log(1e-310)));
  EXPECT_EQ(fm::log(inf), inf);
  EXPECT_LT(ulps(fm::log(0x1p-1022), std::log(0x1p-1022L)), 1.0);
  EXPECT_LT(ulps(fm::log(0x1.fffffffffffffp1023), std::log(0x1.fffffffffffffp1023L)), 1.0);
  // tanh: odd, saturates to exactly +-1, keeps -0 and NaN.
  EXPECT_TRUE(same_bits(fm::tanh(-0.0), -0.0));
  EXPECT_EQ(fm::tanh(1e-300), 1e-300);
  EXPECT_EQ(fm::tanh(25.0), 1.0);
  EXPECT_EQ(fm::tanh(-inf), -1.0);
  EXPECT_TRUE(std::isnan(fm::tanh(nan)));
  std::mt19937_64 g(15);
  std::uniform_real_distribution<double> d(-30.0, 30.0);
  for (int i = 0; i < 10000; ++i) {
    const double x = d(g);
    ASSERT_TRUE(same_bits(fm::tanh(-x), -fm::tanh(x))) << x;
    ASSERT_LE(std::fabs(fm::tanh(x)), 1.0) << x;
  }
}

// fm::exp_pair (two lanes, for the fuzzy basis) must have fm::exp's bits in each lane: on random
// pairs over the core's ranges and beyond, and with a lane outside the fast range or special.
TEST(FastmathSpecial, ExpPairIsExpBitForBit) {
  namespace fm = fjm::fm;
  double (*volatile exp_fn)(double) = [](double x) { return fm::exp(x); };
  std::mt19937_64 g(2022);
  int differ = 0, n = 0;
  auto check = [&](double a, double b) {
    const fm::ExpPairResult r = fm::exp_pair(a, b);
    ++n;
    if (!same_bits(r.a, exp_fn(a)) || !same_bits(r.b, exp_fn(b)))
      if (++differ <= 3) ADD_FAILURE() << "exp_pair(" << a << ", " << b << ") differs from fm::exp";
  };
  for (const double scale : {1e-6, 0.05, 1.0, 12.0, 60.0, 708.0, 720.0}) {
    std::uniform_real_distribution<double> d(-scale, scale);
    for (int i = 0; i < 100000; ++i) check(d(g), d(g));
  }
  std::uniform_real_distribution<double> u(-60.0, 1.0);  // log scale, 1e-26 .. 2.7, random sign
  for (int i = 0; i < 100000; ++i)
    check(std::copysign(std::exp(u(g)), u(g) + 29.5), std::exp(u(g)));
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (const double e : {0.0, -0.0, 708.0, -708.0, std::nextafter(708.0, 709.0), 709.5, 710.0,
                         -740.0, -800.0, inf, -inf, nan, 1e-300, -1e-320})
    for (const double o : {0.5, -3.0, 708.0, nan}) {
      check(e, o);
      check(o, e);
    }
  EXPECT_EQ(differ, 0) << "of " << n;
}

// The in-process simulator hands sincos_of(x1).sin to the plant's first RK4 stage, while a
// distributed plant calls fm::sin: in-process and distributed runs are bit-identical only if the
// two agree bit for bit, everywhere (fast path, reduced path, fallback, specials).
TEST(FastmathSpecial, SincosSineIsSinBitForBit) {
  // Through a pointer, so that the compiler cannot share work between the two calls.
  double (*volatile sin_fn)(double) = [](double x) { return fjm::fm::sin(x); };
  std::mt19937_64 g(12453);
  int differ = 0, n = 0;
  for (const double scale : {1e-8, 1e-3, 0.5, 0.8, 3.2, 30.0, 4096.0, 1e6, 1e300}) {
    std::uniform_real_distribution<double> d(-scale, scale);
    for (int i = 0; i < 100000; ++i, ++n) {
      const double x = d(g);
      const fjm::SinCos sc = fjm::sincos_of(x);  // fm::sincos (trig.hpp)
      if (!same_bits(sc.sin, sin_fn(x)))
        if (++differ <= 3) ADD_FAILURE() << "sincos_of(" << x << ").sin differs from fm::sin";
    }
  }
  EXPECT_EQ(differ, 0) << "of " << n;
  const fjm::SinCos nan = fjm::sincos_of(std::nan(""));
  EXPECT_TRUE(std::isnan(nan.sin) && std::isnan(nan.cos));
}

}  // namespace

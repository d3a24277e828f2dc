// exp, expm1, sin, cos, tanh (and log) for the core, inline and without FMA: the same bits on
// every x86-64 CPU (glibc's libm picks FMA, AVX or SSE2 code by CPU at run time, and those round
// differently: tests/sim/libm_variants.sh). Fewer instructions than the library calls (no call,
// no errno wrapper); about the same time here, where the FMA code has the shorter latency.
//
// Accuracy (tests/core/test_fastmath.cpp, against long double references on millions of inputs):
// exp, expm1, log, sin and cos within 1 ulp, tanh within 3 ulp (the test prints the maxima).
// Outside the fast ranges (|x| > 708 for exp and expm1, |x| >= 4096 for sin and cos, x <= 0 or
// subnormal for log, NaN, infinities) they return the C library's result.
//
// exp: x = (64 e + j) ln2/64 + r, |r| <= ln2/128; exp(x) = 2^e (2^(j/64) (1 + p(r))) with 2^(j/64)
// a double pair (common/core/tools/gen_exp_table.py prints and checks the table) and p the Taylor
// polynomial of e^r - 1 to r^6 (truncation below 3e-20).
// sin, cos: x = n pi/2 + (hi + lo) (pi/2 in three parts, 119 bits), then the fdlibm kernels on
// [-pi/4, pi/4]. Their coefficients and formulas come from fdlibm (k_sin.c, k_cos.c):
//   Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//   Developed at SunPro, a Sun Microsystems, Inc. business.
//   Permission to use, copy, modify, and distribute this software is freely granted, provided
//   that this notice is preserved.
// tanh: expm1(2|x|), then
// t / (t + 2) below 1 and 1 - 2 / (t + 2) from 1 on, as fdlibm's s_tanh.c.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace fjm::fm {

namespace detail {

inline double from_bits(std::uint64_t b) {
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}
inline std::uint64_t to_bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

// z rounded to the nearest integer, as a double k and as an integer n, for |z| < 2^51: adding
// 1.5 * 2^52 leaves the integer in the low bits.
constexpr double kShift = 0x1.8p52;
struct Nearest {
  double k;
  std::int64_t n;
};
inline Nearest nearest(double z) {
  const double shifted = z + kShift;
  return {shifted - kShift, static_cast<std::int64_t>(to_bits(shifted) - to_bits(kShift))};
}

struct Pair {
  double hi, lo;
};
// 2^(j/64) = hi + lo, j = 0..63 (gen_exp_table.py).
inline constexpr Pair kExp2[64] = {
    {0x1.0000000000000p+0, 0x0.0p+0},
    {0x1.02c9a3e778061p+0, -0x1.19083535b085dp-56},
    {0x1.059b0d3158574p+0, 0x1.d73e2a475b465p-55},
    {0x1.0874518759bc8p+0, 0x1.186be4bb284ffp-57},
    {0x1.0b5586cf9890fp+0, 0x1.8a62e4adc610bp-54},
    {0x1.0e3ec32d3d1a2p+0, 0x1.03a1727c57b53p-59},
    {0x1.11301d0125b51p+0, -0x1.6c51039449b3ap-54},
    {0x1.1429aaea92de0p+0, -0x1.32fbf9af1369ep-54},
    {0x1.172b83c7d517bp+0, -0x1.19041b9d78a76p-55},
    {0x1.1a35beb6fcb75p+0, 0x1.e5b4c7b4968e4p-55},
    {0x1.1d4873168b9aap+0, 0x1.e016e00a2643cp-54},
    {0x1.2063b88628cd6p+0, 0x1.dc775814a8495p-55},
    {0x1.2387a6e756238p+0, 0x1.9b07eb6c70573p-54},
    {0x1.26b4565e27cddp+0, 0x1.2bd339940e9d9p-55},
    {0x1.29e9df51fdee1p+0, 0x1.612e8afad1255p-55},
    {0x1.2d285a6e4030bp+0, 0x1.0024754db41d5p-54},
    {0x1.306fe0a31b715p+0, 0x1.6f46ad23182e4p-55},
    {0x1.33c08b26416ffp+0, 0x1.32721843659a6p-54},
    {0x1.371a7373aa9cbp+0, -0x1.63aeabf42eae2p-54},
    {0x1.3a7db34e59ff7p+0, -0x1.5e436d661f5e3p-56},
    {0x1.3dea64c123422p+0, 0x1.ada0911f09ebcp-55},
    {0x1.4160a21f72e2ap+0, -0x1.ef3691c309278p-58},
    {0x1.44e086061892dp+0, 0x1.89b7a04ef80d0p-59},
    {0x1.486a2b5c13cd0p+0, 0x1.3c1a3b69062f0p-56},
    {0x1.4bfdad5362a27p+0, 0x1.d4397afec42e2p-56},
    {0x1.4f9b2769d2ca7p+0, -0x1.4b309d25957e3p-54},
    {0x1.5342b569d4f82p+0, -0x1.07abe1db13cadp-55},
    {0x1.56f4736b527dap+0, 0x1.9bb2c011d93adp-54},
    {0x1.5ab07dd485429p+0, 0x1.6324c054647adp-54},
    {0x1.5e76f15ad2148p+0, 0x1.ba6f93080e65ep-54},
    {0x1.6247eb03a5585p+0, -0x1.383c17e40b497p-54},
    {0x1.6623882552225p+0, -0x1.bb60987591c34p-54},
    {0x1.6a09e667f3bcdp+0, -0x1.bdd3413b26456p-54},
    {0x1.6dfb23c651a2fp+0, -0x1.bbe3a683c88abp-57},
    {0x1.71f75e8ec5f74p+0, -0x1.16e4786887a99p-55},
    {0x1.75feb564267c9p+0, -0x1.0245957316dd3p-54},
    {0x1.7a11473eb0187p+0, -0x1.41577ee04992fp-55},
    {0x1.7e2f336cf4e62p+0, 0x1.05d02ba15797ep-56},
    {0x1.82589994cce13p+0, -0x1.d4c1dd41532d8p-54},
    {0x1.868d99b4492edp+0, -0x1.fc6f89bd4f6bap-54},
    {0x1.8ace5422aa0dbp+0, 0x1.6e9f156864b27p-54},
    {0x1.8f1ae99157736p+0, 0x1.5cc13a2e3976cp-55},
    {0x1.93737b0cdc5e5p+0, -0x1.75fc781b57ebcp-57},
    {0x1.97d829fde4e50p+0, -0x1.d185b7c1b85d1p-54},
    {0x1.9c49182a3f090p+0, 0x1.c7c46b071f2bep-56},
    {0x1.a0c667b5de565p+0, -0x1.359495d1cd533p-54},
    {0x1.a5503b23e255dp+0, -0x1.d2f6edb8d41e1p-54},
    {0x1.a9e6b5579fdbfp+0, 0x1.0fac90ef7fd31p-54},
    {0x1.ae89f995ad3adp+0, 0x1.7a1cd345dcc81p-54},
    {0x1.b33a2b84f15fbp+0, -0x1.2805e3084d708p-57},
    {0x1.b7f76f2fb5e47p+0, -0x1.5584f7e54ac3bp-56},
    {0x1.bcc1e904bc1d2p+0, 0x1.23dd07a2d9e84p-55},
    {0x1.c199bdd85529cp+0, 0x1.11065895048ddp-55},
    {0x1.c67f12e57d14bp+0, 0x1.2884dff483cadp-54},
    {0x1.cb720dcef9069p+0, 0x1.503cbd1e949dbp-56},
    {0x1.d072d4a07897cp+0, -0x1.cbc3743797a9cp-54},
    {0x1.d5818dcfba487p+0, 0x1.2ed02d75b3707p-55},
    {0x1.da9e603db3285p+0, 0x1.c2300696db532p-54},
    {0x1.dfc97337b9b5fp+0, -0x1.1a5cd4f184b5cp-54},
    {0x1.e502ee78b3ff6p+0, 0x1.39e8980a9cc8fp-55},
    {0x1.ea4afa2a490dap+0, -0x1.e9c23179c2893p-54},
    {0x1.efa1bee615a27p+0, 0x1.dc7f486a4b6b0p-54},
    {0x1.f50765b6e4540p+0, 0x1.9d3e12dd8a18bp-54},
    {0x1.fa7c1819e90d8p+0, 0x1.74853f3a5931ep-55},
};
constexpr double kInvLn2N = 0x1.71547652b82fep+6;   // 64 / ln2
constexpr double kLn2HiN = 0x1.62e42fec00000p-7;    // ln2/64, low 22 bits zero: k * hi exact
constexpr double kLn2LoN = 0x1.d1cf79abc9e3bp-38;   // ln2/64 - kLn2HiN

// e^r - 1 to r^6, for a double or a V2 (two lanes, below): the same operations in the same order.
template <class T>
inline T exp_poly(const T& r) {
  const T r2 = r * r;
  return r + r2 * ((0.5 + r * (1.0 / 6.0)) +
                   r2 * ((1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0)));
}

// exp(x) = 2^e (hi + rest), hi + rest in [0.99, 2), for |x| <= 708.
struct ExpParts {
  double hi, rest;
  std::int64_t e;
};
// With kTail the rounding error of the reduced argument is carried into p: exp does not need it
// (an absolute error of r is a relative one of the result, ~2^-60), expm1 near 0 does (there it
// is relative to a result as small as r itself).
template <bool kTail = false>
inline ExpParts exp_parts(double x) {
  const auto [k, n] = nearest(x * kInvLn2N);
  const double rh = x - k * kLn2HiN;  // exact (Sterbenz, or k = 0)
  const double kl = k * kLn2LoN;
  const double r = rh - kl;
  double p = exp_poly(r);
  if (kTail) p += (rh - r) - kl;  // e^(r + d) - 1 = p + d (1 + p), d ~ 2^-60
  const Pair& t = kExp2[n & 63];
  return {t.hi, t.hi * p + t.lo, n >> 6};
}
// 2^e for a normal exponent.
inline double pow2(std::int64_t e) { return from_bits(static_cast<std::uint64_t>(e + 1023) << 52); }

// Two doubles in one register (SSE2 on x86-64, through GCC's vector extensions; other targets
// lower it to scalar code). + - * on it round each lane as the scalar operation does.
typedef double V2 __attribute__((vector_size(16)));

constexpr double kInvPio2 = 0x1.45f306dc9c883p-1;   // 2/pi
constexpr double kPio2_1 = 0x1.921fb54400000p+0;    // pi/2 = kPio2_1 + kPio2_2 + kPio2_3, the
constexpr double kPio2_2 = 0x1.0b4611a600000p-34;   // first two with 33 bits: n * them exact
constexpr double kPio2_3 = 0x1.3198a2e037073p-69;

// x = n pi/2 + hi + lo, |hi + lo| <= pi/4 (+ an ulp), |lo| <= ulp(hi)/2, for |x| < 4096
// (n < 2^12: n times the 33-bit parts is exact; the error, ~2^-110, is far below an ulp of hi).
struct Reduced {
  double hi, lo;
  std::int64_t n;
};
inline Reduced reduce_pio2(double x) {
  const auto [k, n] = nearest(x * kInvPio2);
  const double a = x - k * kPio2_1;  // exact (Sterbenz)
  const double w = k * kPio2_2;      // exact
  const double h0 = a - w;           // two-sum: h0 + err = a - w exactly
  const double bb = h0 - a;
  const double err = (a - (h0 - bb)) - (w + bb);
  const double l0 = err - k * kPio2_3;
  const double hi = h0 + l0;
  return {hi, l0 - (hi - h0), n};
}

// fdlibm's kernels on [-pi/4, pi/4] with the tail y of the argument.
inline double kernel_sin(double x, double y) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, w = z * z;
  const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const double v = z * x;
  if (y == 0.0) return x + v * (S1 + z * r);  // folded away where y is the constant 0
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}
inline double kernel_cos(double x, double y) {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z;
  const double o = 1.0 - hz;
  return o + (((1.0 - o) - hz) + (z * r - x * y));
}

constexpr double kExpFast = 708.0;  // |x| up to it: exp(x) is a normal double, the table form holds
constexpr double kPio4 = 0x1.921fb54442d18p-1;  // pi/4 rounded down: no reduction up to it
constexpr double kTrigFast = 4096.0;            // |x| below it: the fast reduction holds
constexpr double kTrigTiny = 0x1p-27;  // |x| below it: sin x = x, cos x = 1 (correctly rounded)

}  // namespace detail

inline double exp(double x) {
  if (!(std::fabs(x) <= detail::kExpFast)) return std::exp(x);  // overflow, underflow, NaN
  const detail::ExpParts q = detail::exp_parts(x);
  return (q.hi + q.rest) * detail::pow2(q.e);
}

// exp(a) and exp(b) at once: each lane makes fm::exp's operations in the same order (only the
// reduction's integer part and the table lookup are per lane), so each result has fm::exp's bits
// (tests/core/test_fastmath.cpp). For two independent exponentials on a hot path: about 65
// instructions against 84 for two calls (callgrind, the fuzzy basis).
struct ExpPairResult {
  double a, b;
};
inline ExpPairResult exp_pair(double a, double b) {
  if (!(std::fabs(a) <= detail::kExpFast && std::fabs(b) <= detail::kExpFast))
    return {exp(a), exp(b)};  // a lane outside the fast range (or NaN): one at a time
  using detail::kShift;  // detail::nearest in each lane
  using detail::V2;
  const V2 x = {a, b};
  const V2 shifted = x * detail::kInvLn2N + kShift;
  const V2 k = shifted - kShift;
  const std::uint64_t base = detail::to_bits(kShift);
  const auto n0 = static_cast<std::int64_t>(detail::to_bits(shifted[0]) - base);
  const auto n1 = static_cast<std::int64_t>(detail::to_bits(shifted[1]) - base);
  const V2 r = (x - k * detail::kLn2HiN) - k * detail::kLn2LoN;
  const V2 p = detail::exp_poly(r);
  const detail::Pair& t0 = detail::kExp2[n0 & 63];
  const detail::Pair& t1 = detail::kExp2[n1 & 63];
  const V2 hi = {t0.hi, t1.hi}, lo = {t0.lo, t1.lo};
  const V2 scale = {detail::pow2(n0 >> 6), detail::pow2(n1 >> 6)};
  const V2 e = (hi + (hi * p + lo)) * scale;
  return {e[0], e[1]};
}

inline double sin(double x) {
  const double a = std::fabs(x);
  if (a <= detail::kPio4) return a < detail::kTrigTiny ? x : detail::kernel_sin(x, 0.0);
  if (!(a < detail::kTrigFast)) return std::sin(x);  // large, infinite, NaN
  const detail::Reduced r = detail::reduce_pio2(x);
  const double v = (r.n & 1) ? detail::kernel_cos(r.hi, r.lo) : detail::kernel_sin(r.hi, r.lo);
  return (r.n & 2) ? -v : v;
}

struct SinCosPair {
  double sin, cos;
};
// sin and cos with one reduction; .sin has fm::sin's bits.
inline SinCosPair sincos(double x) {
  const double a = std::fabs(x);
  if (a <= detail::kPio4) {
    if (a < detail::kTrigTiny) return {x, 1.0};
    return {detail::kernel_sin(x, 0.0), detail::kernel_cos(x, 0.0)};
  }
  if (!(a < detail::kTrigFast)) return {std::sin(x), std::cos(x)};
  const detail::Reduced r = detail::reduce_pio2(x);
  const double s = detail::kernel_sin(r.hi, r.lo), c = detail::kernel_cos(r.hi, r.lo);
  switch (r.n & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

// e^x - 1 without cancellation: near 0 its Taylor polynomial (keeps -0 and tiny x); further out
// the exp decomposition, 2^e hi - 1 with its rounding error (none for 0.5 <= 2^e hi <= 2^53).
inline double expm1(double x) {
  if (!(std::fabs(x) <= detail::kExpFast)) return std::expm1(x);  // overflow, -1, NaN
  if (std::fabs(x) < 0.0325) {  // |n| <= 3, where the table form cancels: Taylor to x^8 (0.03 ulp)
    if (x == 0.0) return x;  // keeps -0
    const double x2 = x * x;
    return x + x2 * ((0.5 + x * (1.0 / 6.0)) + x2 * ((1.0 / 24.0 + x * (1.0 / 120.0)) +
                                                     x2 * ((1.0 / 720.0 + x * (1.0 / 5040.0)) +
                                                           x2 * (1.0 / 40320.0))));
  }
  const detail::ExpParts q = detail::exp_parts<true>(x);
  const double s = detail::pow2(q.e);
  const double h = s * q.hi;            // exact
  const double d = h - 1.0;             // exact for 0.5 <= h <= 2^53 (then err = 0); below,
  const double err = h - (d + 1.0);     // err is its rounding error (fast two-sum, |-1| >= h)
  return d + (s * q.rest + err);
}

inline double tanh(double x) {
  const double a = std::fabs(x);
  if (!(a < 22.0)) return std::isnan(x) ? x : std::copysign(1.0, x);  // tanh(22) rounds to 1
  if (a < 0x1p-28) return x;                                          // tanh x = x - x^3/3
  const double t = expm1(2.0 * a);
  const double y = a < 1.0 ? t / (t + 2.0) : 1.0 - 2.0 / (t + 2.0);
  return std::copysign(y, x);
}

// log: x = 2^k (1 + f), sqrt(2)/2 < 1 + f < sqrt(2), then fdlibm's e_log.c (s = f / (2 + f) and
// a degree-14 polynomial in s). Used for the sensor noise and the initial drift (Box-Muller).
inline double log(double x) {
  if (!(x >= 0x1p-1022 && x <= 0x1.fffffffffffffp1023)) return std::log(x);  // <= 0, tiny, inf, NaN
  constexpr double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01,
                   Lg3 = 2.857142874366239149e-01, Lg4 = 2.222219843214978396e-01,
                   Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
                   Lg7 = 1.479819860511658591e-01;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3fe62e42 fee00000
  constexpr double kLn2Lo = 1.90821492927058770002e-10;  // 0x3dea39ef 35793c76
  const std::uint64_t ix = detail::to_bits(x);
  const auto hx = static_cast<std::uint32_t>(ix >> 32);
  const std::uint32_t m = hx & 0x000fffffu;
  const std::uint32_t i = (m + 0x95f64u) & 0x100000u;  // 1 if the significand >= sqrt(2)
  const int k = static_cast<int>(hx >> 20) - 1023 + static_cast<int>(i >> 20);
  const std::uint64_t top = static_cast<std::uint64_t>(m | (i ^ 0x3ff00000u)) << 32;
  const double f = detail::from_bits(top | (ix & 0xffffffffu)) - 1.0;  // exact
  const double s = f / (2.0 + f), z = s * s, w = z * z;
  const double r = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7))) + w * (Lg2 + w * (Lg4 + w * Lg6));
  const double hfsq = 0.5 * f * f, dk = k;
  return dk * kLn2Hi - ((hfsq - (s * (hfsq + r) + dk * kLn2Lo)) - f);
}

}  // namespace fjm::fm

// sin and cos of the link angle x1: the controller's transform (10) needs both (z3 sin x1, z4
// cos x1); the in-process simulator shares the sine with the plant's first RK4 stage.
#pragma once

#include "fjm/fastmath.hpp"

namespace fjm {

struct SinCos {
  double sin, cos;
};

// One argument reduction for both: bit for bit fm::sin(x) and the cosine fm::sincos gives
// (tests/core/test_fastmath.cpp).
inline SinCos sincos_of(double x) {
  const fm::SinCosPair p = fm::sincos(x);
  return {p.sin, p.cos};
}

}  // namespace fjm

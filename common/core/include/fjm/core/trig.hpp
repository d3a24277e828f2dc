// sin and cos of the link angle x1: the controller's transform (10) needs both (z3 sin x1, z4
// cos x1); the in-process simulator shares the sine with the plant's first RK4 stage.
#pragma once

#include "fjm/core/fastmath.hpp"

namespace fjm {

using SinCos = fm::SinCosPair;

// One argument reduction for both: .sin is bit for bit fm::sin(x) (tests/core/test_fastmath.cpp).
inline SinCos sincos_of(double x) { return fm::sincos(x); }

}  // namespace fjm

// sin and cos of the link angle x1: the controller's transform (10) needs both (z3 sin x1, z4
// cos x1); the in-process simulator shares the sine with the plant's first RK4 stage.
#pragma once

#include <cmath>

namespace fjm {

struct SinCos {
  double sin, cos;
};

// glibc's sincos: bit for bit std::sin(x) and std::cos(x) (tests/core/test_equations.cpp), in
// about the time of one of them.
inline SinCos sincos_of(double x) {
  SinCos r;
  ::sincos(x, &r.sin, &r.cos);
  return r;
}

}  // namespace fjm

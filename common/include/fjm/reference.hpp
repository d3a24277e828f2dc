// Iteration-varying reference y_d,k(t) = offset + sum_j (A_j + dA_j k) sin((w_j + dw_j k) t + phase_j)
// with its first three derivatives in closed form.
#pragma once

#include <vector>

#include "fjm/scenario.hpp"

namespace fjm {

struct ReferenceSample {
  double y = 0, yd = 0, ydd = 0, yddd = 0;
};

class Reference {
 public:
  Reference(const ReferenceSpec& spec, int iteration);
  ReferenceSample at(double t) const;

 private:
  struct Term {
    double a, w, phase;
  };
  double offset_;
  std::vector<Term> terms_;
};

}  // namespace fjm

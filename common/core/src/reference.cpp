#include "fjm/core/reference.hpp"

#include <cmath>

#include "fjm/core/fastmath.hpp"
namespace fjm {

Reference::Reference(const ReferenceSpec& spec, int k) : offset_(spec.offset) {
  terms_.reserve(spec.terms.size());
  // reference.ramp_iterations N > 0: the motion of iteration k about its start y_d,k(0) scaled
  // by r = min(1, (k + 1) / N): the amplitudes times r, the offset plus (1 - r) sum_j a_j sin phase_j
  const int N = spec.ramp_iterations;
  const double ramp = N > 0 && k + 1 < N ? double(k + 1) / double(N) : 1.0;
  for (const auto& tr : spec.terms) {
    double a = tr.amplitude + tr.amplitude_per_iteration * k;
    if (ramp != 1.0) {
      offset_ += (1.0 - ramp) * a * fm::sin(tr.phase);
      a *= ramp;
    }
    terms_.push_back({a, tr.frequency + tr.frequency_per_iteration * k, tr.phase});
  }
}

ReferenceSample Reference::at(double t) const {
  ReferenceSample r;
  r.y = offset_;
  for (const auto& tr : terms_) {
    const double arg = tr.w * t + tr.phase;
    const fm::SinCosPair sc = fm::sincos(arg);
    const double sn = sc.sin, cs = sc.cos;
    const double aw = tr.a * tr.w, aw2 = aw * tr.w, aw3 = aw2 * tr.w;
    r.y += tr.a * sn;
    r.yd += aw * cs;
    r.ydd -= aw2 * sn;
    r.yddd -= aw3 * cs;
  }
  return r;
}

ReferenceStepper::ReferenceStepper(const Reference& ref, double dt)
    : offset_(ref.offset()), dt_(dt) {
  for (const auto& tr : ref.terms()) {
    const double aw = tr.a * tr.w, aw2 = aw * tr.w, aw3 = aw2 * tr.w;
    const fm::SinCosPair step = fm::sincos(tr.w * dt);
    terms_.push_back({tr.a, tr.w, tr.phase, step.cos, step.sin, aw, aw2, aw3, 0.0, 0.0});
  }
}

ReferenceSample ReferenceStepper::at_tick(int i) {
  const bool anchor = i != last_ + 1 || i % kAnchor == 0;
  last_ = i;
  const double t = i * dt_;
  ReferenceSample r;
  r.y = offset_;
  for (auto& tr : terms_) {
    if (anchor) {
      const double arg = tr.w * t + tr.phase;
      const fm::SinCosPair sc = fm::sincos(arg);
      tr.sn = sc.sin;
      tr.cs = sc.cos;
    } else {
      const double sn = tr.sn * tr.cw + tr.cs * tr.sw;
      const double cs = tr.cs * tr.cw - tr.sn * tr.sw;
      tr.sn = sn;
      tr.cs = cs;
    }
    r.y += tr.a * tr.sn;
    r.yd += tr.aw * tr.cs;
    r.ydd -= tr.aw2 * tr.sn;
    r.yddd -= tr.aw3 * tr.cs;
  }
  return r;
}

}  // namespace fjm

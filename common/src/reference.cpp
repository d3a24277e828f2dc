#include "fjm/reference.hpp"

#include <cmath>

namespace fjm {

Reference::Reference(const ReferenceSpec& spec, int k) : offset_(spec.offset) {
  terms_.reserve(spec.terms.size());
  for (const auto& tr : spec.terms)
    terms_.push_back({tr.amplitude + tr.amplitude_per_iteration * k,
                      tr.frequency + tr.frequency_per_iteration * k, tr.phase});
}

ReferenceSample Reference::at(double t) const {
  ReferenceSample r;
  r.y = offset_;
  for (const auto& tr : terms_) {
    const double arg = tr.w * t + tr.phase;
    const double sn = std::sin(arg), cs = std::cos(arg);
    const double aw = tr.a * tr.w, aw2 = aw * tr.w, aw3 = aw2 * tr.w;
    r.y += tr.a * sn;
    r.yd += aw * cs;
    r.ydd -= aw2 * sn;
    r.yddd -= aw3 * cs;
  }
  return r;
}

}  // namespace fjm

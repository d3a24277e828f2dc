// What the node sources (controller, memory, plant) share; not part of the library's interface.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

#include "fjm/nodes/port.hpp"

namespace fjm::nodes::detail {

// b - a in milliseconds (negative when b is earlier).
inline double ms_between(TimePoint a, TimePoint b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A run id as it goes into a log line: at most 64 characters of it, then "..." (a hostile
// sample may carry a long one).
inline std::string shown(const std::string& id) {
  constexpr std::size_t kMax = 64;
  return id.size() <= kMax ? id : id.substr(0, kMax) + "...";
}

}  // namespace fjm::nodes::detail

// A small M1 scenario as canonical text (as a controller sends it in a resume request), for the
// memory tests: its name, c1 and timing vary per test.
#pragma once

#include <sstream>
#include <string>

#include "fjm/scenario_io/scenario_io.hpp"

namespace fjm::testing {

inline std::string m1_scenario_text(const std::string& name, double c1, const char* timing) {
  std::ostringstream y;
  y << "name: " << name
    << "\n"
       "plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,\n"
       "        initial_state: [0.5, -0.02, 1.45, -0.05]}\n"
       "reference:\n"
       "  terms:\n"
       "    - {amplitude: 0.5, frequency: 1.0}\n"
       "timing: "
    << timing
    << "\n"
       "controller: {method: M1, c1: "
    << c1
    << ", lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9, eta: 10.0,\n"
       "             alpha: 0.9, beta: 2.0, kc: 0.07}\n";
  return scenario_to_yaml(parse_scenario(y.str()));
}

inline std::string hash_of(const std::string& yaml) {
  return scenario_hash_hex(parse_scenario(yaml));
}

}  // namespace fjm::testing

// The paper's M1 scenario in pieces, for tests that build scenario texts: the plant, the
// controller block, and a small whole scenario as canonical text.
#pragma once

#include <sstream>
#include <string>

#include "fjm/scenario_io/scenario_io.hpp"

namespace fjm::testing {

// What parse_scenario says of text: the ScenarioError's one line, or "accepted".
inline std::string parse_error(const std::string& text) {
  try {
    fjm::parse_scenario(text);
  } catch (const fjm::ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

// The paper's plant, one flow-style entry (two lines).
inline std::string paper_plant() {
  return "plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,\n"
         "        initial_state: [0.5, -0.02, 1.45, -0.05]}\n";
}

// The paper's M1 controller (kc 0.07) as a block, one key per line ("  c1: 2.0", ...), so that a
// test can edit single lines or append keys after it (it ends the text).
inline std::string paper_m1_controller(const std::string& c1 = "2.0") {
  return "controller:\n"
         "  method: M1\n"
         "  c1: " + c1 + "\n"
         "  lambda: [1.0, 2.0, 2.0]\n"
         "  iota: 12.0\n"
         "  zeta: 0.9\n"
         "  eta: 10.0\n"
         "  alpha: 0.9\n"
         "  beta: 2.0\n"
         "  kc: 0.07\n";
}

// A small M1 scenario as canonical text (as a controller sends it in a resume request), for the
// memory tests: its name, c1 and timing vary per test.
inline std::string m1_scenario_text(const std::string& name, double c1, const char* timing) {
  std::ostringstream c1_text;
  c1_text << c1;
  const std::string y = "name: " + name + "\n" + paper_plant() +
                        "reference:\n"
                        "  terms:\n"
                        "    - {amplitude: 0.5, frequency: 1.0}\n"
                        "timing: " + timing + "\n" + paper_m1_controller(c1_text.str());
  return scenario_to_yaml(parse_scenario(y));
}

inline std::string hash_of(const std::string& yaml) {
  return scenario_hash_hex(parse_scenario(yaml));
}

}  // namespace fjm::testing

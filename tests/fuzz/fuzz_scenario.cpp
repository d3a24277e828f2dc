// libFuzzer target: YAML text -> fjm::parse_scenario (the loader fjm-sim, fjm-controller,
// fjm-plant and fjm-memory use). A ScenarioError is the expected answer to bad text; any other
// exception, crash, leak or UB is a finding. An accepted scenario must survive its canonical
// dump: parse_scenario(scenario_to_yaml(s)) is accepted and hashes the same.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fjm/core/scenario.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fjm::Scenario sc;
  try {
    sc = fjm::parse_scenario(text, "fuzz.yaml");
  } catch (const fjm::ScenarioError&) {
    return 0;
  }
  const std::string dump = fjm::scenario_to_yaml(sc);
  try {
    const fjm::Scenario again = fjm::parse_scenario(dump, "fuzz.yaml");
    if (fjm::scenario_hash(again) != fjm::scenario_hash(sc)) {
      std::fprintf(stderr, "canonical dump changes the hash:\n%s\n", dump.c_str());
      std::abort();
    }
  } catch (const fjm::ScenarioError& e) {
    std::fprintf(stderr, "canonical dump of an accepted scenario refused: %s\n%s\n", e.what(),
                 dump.c_str());
    std::abort();
  }
  return 0;
}

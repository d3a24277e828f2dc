#include "fjm/app/dds_ports.hpp"

#include "fjm/cli/exit_codes.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

namespace fjm::app {

Scenario load_scenario(const std::string& path) {
  try {
    return load_scenario_file(path);
  } catch (const std::exception& e) {
    throw ExitError(kExitUsage, e.what());
  }
}

}  // namespace fjm::app

// libFuzzer target: fjm-plant's sample handlers. Each input is a sequence of samples
// (fuzz_common.hpp) decoded with fastcdr as Fast DDS decodes them and handed to
// PlantNode::on_trial / on_command (and on_controller_lost, on_timer), with the manual clock
// moved and on_timer called after every event, as services/plant/main.cpp does (lockstep). The
// node runs the fuzz scenario (50 ticks) as run "fuzz".
//
// Setup byte: bit 0 = realtime mode (on_period after every event instead of lockstep only).
// Record kinds: 0 TrialCommand, 1 ControlCommand, 2 controller lost, 3 timer only.
// Fix bits: kFixRun: run_id := "fuzz"; kFixProgress: a command's iteration, attempt and tick :=
// the plant's; kFixShape: a trial's command := START, n_ticks and dt := the scenario's.
// Oracle: every published state is finite (the plant saturates its input; it rejects
// non-finite commands).
#include <chrono>
#include <cmath>
#include <cstdint>

#include <spdlog/spdlog.h>

#include "fuzz_common.hpp"
#include "fjm.h"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"

namespace {

using fjm::nodes::testing::FakeOutbox;
using fjm::nodes::testing::ManualClock;
namespace fz = fjm::fuzz;

bool finite(const fjm::PlantState& s) {
  for (double v : s.x())
    if (!std::isfinite(v)) return false;
  return std::isfinite(s.t()) && std::isfinite(s.applied_torque());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  fz::scenario();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  FakeOutbox<fjm::PlantState> state;
  fjm::nodes::PlantConfig cfg;
  cfg.run_id = fz::kRunId;
  cfg.realtime = data[0] & 1;
  fjm::nodes::PlantNode node(fz::scenario(), cfg, state);
  ManualClock clock;
  node.start(clock.now);

  fz::RecordReader reader(data + 1, size - 1);
  fz::Record r;
  while (reader.next(r)) {
    clock.advance(std::chrono::milliseconds(r.advance_ms));
    switch (r.kind % 4) {
      case 0: {
        fjm::TrialCommand c;
        if (!fz::decode(r.data, r.size, c)) break;
        if (r.fix & fz::kFixRun) c.run_id(fz::kRunId);
        if (r.fix & fz::kFixShape) {
          c.command(fjm::TRIAL_START);
          c.n_ticks(fz::scenario().timing.ticks());
          c.dt(fz::scenario().timing.dt);
        }
        node.on_trial(c, clock.now);
        break;
      }
      case 1: {
        fjm::ControlCommand c;
        if (!fz::decode(r.data, r.size, c)) break;
        if (r.fix & fz::kFixRun) c.run_id(fz::kRunId);
        if (r.fix & fz::kFixProgress) {
          c.iteration(node.iteration());
          c.attempt(node.attempt());
          c.tick(node.tick());
        }
        node.on_command(c, clock.now);
        break;
      }
      case 2:
        node.on_controller_lost(clock.now);
        break;
      default:
        break;
    }
    node.on_timer(clock.now);
    if (cfg.realtime) node.on_period(clock.now);
    for (const auto& s : state.sent_)
      fz::require(finite(s), "the plant published a non-finite state");
    state.sent_.clear();
  }
  node.stop();
  return 0;
}

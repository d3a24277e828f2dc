// libFuzzer target: fjm-controller's sample handlers. Each input is a sequence of samples
// (fuzz_common.hpp) decoded with fastcdr as Fast DDS decodes them and handed to
// ControllerNode::on_state / on_reply / on_restore / on_committed, with the manual clock moved
// and on_timer called after every event, as services/controller/main.cpp does. The node runs
// the fuzz scenario (50 ticks, 3 iterations) as run "fuzz", every peer matched; start() first.
// Feeding stops when the node has finished (the program exits then).
//
// Setup byte: bit 0 = ask for a new run (ControllerConfig::new_run); bits 1-7 seed the request
// and attempt ids.
// Record kinds: 0 PlantState, 1 ResumeReply, 2 LearningChunk (restore), 3 LearningCommitted,
// 4 timer only.
// Fix bits: kFixRun: run_id := "fuzz"; kFixProgress: a state's iteration and attempt := the
// node's, a reply's request id := the node's, a committed's iteration := the node's.
// FJM_FUZZ_STRICT=1: abort on a non-finite ControlCommand the node publishes.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>

#include <spdlog/spdlog.h>

#include "fuzz_common.hpp"
#include "fjm.h"
#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/testing.hpp"

namespace {

using fjm::nodes::testing::FakeLink;
using fjm::nodes::testing::FakeOutbox;
using fjm::nodes::testing::ManualClock;
namespace fz = fjm::fuzz;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  fz::scenario();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  FakeOutbox<fjm::TrialCommand> trial;
  FakeOutbox<fjm::ControlCommand> command;
  FakeOutbox<fjm::TrackingError> tracking;
  FakeOutbox<fjm::IterationSummary> summary;
  FakeOutbox<fjm::LearningChunk> chunks;
  FakeOutbox<fjm::ResumeRequest> request;
  FakeLink link;
  fjm::nodes::ControllerConfig cfg;
  cfg.run_id = fz::kRunId;
  cfg.new_run = data[0] & 1;
  cfg.seed = data[0] >> 1;
  fjm::nodes::ControllerNode node(
      fz::scenario(), cfg,
      fjm::nodes::ControllerPorts{trial, command, tracking, summary, chunks, request, link, link,
                                  link, link});
  ManualClock clock;
  node.start(clock.now);
  node.on_timer(clock.now);

  fz::RecordReader reader(data + 1, size - 1);
  fz::Record r;
  while (!node.finished() && reader.next(r)) {
    clock.advance(std::chrono::milliseconds(r.advance_ms));
    switch (r.kind % 5) {
      case 0: {
        fjm::PlantState s;
        if (!fz::decode(r.data, r.size, s)) break;
        if (r.fix & fz::kFixRun) s.run_id(fz::kRunId);
        if (r.fix & fz::kFixProgress) {
          s.iteration(node.iteration());
          s.attempt(node.attempt());
        }
        node.on_state(s, clock.now);
        break;
      }
      case 1: {
        fjm::ResumeReply m;
        if (!fz::decode(r.data, r.size, m)) break;
        if (r.fix & fz::kFixRun) m.run_id(fz::kRunId);
        if (r.fix & fz::kFixProgress) m.request_id(node.request_id());
        node.on_reply(m, clock.now);
        break;
      }
      case 2: {
        fjm::LearningChunk c;
        if (!fz::decode(r.data, r.size, c)) break;
        if (r.fix & fz::kFixRun) c.run_id(fz::kRunId);
        node.on_restore(c, clock.now);
        break;
      }
      case 3: {
        fjm::LearningCommitted c;
        if (!fz::decode(r.data, r.size, c)) break;
        if (r.fix & fz::kFixRun) c.run_id(fz::kRunId);
        if (r.fix & fz::kFixProgress) c.iteration(node.iteration());
        node.on_committed(c, clock.now);
        break;
      }
      default:
        break;
    }
    node.on_timer(clock.now);
    if (fz::strict())
      for (const auto& c : command.sent_)
        fz::require(std::isfinite(c.u()), "the controller published a non-finite command");
    command.sent_.clear();
    tracking.sent_.clear();
    node.take_results();
  }
  return 0;
}

// libFuzzer target: fjm-memory's sample handlers. Each input is a sequence of samples
// (fuzz_common.hpp) decoded with fastcdr as Fast DDS decodes them and handed to
// MemoryNode::handle(ResumeRequest / IterationSummary / LearningChunk / TrackingError), with the
// manual clock moved and on_timer called after every event, as services/memory/main.cpp does;
// finish() at the end. A fresh SQLite file (a copy of an empty store, in /dev/shm) and node per
// input.
//
// Setup byte bit 0: the store already holds run "fuzz" of the fuzz scenario, no iteration (as
// after a memory restart that followed the controller's new-run request).
// Record kinds: 0 ResumeRequest, 1 IterationSummary, 2 LearningChunk, 3 TrackingError, 4 timer.
// Fix bits: kFixRun: run_id := "fuzz"; kFixProgress: iteration := last committed + 1 (a request:
// scenario text and hash := the fuzz scenario's, request id kept).
// Oracle at the end: the store passes integrity_check.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "fuzz_common.hpp"
#include "fjm.h"
#include "fjm/nodes/memory_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/store/store.hpp"

namespace {

using fjm::nodes::testing::FakeOutbox;
using fjm::nodes::testing::ManualClock;
namespace fz = fjm::fuzz;

std::string g_dir;
std::string g_yaml, g_hash;
// The bytes of a fresh store, and of one that holds the new run "fuzz" of the fuzz scenario
// (created by the node from a new-run request): creating them per input is slow.
std::string g_empty_store, g_run_store;

void remove_db(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::remove((path + suffix).c_str());
}

fjm::ResumeRequest new_run_request() {
  fjm::ResumeRequest q;
  q.run_id(fz::kRunId);
  q.scenario_hash(g_hash);
  q.scenario_yaml(g_yaml);
  q.new_run(true);
  q.request_id(42);
  return q;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  g_dir = fjm::fuzz::temp_dir("fjm-fuzz-memory");
  g_yaml = fjm::scenario_to_yaml(fz::scenario());
  g_hash = fjm::scenario_hash_hex(fz::scenario());
  const std::string path = g_dir + "/memory.db";
  auto bytes = [&] {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  {
    fjm::LearningStore store(path, false, fjm::Durability::Normal);
  }
  g_empty_store = bytes();
  {
    fjm::LearningStore store(path, false, fjm::Durability::Normal);
    FakeOutbox<fjm::ResumeReply> reply;
    FakeOutbox<fjm::LearningChunk> restore;
    FakeOutbox<fjm::LearningCommitted> committed;
    fjm::nodes::MemoryNode node(store, reply, restore, committed);
    fjm::nodes::testing::ManualClock clock;
    node.handle(new_run_request(), clock.now);
    node.finish(clock.now);
    if (reply.sent_.size() != 1 || reply.sent_[0].status() != fjm::RESUME_NEW_RUN) std::abort();
    store.checkpoint();
  }
  g_run_store = bytes();
  remove_db(path);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string path = g_dir + "/memory.db";
  remove_db(path);
  {
    const std::string& bytes = (data[0] & 1) ? g_run_store : g_empty_store;
    std::ofstream f(path, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
  }
  {
    fjm::LearningStore store(path, false, fjm::Durability::Normal);
    FakeOutbox<fjm::ResumeReply> reply;
    FakeOutbox<fjm::LearningChunk> restore;
    FakeOutbox<fjm::LearningCommitted> committed;
    fjm::nodes::MemoryNode::Options options;
    options.match_wait = std::chrono::milliseconds(50);
    fjm::nodes::MemoryNode node(store, reply, restore, committed, options);
    ManualClock clock;
    fz::RecordReader reader(data + 1, size - 1);
    fz::Record r;
    auto next_k = [&] { return store.last_committed(fz::kRunId) + 1; };
    while (reader.next(r)) {
      clock.advance(std::chrono::milliseconds(r.advance_ms));
      switch (r.kind % 5) {
        case 0: {
          fjm::ResumeRequest q;
          if (!fz::decode(r.data, r.size, q)) break;
          if (r.fix & fz::kFixRun) q.run_id(fz::kRunId);
          if (r.fix & fz::kFixProgress) {
            q.scenario_yaml(g_yaml);
            q.scenario_hash(g_hash);
          }
          node.handle(q, clock.now);
          break;
        }
        case 1: {
          fjm::IterationSummary s;
          if (!fz::decode(r.data, r.size, s)) break;
          if (r.fix & fz::kFixRun) s.run_id(fz::kRunId);
          if (r.fix & fz::kFixProgress) s.iteration(next_k());
          node.handle(s, clock.now);
          break;
        }
        case 2: {
          fjm::LearningChunk c;
          if (!fz::decode(r.data, r.size, c)) break;
          if (r.fix & fz::kFixRun) c.run_id(fz::kRunId);
          if (r.fix & fz::kFixProgress) c.iteration(next_k());
          node.handle(c, clock.now);
          break;
        }
        case 3: {
          fjm::TrackingError e;
          if (!fz::decode(r.data, r.size, e)) break;
          if (r.fix & fz::kFixRun) e.run_id(fz::kRunId);
          if (r.fix & fz::kFixProgress) e.iteration(next_k());
          node.handle(e, clock.now);
          break;
        }
        default:
          break;
      }
      node.on_timer(clock.now);
    }
    node.finish(clock.now);
    fz::require(store.integrity_check() == "ok", "the memory left a store failing integrity_check");
  }
  remove_db(path);
  return 0;
}

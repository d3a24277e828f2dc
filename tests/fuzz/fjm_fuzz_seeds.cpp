// Writes the sample-sequence seed corpora of the node fuzz targets (tests/fuzz/corpus/*): a real
// in-process run of the fuzz scenario (fuzz_common.hpp) with PlantNode, ControllerNode and a real
// MemoryNode (SQLite file in a temp dir) connected through an in-memory bus, every sample each
// node receives recorded (CDR, in the record format of fuzz_common.hpp). Then a second
// controller resumes the run from the same memory (restore chunks). Also writes the history file
// of that run as a seed of fuzz_store.
//
//   fjm_fuzz_seeds OUTDIR    (creates OUTDIR/{memory_node,controller_node,plant_node,store}/)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "fuzz_common.hpp"
#include "fjm.h"
#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/memory_node.hpp"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/store/store.hpp"

namespace {

using namespace std::chrono_literals;
using fjm::nodes::TimePoint;
namespace fz = fjm::fuzz;

using Bus = std::deque<std::function<void()>>;

// What one node receives, as a fuzz input.
struct Stream {
  struct Rec {
    std::uint8_t kind, advance;
    std::vector<std::uint8_t> payload;
  };
  std::vector<Rec> recs;
  TimePoint last{};
  bool started = false;
  template <class T>
  void add(std::uint8_t kind, const T& sample, TimePoint now) {
    long adv = started ? long(std::chrono::duration_cast<std::chrono::milliseconds>(now - last).count()) : 0;
    if (adv > 255) adv = 255;
    started = true;
    last = now;
    recs.push_back({kind, std::uint8_t(adv), fz::encode(sample)});
  }
  // The fuzz input: setup byte, then the records (all, or those of the kinds in `kinds`; at
  // most `max` of them), each with fix bits `fix`.
  std::vector<std::uint8_t> input(std::uint8_t setup = 0, std::vector<int> kinds = {},
                                  std::size_t max = SIZE_MAX, std::uint8_t fix = 0) const {
    std::vector<std::uint8_t> out{setup};
    std::size_t n = 0;
    for (const auto& r : recs) {
      if (!kinds.empty() && std::find(kinds.begin(), kinds.end(), r.kind) == kinds.end()) continue;
      if (n++ >= max) break;
      fz::append_record(out, r.kind, fix, r.advance, r.payload);
    }
    return out;
  }
};

template <class T>
class BusOutbox : public fjm::nodes::Outbox<T> {
 public:
  BusOutbox(Bus& bus, std::function<void(const T&)> deliver) : bus_(bus), deliver_(std::move(deliver)) {}
  bool publish(const T& s) override {
    if (deliver_) bus_.push_back([this, s] { deliver_(s); });
    return true;
  }
  int matched() const override { return 1; }

 private:
  Bus& bus_;
  std::function<void(const T&)> deliver_;
};

struct Cell {
  fjm::nodes::testing::ManualClock clock;
  Bus bus;
  fjm::nodes::testing::FakeLink link;
  Stream mem, ctrl, plant;
  std::unique_ptr<fjm::nodes::ControllerNode> controller;
  std::unique_ptr<fjm::nodes::PlantNode> plant_node;
  std::unique_ptr<fjm::nodes::MemoryNode> memory;
  fjm::LearningStore& store;

  BusOutbox<fjm::PlantState> state{bus, [this](const fjm::PlantState& x) {
    ctrl.add(0, x, clock.now);
    controller->on_state(x, clock.now);
  }};
  BusOutbox<fjm::TrialCommand> trial{bus, [this](const fjm::TrialCommand& c) {
    plant.add(0, c, clock.now);
    plant_node->on_trial(c, clock.now);
  }};
  BusOutbox<fjm::ControlCommand> command{bus, [this](const fjm::ControlCommand& c) {
    plant.add(1, c, clock.now);
    plant_node->on_command(c, clock.now);
  }};
  BusOutbox<fjm::TrackingError> tracking{bus, [this](const fjm::TrackingError& e) {
    mem.add(3, e, clock.now);
    memory->handle(e, clock.now);
  }};
  BusOutbox<fjm::IterationSummary> summary{bus, [this](const fjm::IterationSummary& s) {
    mem.add(1, s, clock.now);
    memory->handle(s, clock.now);
  }};
  BusOutbox<fjm::LearningChunk> chunks{bus, [this](const fjm::LearningChunk& c) {
    mem.add(2, c, clock.now);
    memory->handle(c, clock.now);
  }};
  BusOutbox<fjm::ResumeRequest> request{bus, [this](const fjm::ResumeRequest& q) {
    mem.add(0, q, clock.now);
    memory->handle(q, clock.now);
  }};
  BusOutbox<fjm::ResumeReply> reply{bus, [this](const fjm::ResumeReply& m) {
    ctrl.add(1, m, clock.now);
    controller->on_reply(m, clock.now);
  }};
  BusOutbox<fjm::LearningChunk> restore{bus, [this](const fjm::LearningChunk& c) {
    ctrl.add(2, c, clock.now);
    controller->on_restore(c, clock.now);
  }};
  BusOutbox<fjm::LearningCommitted> committed{bus, [this](const fjm::LearningCommitted& c) {
    ctrl.add(3, c, clock.now);
    controller->on_committed(c, clock.now);
  }};

  Cell(fjm::LearningStore& s, int iterations) : store(s) {
    fjm::nodes::ControllerConfig cfg;
    cfg.run_id = fz::kRunId;
    cfg.seed = 0;  // the fuzz target's setup byte 0
    cfg.iterations = iterations;
    controller = std::make_unique<fjm::nodes::ControllerNode>(
        fz::scenario(), cfg,
        fjm::nodes::ControllerPorts{trial, command, tracking, summary, chunks, request, link, link,
                                    link, link});
    fjm::nodes::PlantConfig pc;
    pc.run_id = fz::kRunId;
    plant_node = std::make_unique<fjm::nodes::PlantNode>(fz::scenario(), pc, state);
    memory = std::make_unique<fjm::nodes::MemoryNode>(store, reply, restore, committed);
  }

  int run() {
    controller->start(clock.now);
    plant_node->start(clock.now);
    for (int rounds = 0; !controller->finished() && rounds < 5000; ++rounds) {
      while (!bus.empty()) {
        auto f = std::move(bus.front());
        bus.pop_front();
        f();
        memory->on_timer(clock.now);
      }
      if (controller->finished()) break;
      clock.advance(1ms);
      controller->on_timer(clock.now);
      plant_node->on_timer(clock.now);
      memory->on_timer(clock.now);
    }
    while (!bus.empty()) {
      auto f = std::move(bus.front());
      bus.pop_front();
      f();
    }
    memory->finish(clock.now);
    return controller->exit_code();
  }
};

void write(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
}

std::vector<std::uint8_t> read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fjm_fuzz_seeds OUTDIR\n");
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);
  const std::string out = argv[1];
  for (const char* d : {"", "/memory_node", "/controller_node", "/plant_node", "/store"})
    mkdir((out + d).c_str(), 0755);
  char tmpl[] = "/tmp/fjm-fuzz-seeds-XXXXXX";
  if (!mkdtemp(tmpl)) return 1;
  const std::string db = std::string(tmpl) + "/seed.db";

  {
    fjm::LearningStore store(db);
    // A new run of 2 iterations, then a resume that runs the third.
    Cell first(store, 2);
    if (int code = first.run(); code != 0) {
      std::fprintf(stderr, "seed run failed: exit %d: %s\n", code, first.controller->message().c_str());
      return 1;
    }
    Cell second(store, 0);
    if (int code = second.run(); code != 0) {
      std::fprintf(stderr, "resumed seed run failed: exit %d: %s\n", code,
                   second.controller->message().c_str());
      return 1;
    }
    const std::uint8_t fix = fz::kFixRun | fz::kFixProgress;
    write(out + "/memory_node/new_run_2_iterations", first.mem.input());
    // Setup bit 0: the run exists already; the samples of iterations 0 and 1 without the request.
    write(out + "/memory_node/known_run_2_iterations", first.mem.input(1, {1, 2, 3}));
    write(out + "/memory_node/one_summary", first.mem.input(1, {1}, 1, fix));
    write(out + "/memory_node/one_chunk", first.mem.input(1, {2}, 1, fix));
    write(out + "/memory_node/one_tracking", first.mem.input(1, {3}, 1, fix));
    write(out + "/memory_node/resume", second.mem.input());
    write(out + "/controller_node/new_run_2_iterations", first.ctrl.input());
    write(out + "/controller_node/new_run_first_ticks", first.ctrl.input(0, {}, 12, fix));
    write(out + "/controller_node/resume_restore", second.ctrl.input());
    write(out + "/plant_node/trials_2_iterations", first.plant.input());
    write(out + "/plant_node/first_ticks", first.plant.input(0, {}, 12, fix));
    store.checkpoint();
  }
  write(out + "/store/fuzz_run.db", read(db));
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  rmdir(tmpl);
  return 0;
}

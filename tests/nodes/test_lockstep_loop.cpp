// PlantNode and ControllerNode connected through an in-memory bus (every published sample is
// delivered to the other node, in order) with a minimal fake learning memory: the per-iteration
// figures equal fjm::Simulator's bit for bit (compared as figures_to_json lines), for the short
// M1 scenario, for a run with M1 aborts, and for a run resumed from the memory. No DDS, no process.
#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <map>

#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/protocol.hpp"
#include "fjm/report.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/simulator.hpp"

namespace fjm::nodes {
namespace {

using namespace std::chrono_literals;
using testing::ManualClock;

// Samples in flight, delivered in publication order.
using Bus = std::deque<std::function<void()>>;

template <class T>
class BusOutbox : public Outbox<T> {
 public:
  BusOutbox(Bus& bus, std::function<void(const T&)> deliver) : bus_(bus), deliver_(std::move(deliver)) {}
  bool publish(const T& s) override {
    ++published_;
    if (deliver_) bus_.push_back([this, s] { deliver_(s); });
    return true;
  }
  int matched() const override { return 1; }
  long published_ = 0;

 private:
  Bus& bus_;
  std::function<void(const T&)> deliver_;
};

class AlwaysMatched : public Link {
 public:
  int matched() const override { return 1; }
};

// The learning memory, reduced to the protocol: a new run or a resume from what it holds, and a
// commit with the checksum of what it assembled.
struct FakeMemory {
  std::map<int, LearningTrajectory> stored;  // committed iterations of run "r"
  std::map<int, protocol::ChunkAssembler> open;
  std::function<void(const ResumeReply&)> reply;
  std::function<void(const LearningChunk&)> restore;
  std::function<void(const LearningCommitted&)> committed;
  int n = 0;
  int summaries = 0;

  void on_request(const ResumeRequest& q) {
    ResumeReply r;
    r.run_id(q.run_id());
    r.request_id(q.request_id());
    r.n_ticks(n);
    if (stored.empty()) {
      r.status(RESUME_NEW_RUN);
      r.last_iteration(-1);
      r.next_iteration(0);
      reply(r);
      return;
    }
    const auto& [last, lt] = *stored.rbegin();
    r.status(RESUME_RESUME);
    r.last_iteration(last);
    r.next_iteration(last + 1);
    reply(r);
    for (const auto& c : protocol::to_chunks("r", lt)) restore(c);
  }
  void on_summary(const IterationSummary&) { ++summaries; }
  void on_chunk(const LearningChunk& c) {
    auto it = open.try_emplace(c.iteration(), "r", c.iteration(), n).first;
    ASSERT_EQ(it->second.add(c), protocol::ChunkAssembler::Added::Ok);
    if (!it->second.complete()) return;
    LearningCommitted m;
    m.run_id("r");
    m.iteration(c.iteration());
    m.samples(int(it->second.trajectory().samples()));
    m.checksum(fjm::checksum(it->second.trajectory()));
    m.ok(true);
    stored[c.iteration()] = it->second.take();
    open.erase(it);
    committed(m);
  }
};

struct Loop {
  explicit Loop(const Scenario& s, int iterations = 0)
      : sc(s),
        state(bus, [this](const PlantState& x) { ctrl->on_state(x, clock.now); }),
        trial(bus, [this](const TrialCommand& c) { plant.on_trial(c, clock.now); }),
        command(bus, [this](const ControlCommand& c) { plant.on_command(c, clock.now); }),
        tracking(bus, {}),
        summary(bus, [this](const IterationSummary& x) { memory->on_summary(x); }),
        chunks(bus, [this](const LearningChunk& c) { memory->on_chunk(c); }),
        request(bus, [this](const ResumeRequest& q) { memory->on_request(q); }),
        plant(sc, plant_config(), state) {
    ControllerConfig c;
    c.run_id = "r";
    c.seed = 1;
    c.iterations = iterations;
    ctrl = std::make_unique<ControllerNode>(
        sc, c, ControllerPorts{trial, command, tracking, summary, chunks, request, link, link, link, link});
  }
  static PlantConfig plant_config() {
    PlantConfig c;
    c.run_id = "r";
    return c;
  }
  void connect(FakeMemory& m) {
    memory = &m;
    m.n = sc.timing.ticks();
    m.reply = [this](const ResumeReply& r) { bus.push_back([this, r] { ctrl->on_reply(r, clock.now); }); };
    m.restore = [this](const LearningChunk& c) { bus.push_back([this, c] { ctrl->on_restore(c, clock.now); }); };
    m.committed = [this](const LearningCommitted& c) {
      bus.push_back([this, c] { ctrl->on_committed(c, clock.now); });
    };
  }
  // Runs the controller to its end; returns the JSON lines of its figures.
  std::vector<std::string> run() {
    std::vector<std::string> lines;
    ctrl->start(clock.now);
    for (int rounds = 0; !ctrl->finished(); ++rounds) {
      EXPECT_LT(rounds, 1000) << "the loop does not end";
      if (rounds >= 1000) break;
      while (!bus.empty()) {
        auto f = std::move(bus.front());
        bus.pop_front();
        f();
      }
      for (const auto& f : ctrl->take_results()) lines.push_back(figures_to_json(f));
      if (ctrl->finished()) break;
      ctrl->on_timer(clock.advance(1ms));
      plant.on_timer(clock.now);
    }
    while (!bus.empty()) {  // the STOP
      auto f = std::move(bus.front());
      bus.pop_front();
      f();
    }
    return lines;
  }

  Scenario sc;
  ManualClock clock;
  Bus bus;
  AlwaysMatched link;
  FakeMemory* memory = nullptr;
  BusOutbox<PlantState> state;
  BusOutbox<TrialCommand> trial;
  BusOutbox<ControlCommand> command;
  BusOutbox<TrackingError> tracking;
  BusOutbox<IterationSummary> summary;
  BusOutbox<LearningChunk> chunks;
  BusOutbox<ResumeRequest> request;
  PlantNode plant;
  std::unique_ptr<ControllerNode> ctrl;
};

std::vector<std::string> simulate(const Scenario& sc) {
  Simulator sim(sc);
  std::vector<std::string> lines;
  for (int k = 0; k < sc.timing.iterations; ++k) lines.push_back(figures_to_json(sim.run_iteration(k)));
  return lines;
}

Scenario short_m1() { return load_scenario_file(std::string(FJM_SCENARIO_DIR) + "/short_m1_T1.yaml"); }

TEST(LockstepLoop, ShortM1EqualsTheSimulatorBitForBit) {
  const Scenario sc = short_m1();
  FakeMemory memory;
  Loop loop(sc);
  loop.connect(memory);
  const auto lines = loop.run();
  EXPECT_EQ(loop.ctrl->exit_code(), 0) << loop.ctrl->message();
  const auto want = simulate(sc);
  ASSERT_EQ(want.size(), 3u);
  EXPECT_EQ(lines, want);
  // One command per tick but the last, one state per tick, nothing ignored or restarted.
  const long n = sc.timing.ticks();
  EXPECT_EQ(loop.command.published_, 3 * n);
  EXPECT_EQ(loop.state.published_, 3 * (n + 1));
  EXPECT_EQ(loop.ctrl->state_filter().total(), 0);
  EXPECT_EQ(loop.plant.filter().total(), 0);
  EXPECT_EQ(loop.ctrl->restarts(), 0);
  EXPECT_EQ(loop.plant.trials_done(), 3);
  EXPECT_EQ(memory.stored.size(), 3u);
  EXPECT_EQ(memory.summaries, 3);
  EXPECT_FALSE(loop.plant.active());
}

TEST(LockstepLoop, M1AbortsEqualTheSimulatorBitForBit) {
  Scenario sc = short_m1();
  sc.controller.kc = 0.0005;  // the band is left in every iteration (around tick 4500)
  const auto want = simulate(sc);
  ASSERT_EQ(want.size(), 3u);
  for (const auto& l : want) ASSERT_NE(l.find("abort_tick"), std::string::npos) << l;
  FakeMemory memory;
  Loop loop(sc);
  loop.connect(memory);
  EXPECT_EQ(loop.run(), want);
  EXPECT_EQ(loop.ctrl->exit_code(), 0);
  EXPECT_EQ(loop.plant.trials_done(), 0);  // every trial ended by the controller's ABORT
  EXPECT_EQ(loop.plant.filter().total(), 0);
}

TEST(LockstepLoop, ResumedRunEqualsTheSimulatorBitForBit) {
  const Scenario sc = short_m1();
  FakeMemory memory;
  std::vector<std::string> lines;
  {
    Loop first(sc, 2);  // iterations 0 and 1, then the process ends
    first.connect(memory);
    lines = first.run();
    ASSERT_EQ(lines.size(), 2u);
  }
  Loop second(sc);  // a new controller and plant: resumes at iteration 2 from the memory
  second.connect(memory);
  const auto rest = second.run();
  EXPECT_EQ(second.ctrl->first(), 2);
  lines.insert(lines.end(), rest.begin(), rest.end());
  EXPECT_EQ(lines, simulate(sc));
}

}  // namespace
}  // namespace fjm::nodes

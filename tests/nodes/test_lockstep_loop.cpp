// PlantNode and ControllerNode connected through an in-memory bus (every published sample is
// delivered to the other node, in order) with a minimal fake learning memory: the per-iteration
// figures equal fjm::Simulator's bit for bit (compared as figures_to_json lines), for the short
// M1 scenario, for a run with M1 aborts, and for a run resumed from the memory, also with
// plant.measurement (the plant node measures, the controller never uses the true state but for
// the true-state figures). No DDS, no process.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <functional>
#include <map>
#include <string>

#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/protocol/protocol.hpp"
#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/sensor.hpp"
#include "fjm/core/simulator.hpp"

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
        state(bus,
              [this](const PlantState& x) {
                if (!tamper) return ctrl->on_state(x, clock.now);
                PlantState y = x;
                tamper(y);
                ctrl->on_state(y, clock.now);
              }),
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
  std::function<void(PlantState&)> tamper;  // applied to every state before the controller gets it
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

// --- plant.measurement: the plant node measures, the controller steps on what it gets.

Scenario short_m1_sensors(VelocitySource v) {
  Scenario sc = short_m1();
  Measurement m;
  m.angle_resolution = 2.0 * M_PI / 1048576.0;  // 20-bit angles
  m.noise_std = {0.0, 1e-4, 0.0, 1e-4};
  m.seed = 11;
  m.velocity = v;
  sc.plant.measurement = m;
  return sc;
}

TEST(LockstepLoop, MeasurementEqualsTheSimulatorBitForBit) {
  for (const VelocitySource v : {VelocitySource::Measured, VelocitySource::Difference}) {
    const Scenario sc = short_m1_sensors(v);
    const auto want = simulate(sc);
    ASSERT_EQ(want.size(), 3u);
    for (const auto& l : want) ASSERT_NE(l.find("\"J_true\""), std::string::npos) << l;
    EXPECT_NE(want, simulate(short_m1()));
    FakeMemory memory;
    Loop loop(sc);
    loop.connect(memory);
    EXPECT_EQ(loop.run(), want);
    EXPECT_EQ(loop.ctrl->exit_code(), 0) << loop.ctrl->message();
    EXPECT_EQ(loop.ctrl->state_filter().total(), 0);
  }
}

TEST(LockstepLoop, MeasurementResumedRunEqualsTheSimulatorBitForBit) {
  const Scenario sc = short_m1_sensors(VelocitySource::Difference);
  FakeMemory memory;
  std::vector<std::string> lines;
  {
    Loop first(sc, 1);
    first.connect(memory);
    lines = first.run();
    ASSERT_EQ(lines.size(), 1u);
  }
  Loop second(sc);
  second.connect(memory);
  const auto rest = second.run();
  EXPECT_EQ(second.ctrl->first(), 1);
  lines.insert(lines.end(), rest.begin(), rest.end());
  EXPECT_EQ(lines, simulate(sc));
}

// The controller never uses the true state for the control: with x_true replaced on the wire the
// commands, the learning and every golden figure are the same; only the true-state figures move.
TEST(LockstepLoop, MeasurementControllerIgnoresTheTrueStateButForItsFigures) {
  const Scenario sc = short_m1_sensors(VelocitySource::Measured);
  FakeMemory m1, m2;
  Loop honest(sc, 1), tampered(sc, 1);
  honest.connect(m1);
  tampered.connect(m2);
  tampered.tamper = [](PlantState& s) { s.x_true({s.x()[0] + 0.5, 0.0, 0.0, 0.0}); };
  const auto a = honest.run();
  const auto b = tampered.run();
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(honest.command.published_, tampered.command.published_);
  ASSERT_EQ(m1.stored.size(), 1u);
  ASSERT_EQ(m2.stored.size(), 1u);
  EXPECT_EQ(fjm::checksum(m1.stored.at(0)), fjm::checksum(m2.stored.at(0)));
  // Same golden prefix (up to J_true), different J_true (0.5 off: the band is 0.07).
  const auto cut = [](const std::string& l) { return l.substr(0, l.find(", \"J_true\"")); };
  EXPECT_EQ(cut(a[0]), cut(b[0]));
  EXPECT_NE(a[0], b[0]);
  const double jt = std::stod(b[0].substr(b[0].find("\"J_true\": ") + 10));
  EXPECT_GT(jt, 0.43) << b[0];
  EXPECT_LT(jt, 0.57) << b[0];
}

TEST(PlantNodeMeasurement, PublishesTheMeasuredStateAndTheTrueOne) {
  const Scenario sc = short_m1_sensors(VelocitySource::Difference);
  FakeMemory memory;
  Loop loop(sc, 1);
  loop.connect(memory);
  std::vector<PlantState> seen;
  loop.tamper = [&](PlantState& s) { seen.push_back(s); };
  loop.run();
  ASSERT_EQ(seen.size(), std::size_t(sc.timing.ticks()) + 1);
  // The same sensor on the same true states: x is the measurement of x_true, bit for bit.
  Sensor sensor(sc.plant.measurement, sc.timing.dt);
  int differs = 0;
  for (const PlantState& s : seen) {
    const State truth{s.x_true()[0], s.x_true()[1], s.x_true()[2], s.x_true()[3]};
    const State y = sensor.measure(s.iteration(), s.tick(), truth);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(s.x()[j], y[j]) << "tick " << s.tick() << " component " << j;
    differs += s.x()[0] != s.x_true()[0];
  }
  EXPECT_GT(differs, sc.timing.ticks() / 2);
  // Without measurement x_true is x.
  Loop plain(short_m1(), 1);
  FakeMemory m2;
  plain.connect(m2);
  int checked = 0;
  plain.tamper = [&](PlantState& s) {
    ++checked;
    for (int j = 0; j < 4; ++j) EXPECT_EQ(s.x()[j], s.x_true()[j]);
  };
  plain.run();
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace fjm::nodes

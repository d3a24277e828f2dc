// The whole cell without DDS: PlantNode, ControllerNode and the real MemoryNode (on a SQLite file
// in a temporary directory) connected through an in-memory bus that delivers every published
// sample, in order, to every node that reads its topic. The per-iteration figures equal
// fjm::Simulator's bit for bit, the store holds what the distributed services would store, and a
// run interrupted after two iterations (controller and memory both restarted, the memory from the
// file) resumes to the same history as a run never interrupted.
#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <memory>

#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/memory_node.hpp"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"
#include "fjm/store/store.hpp"
#include "temp_dir.hpp"

namespace fjm::nodes {
namespace {

using namespace std::chrono_literals;

using Bus = std::deque<std::function<void()>>;

// An outgoing topic: each sample is delivered later, in publication order, to every reader.
template <class T>
class Topic : public Outbox<T> {
 public:
  explicit Topic(Bus& bus) : bus_(bus) {}
  bool publish(const T& s) override {
    ++published_;
    for (auto* r : readers_) bus_.push_back([r, s] { (*r)(s); });
    return true;
  }
  int matched() const override { return 1; }
  void subscribe(std::function<void(const T&)>* reader) { readers_.push_back(reader); }
  long published_ = 0;

 private:
  Bus& bus_;
  std::vector<std::function<void(const T&)>*> readers_;
};

class Matched : public Link {
 public:
  int matched() const override { return 1; }
};

const char* kRun = "cell";

struct Cell {
  Cell(const Scenario& s, const std::string& db)
      : sc(s), path_of_store(db), plant(sc, plant_config(), state) {
    state.subscribe(&to_controller_state);
    trial.subscribe(&to_plant_trial);
    command.subscribe(&to_plant_command);
    tracking.subscribe(&to_memory_tracking);
    summary.subscribe(&to_memory_summary);
    chunks.subscribe(&to_memory_chunk);
    request.subscribe(&to_memory_request);
    reply.subscribe(&to_controller_reply);
    restore.subscribe(&to_controller_restore);
    committed.subscribe(&to_controller_committed);
    new_memory();
  }
  static PlantConfig plant_config() {
    PlantConfig c;
    c.run_id = kRun;
    return c;
  }
  // A (re)started memory on the same file.
  void new_memory() {
    memory.reset();
    store.reset();
    store = std::make_unique<LearningStore>(path_of_store);
    memory = std::make_unique<MemoryNode>(*store, reply, restore, committed);
  }
  // A (re)started controller that runs until iteration `iterations` (0: the scenario's).
  void new_controller(int iterations) {
    ControllerConfig c;
    c.run_id = kRun;
    c.seed = 7;
    c.iterations = iterations;
    ctrl = std::make_unique<ControllerNode>(
        sc, c, ControllerPorts{trial, command, tracking, summary, chunks, request, link, link, link, link});
  }
  void drain() {
    while (!bus.empty()) {
      auto f = std::move(bus.front());
      bus.pop_front();
      f();
    }
  }
  // Runs the controller to its end; returns the JSON lines of its figures.
  std::vector<std::string> run() {
    std::vector<std::string> lines;
    ctrl->start(clock.now);
    for (int rounds = 0; rounds < 2000 && !ctrl->finished(); ++rounds) {
      drain();
      for (const auto& f : ctrl->take_results()) lines.push_back(figures_to_json(f));
      if (ctrl->finished()) break;
      clock.advance(1ms);
      ctrl->on_timer(clock.now);
      plant.on_timer(clock.now);
      memory->on_timer(clock.now);
    }
    EXPECT_TRUE(ctrl->finished()) << "the cell did not finish";
    drain();
    for (const auto& f : ctrl->take_results()) lines.push_back(figures_to_json(f));
    return lines;
  }

  Scenario sc;
  std::string path_of_store;
  testing::ManualClock clock;
  Bus bus;
  Matched link;
  Topic<PlantState> state{bus};
  Topic<TrialCommand> trial{bus};
  Topic<ControlCommand> command{bus};
  Topic<TrackingError> tracking{bus};
  Topic<IterationSummary> summary{bus};
  Topic<LearningChunk> chunks{bus};
  Topic<ResumeRequest> request{bus};
  Topic<ResumeReply> reply{bus};
  Topic<LearningChunk> restore{bus};
  Topic<LearningCommitted> committed{bus};
  std::unique_ptr<LearningStore> store;
  std::unique_ptr<MemoryNode> memory;
  PlantNode plant;
  std::unique_ptr<ControllerNode> ctrl;

  std::function<void(const PlantState&)> to_controller_state{
      [this](const PlantState& x) { ctrl->on_state(x, clock.now); }};
  std::function<void(const TrialCommand&)> to_plant_trial{
      [this](const TrialCommand& c) { plant.on_trial(c, clock.now); }};
  std::function<void(const ControlCommand&)> to_plant_command{
      [this](const ControlCommand& c) { plant.on_command(c, clock.now); }};
  std::function<void(const TrackingError&)> to_memory_tracking{
      [this](const TrackingError& e) { memory->handle(e, clock.now); }};
  std::function<void(const IterationSummary&)> to_memory_summary{
      [this](const IterationSummary& s) { memory->handle(s, clock.now); }};
  std::function<void(const LearningChunk&)> to_memory_chunk{
      [this](const LearningChunk& c) { memory->handle(c, clock.now); }};
  std::function<void(const ResumeRequest&)> to_memory_request{
      [this](const ResumeRequest& q) { memory->handle(q, clock.now); }};
  std::function<void(const ResumeReply&)> to_controller_reply{
      [this](const ResumeReply& r) { ctrl->on_reply(r, clock.now); }};
  std::function<void(const LearningChunk&)> to_controller_restore{
      [this](const LearningChunk& c) { ctrl->on_restore(c, clock.now); }};
  std::function<void(const LearningCommitted&)> to_controller_committed{
      [this](const LearningCommitted& c) { ctrl->on_committed(c, clock.now); }};
};

struct Simulated {
  std::vector<std::string> json;
  std::vector<std::uint64_t> checksums;
};

Simulated simulate(const Scenario& sc) {
  Simulator sim(sc);
  Simulated out;
  for (int k = 0; k < sc.timing.iterations; ++k) {
    out.json.push_back(figures_to_json(sim.run_iteration(k)));
    out.checksums.push_back(fjm::checksum(sim.last_learning()));
  }
  return out;
}

Scenario short_m1(int iterations) {
  Scenario sc = load_scenario_file(std::string(FJM_SCENARIO_DIR) + "/short_m1_T1.yaml");
  sc.timing.iterations = iterations;
  return sc;
}

// What the store holds of the run, as JSON lines and learning checksums.
Simulated stored(LearningStore& st, const Scenario& sc) {
  Simulated out;
  for (const auto& row : st.iterations(kRun)) {
    out.json.push_back(figures_to_json(row.figures));
    out.checksums.push_back(
        fjm::checksum(st.load_learning(kRun, row.figures.iteration, sc.timing.dt)));
  }
  return out;
}

TEST(NodeCell, ThreeNodesEqualTheSimulatorAndStoreEveryIteration) {
  fjm::testing::TempDir dir("fjm_cell");
  const Scenario sc = short_m1(3);
  Cell cell(sc, dir.file("h.db"));
  cell.new_controller(0);
  const auto lines = cell.run();
  EXPECT_EQ(cell.ctrl->exit_code(), 0) << cell.ctrl->message();
  const Simulated want = simulate(sc);
  EXPECT_EQ(lines, want.json);
  const Simulated got = stored(*cell.store, sc);
  EXPECT_EQ(got.json, want.json);
  EXPECT_EQ(got.checksums, want.checksums);
  EXPECT_EQ(cell.memory->totals().commits, 3);
  EXPECT_EQ(cell.memory->filter().total(), 0) << cell.memory->filter().summary();
  // The trace: every 10th tick and the last (n = 5000: ticks 0, 10, ..., 5000).
  const int n = sc.timing.ticks();
  for (int k = 0; k < 3; ++k) {
    const auto rows = cell.store->load_traces(kRun, k);
    ASSERT_EQ(rows.size(), std::size_t(n / 10 + 1)) << "iteration " << k;
    EXPECT_EQ(rows.front().tick, 0);
    EXPECT_EQ(rows.back().tick, n);
  }
  EXPECT_EQ(cell.store->integrity_check(), "ok");
}

TEST(NodeCell, RunStoppedAfterTwoIterationsResumesFromTheFileToTheSameHistory) {
  fjm::testing::TempDir dir("fjm_cell");
  const Scenario sc = short_m1(4);
  Cell cell(sc, dir.file("h.db"));
  cell.new_controller(2);
  auto first = cell.run();
  ASSERT_EQ(cell.ctrl->exit_code(), 0) << cell.ctrl->message();
  ASSERT_EQ(first.size(), 2u);
  // Both restart: the memory from the file, the controller as a new process would.
  cell.new_memory();
  cell.new_controller(0);
  const auto second = cell.run();
  EXPECT_EQ(cell.ctrl->exit_code(), 0) << cell.ctrl->message();
  EXPECT_EQ(cell.ctrl->first(), 2);  // resumed after iteration 1
  first.insert(first.end(), second.begin(), second.end());
  const Simulated want = simulate(sc);
  EXPECT_EQ(first, want.json);
  const Simulated got = stored(*cell.store, sc);
  EXPECT_EQ(got.json, want.json);
  EXPECT_EQ(got.checksums, want.checksums);
}

// controller.on_abort: last_completed (deploy/docs/learning.md), with every
// lasting-learning option on: the run is stopped after an aborted iteration and both nodes
// restart; the memory hands back the last completed iteration's trajectory (or nothing, when
// none completed), so the resumed history equals fjm::Simulator's, which never restarted.
struct OnAbortCase {
  std::uint64_t seed;
  int iterations, stop_after;
  const char* what;
};

class NodeCellOnAbort : public ::testing::TestWithParam<OnAbortCase> {};

TEST_P(NodeCellOnAbort, ResumeAfterAnAbortedIterationLearnsFromTheLastCompletedOne) {
  const OnAbortCase c = GetParam();
  fjm::testing::TempDir dir("fjm_cell");
  Scenario sc = load_scenario_file(std::string(FJM_SCENARIO_DIR) +
                                   "/../../tests/services/short_m1_options.yaml");
  ASSERT_EQ(sc.controller.on_abort, OnAbort::LastCompleted);
  sc.plant.initial_drift->seed = c.seed;
  sc.timing.iterations = c.iterations;
  const Simulated want = simulate(sc);
  // The case must have the aborts it is about: iteration stop_after - 1 aborted.
  ASSERT_NE(want.json[std::size_t(c.stop_after - 1)].find("abort_tick"), std::string::npos)
      << want.json[std::size_t(c.stop_after - 1)];
  Cell cell(sc, dir.file("h.db"));
  cell.new_controller(c.stop_after);
  auto first = cell.run();
  ASSERT_EQ(cell.ctrl->exit_code(), 0) << cell.ctrl->message();
  ASSERT_EQ(first.size(), std::size_t(c.stop_after));
  cell.new_memory();
  cell.new_controller(0);
  const auto second = cell.run();
  EXPECT_EQ(cell.ctrl->exit_code(), 0) << cell.ctrl->message();
  EXPECT_EQ(cell.ctrl->first(), c.stop_after);
  first.insert(first.end(), second.begin(), second.end());
  EXPECT_EQ(first, want.json) << c.what;
  const Simulated got = stored(*cell.store, sc);
  EXPECT_EQ(got.json, want.json);
  EXPECT_EQ(got.checksums, want.checksums);
  // And with the contract's hold the same history would differ after the first abort.
  Scenario hold = sc;
  hold.controller.on_abort = OnAbort::Hold;
  EXPECT_NE(simulate(hold).json, want.json);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, NodeCellOnAbort,
    ::testing::Values(
        // k = 0 aborts: the resumed iteration 1 learns from zero (restore of iteration -1).
        OnAbortCase{2, 3, 1, "none completed"},
        // k = 0 completes, 1 and 2 abort: the resumed iteration 3 learns from iteration 0.
        OnAbortCase{6, 4, 3, "last completed is 0"}));

}  // namespace
}  // namespace fjm::nodes

// PlantNode: the service logic of fjm-plant (the simulated flexible-joint manipulator of the
// lockstep protocol) as a plain class fed by events: no DDS, no thread, no sleeping, no waiting.
//
// Lockstep (default): START of iteration k (n_ticks and dt as in this plant's scenario, else
// ignored with an error) resets to initial_state_for_iteration(k) (with the seeded drift) and
// publishes state(0); every ControlCommand of the current tick (same run, finite, the active
// iteration and attempt, the expected tick) advances one RK4 tick and publishes state(i+1), up to
// state(n) (with plant.measurement the published x is the sensor's measurement of the true state,
// x_true the true state: fjm/core/sensor.hpp). ABORT / STOP end the trial. on_timer aborts the trial when no command came within
// command_timeout after the last published state (first_command_timeout after state(0));
// on_controller_lost (the controller's command
// writer lost liveliness) aborts it too. The plant then waits for a new START.
// Realtime: on_period (one per dt of the owner's wall-clock timer) advances the plant with the
// latest command held (zero-order hold), counts the periods whose command was late, and aborts
// when no command came within command_timeout. It also measures the command latency (the time
// from the start of period i, when state(i) is stamped and written, to the arrival of command(i))
// into a fixed histogram: the realtime path neither allocates, logs nor waits per tick (it logs
// when a trial ends, after its last state).
#pragma once

#include <chrono>
#include <array>
#include <cstdint>
#include <set>
#include <string>

#include "fjm.h"
#include "fjm/nodes/late_bursts.hpp"
#include "fjm/nodes/latency_histogram.hpp"
#include "fjm/nodes/port.hpp"
#include "fjm/nodes/sample_filter.hpp"
#include "fjm/nodes/sole_writer.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/core/scenario.hpp"
#include "fjm/core/sensor.hpp"

namespace fjm::nodes {

struct PlantConfig {
  std::string run_id = "default";
  std::chrono::milliseconds command_timeout{500};
  // Lockstep: how long the command of tick 0 may take after state(0), instead of
  // command_timeout (as the controller's --plant-timeout): a just-started controller's first
  // command may arrive only by a reliable repair.
  std::chrono::milliseconds first_command_timeout{2000};
  // The lease of the controller's command writer (services/plant/main.cpp asks for 1 s).
  // on_controller_lost aborts the active trial only when the trial heard nothing from its
  // controller (its START or a command) for a lease (lockstep tick 0: for first_command_timeout
  // if longer); otherwise the lost writer is another controller's and the trial goes on
  // (on_timer still aborts a silent one).
  std::chrono::milliseconds liveliness_lease{1000};
  bool realtime = false;
};

class PlantNode {
 public:
  PlantNode(const Scenario& sc, PlantConfig cfg, Outbox<PlantState>& state);

  // Events; `now` is the current time of the owner's clock.
  void start(TimePoint now);  // logs "plant ready"
  void on_trial(const TrialCommand& c, TimePoint now);
  void on_command(const ControlCommand& c, TimePoint now);
  void on_controller_lost(TimePoint now);
  void on_timer(TimePoint now);
  // Realtime: one period of the wall-clock timer. Returns false when no trial is active (the
  // owner then restarts its period grid from now, as the plant waits for a START). due: the
  // period's time on the owner's grid (<= now): a command that arrived after it is late even when
  // the period itself ran later (a delayed period thread never hides a late command).
  bool on_period(TimePoint now) { return on_period(now, now); }
  bool on_period(TimePoint now, TimePoint due);
  void stop();  // logs the counters
  // The plant never defers work to on_timer (for the owner's timer loop).
  bool has_pending_work() const { return false; }

  bool active() const { return active_; }
  // When the current (or last) trial started: state(0) was written then, and realtime period i
  // is due at trial_start() + (i + 1) dt (the plant's loop anchors its grid there).
  TimePoint trial_start() const { return t_start_; }
  int iteration() const { return k_; }
  std::uint32_t attempt() const { return attempt_; }
  int tick() const { return tick_; }
  const State& state() const { return plant_.state(); }  // the true state
  const SampleFilter& filter() const { return filter_; }
  // The controller participant of the trial (the sender of its START): commands, ABORT and STOP
  // of another participant are refused (fjm/nodes/sole_writer.hpp).
  const SoleWriter& controller_writers() const { return controller_; }
  long timeouts() const { return timeouts_; }
  long liveliness_aborts() const { return liveliness_aborts_; }
  long late() const { return late_; }
  // Realtime: the periods of this trial that ran more than half a period after they were due.
  long late_starts() const { return late_starts_; }
  // Realtime: this trial's late commands as bursts of consecutive ticks (logged with the summary).
  const LateBursts& late_bursts() const { return late_bursts_; }
  // Realtime: the command latency of the current (or last) iteration, and of all finished ones.
  const LatencyHistogram& latency() const { return latency_; }
  const LatencyHistogram& latency_total() const { return latency_total_; }
  long trials_done() const { return done_; }
  // The other run ids whose START this plant ignored (each logged once, at warn, naming it and
  // this plant's run id): a plant started with another --run-id than its controller's says so at
  // once. At most kMaxForeignRuns are named; further ones are only counted by the filter.
  static constexpr std::size_t kMaxForeignRuns = 16;
  const std::set<std::string>& foreign_starts() const { return foreign_starts_; }
  // "ignored samples: ...; N trials aborted by timeout, M by lost liveliness"
  std::string counters() const;

 private:
  void publish(double applied, TimePoint now);
  void finish(TimePoint now);
  void realtime_summary();
  void foreign_start(const TrialCommand& c);

  Scenario sc_;
  PlantConfig cfg_;
  Outbox<PlantState>& out_;
  int n_;
  double dt_;
  PlantSimulator plant_;
  Sensor sensor_;  // plant.measurement: the published x is measured, x_true the true state
  SampleFilter filter_;
  SoleWriter controller_{"controller"};
  bool active_ = false;
  int k_ = -1;
  std::uint32_t attempt_ = 0;
  int tick_ = 0;
  long late_ = 0, late_starts_ = 0;
  LateBursts late_bursts_;
  double held_u_ = 0;
  int cmd_tick_ = -1;
  static constexpr int kPeriodRing = 64;  // the start times of the last periods, by tick
  std::array<TimePoint, kPeriodRing> period_at_{};
  LatencyHistogram latency_, latency_total_;
  TimePoint t_start_{}, last_publish_{}, last_cmd_time_{};
  long timeouts_ = 0, liveliness_aborts_ = 0, done_ = 0;
  std::set<std::string> foreign_starts_;
  bool foreign_overflow_ = false;
};

// The summary's tail for b: "; late in B bursts (longest L periods): ticks 812-815, 2561, ...",
// "" when no command was late.
std::string late_bursts_text(const LateBursts& b);

}  // namespace fjm::nodes

// In-process simulation: the same Controller, PlantSimulator and Sensor objects the services use,
// driven in the same order (true state -> sensor -> controller step -> plant step). With
// plant.measurement the controller steps on the measured state and sees the true one only
// through Controller::observe_truth (the true-state figures).
#pragma once

#include <functional>
#include <optional>

#include "fjm/core/controller.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/core/sensor.hpp"

namespace fjm {

class Simulator {
 public:
  using TickCallback = std::function<void(const TrackingSample&)>;

  explicit Simulator(const Scenario& s);

  // Runs iteration k from the learning of the previous iteration run (or of set_previous()).
  // controller.on_abort: last_completed: an aborted iteration does not become the previous one
  // (the next iteration learns from the last completed one, or from zero if none).
  IterationFigures run_iteration(int k, const TickCallback& on_tick = {});
  // Resume: the stored learning of iteration k-1 becomes theta_prev/delta_prev (on_abort:
  // last_completed: that of the last completed iteration; none: from zero).
  void set_previous(LearningTrajectory prev) { prev_ = std::move(prev); }
  // Resume with controller.learning_mode learn_until: a stored iteration's J and abort, in
  // order from the first (Controller::replay).
  void replay(int k, double J, bool aborted) { ctrl_.replay(k, J, aborted); }
  // The controller (its learning schedule: controller().schedule(), controller().learns()).
  const Controller& controller() const { return ctrl_; }
  // What the next iteration learns from (nullopt: zero).
  const std::optional<LearningTrajectory>& previous() const { return prev_; }
  // The learning samples of the iteration run last (what is committed for it): previous(),
  // unless on_abort: last_completed kept an aborted iteration out of it.
  const LearningTrajectory& last_learning() const {
    return last_in_prev_ ? *prev_ : ctrl_.learning();
  }
  const Scenario& scenario() const { return sc_; }
  // The plant's true state; inside on_tick: that of the tick the sample belongs to (with
  // plant.measurement the sample's x1 is the measured one).
  const State& true_state() const { return plant_.state(); }

 private:
  Scenario sc_;
  Controller ctrl_;
  PlantSimulator plant_;
  Sensor sensor_;
  std::optional<LearningTrajectory> prev_;
  bool last_in_prev_ = true;
};

}  // namespace fjm

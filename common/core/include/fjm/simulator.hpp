// In-process simulation: the same Controller, PlantSimulator and Sensor objects the services use,
// driven in the same order (true state -> sensor -> controller step -> plant step). With
// plant.measurement the controller steps on the measured state and sees the true one only
// through Controller::observe_truth (the true-state figures).
#pragma once

#include <functional>
#include <optional>

#include "fjm/controller.hpp"
#include "fjm/plant.hpp"
#include "fjm/sensor.hpp"

namespace fjm {

class Simulator {
 public:
  using TickCallback = std::function<void(const TrackingSample&)>;

  explicit Simulator(const Scenario& s);

  // Runs iteration k from the learning of the previous iteration run (or of set_previous()).
  IterationFigures run_iteration(int k, const TickCallback& on_tick = {});
  // Resume: the stored learning of iteration k-1 becomes theta_prev/delta_prev.
  void set_previous(LearningTrajectory prev) { prev_ = std::move(prev); }
  const std::optional<LearningTrajectory>& previous() const { return prev_; }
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
};

}  // namespace fjm

// In-process simulation: the same Controller and PlantSimulator objects the services use,
// driven in the same order (state -> controller step -> plant step).
#pragma once

#include <functional>
#include <optional>

#include "fjm/controller.hpp"
#include "fjm/plant.hpp"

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

 private:
  Scenario sc_;
  Controller ctrl_;
  PlantSimulator plant_;
  std::optional<LearningTrajectory> prev_;
};

}  // namespace fjm

// fjm::RunRecorder: an in-process run (fjm::Simulator, fjm-sim --db) recorded in a learning history
// with the rows fjm-memory stores for the same run of fjm-controller: the run is created (or
// resumed, or archived and created afresh) by the memory's rules, then per iteration the figures,
// the n + 1 learning samples and the decimated trace are committed (one transaction each).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "fjm/core/scenario.hpp"
#include "fjm/core/simulator.hpp"
#include "fjm/store/store.hpp"

namespace fjm {

// The run cannot be recorded under this id (another scenario, an archived run): the message of
// fjm-memory's refusal.
class RunRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The iteration whose stored learning iteration last + 1 learns from: `last` (on_abort: hold, the
// contract), or (last_completed) the last committed iteration up to `last` that did not abort;
// -1: none (learn from zero); with controller.model_adaptation always `last` (what is committed
// for an aborted iteration is then what the next one learns from: carry_model_after_abort).
// fjm-memory's resume and fjm-sim --db's resume both use it.
int restore_source(LearningStore& store, const std::string& run_id, int last,
                   const ControllerParams& c);

class RunRecorder {
 public:
  // Looks up run_id: unknown (or new_run: the old history archived first) -> created with the
  // canonical scenario text, its hash, n, dt, iterations planned and created_by; known with the
  // same scenario hash -> resumed after its last committed iteration. Throws RunRefused.
  RunRecorder(LearningStore& store, const Scenario& sc, const std::string& run_id, bool new_run,
              const std::string& created_by);

  // Set when the constructor archived the previous history (its new id).
  const std::string& archived_as() const { return archived_as_; }
  // The first iteration to run (last committed + 1); on a resume the stored learning of the last
  // committed iteration (restore_source) becomes sim's theta_prev/delta_prev.
  int resume_into(Simulator& sim);
  // Commits iteration f.iteration with its learning trajectory and trace rows.
  void commit(const IterationFigures& f, const LearningTrajectory& lt,
              const std::vector<TraceRow>& traces, double wall_time_s);

 private:
  LearningStore& store_;
  std::string run_id_;
  std::string archived_as_;
  int last_ = -1;
  double dt_ = 0;
};

}  // namespace fjm

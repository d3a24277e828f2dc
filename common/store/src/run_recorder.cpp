#include "fjm/store/run_recorder.hpp"

#include "fjm/scenario_io/scenario_io.hpp"

namespace fjm {

RunRecorder::RunRecorder(LearningStore& store, const Scenario& sc, const std::string& run_id,
                         bool new_run, const std::string& created_by)
    : store_(store), run_id_(run_id), dt_(sc.timing.dt) {
  const std::string hash = scenario_hash_hex(sc);
  auto run = store_.find_run(run_id_);
  if (run && run->archived_from)
    throw RunRefused("run '" + run_id_ + "' is the archived history of '" + *run->archived_from +
                     "'; it is not resumed");
  if (run && new_run) {
    archived_as_ = store_.archive_run(run_id_);
    run.reset();
  }
  if (!run) {
    RunInfo info;
    info.run_id = run_id_;
    info.scenario_name = sc.name;
    info.method = to_string(sc.controller.method);
    info.scenario_yaml = scenario_to_yaml(sc);
    info.scenario_hash = hash;
    info.n_ticks = sc.timing.ticks();
    info.dt = sc.timing.dt;
    info.iterations_planned = sc.timing.iterations;
    info.created_by = created_by;
    store_.create_run(info);
    return;
  }
  if (run->scenario_hash != hash)
    throw RunRefused("run '" + run_id_ + "' was stored with scenario " + run->scenario_hash + " (" +
                     run->scenario_name + "), not " + hash + "; use --new-run or another --run-id");
  last_ = store_.last_committed(run_id_);
  dt_ = run->dt;
}

int restore_source(LearningStore& store, const std::string& run_id, int last,
                   const ControllerParams& c) {
  if (c.on_abort == OnAbort::Hold || c.model_adaptation || last < 0) return last;
  int source = -1;
  for (const IterationRow& r : store.iterations(run_id))
    if (r.figures.iteration <= last && r.figures.abort_tick < 0 && r.figures.iteration > source)
      source = r.figures.iteration;
  return source;
}

int RunRecorder::resume_into(Simulator& sim) {
  const int source = restore_source(store_, run_id_, last_, sim.scenario().controller);
  if (source >= 0) sim.set_previous(store_.load_learning(run_id_, source, dt_));
  return last_ + 1;
}

void RunRecorder::commit(const IterationFigures& f, const LearningTrajectory& lt,
                         const std::vector<TraceRow>& traces, double wall_time_s) {
  store_.commit_iteration(run_id_, f, lt, traces, wall_time_s);
  last_ = f.iteration;
}

}  // namespace fjm

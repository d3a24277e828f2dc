// fjm-sim: runs a scenario in one process (plant and controller objects of the core library,
// driven tick by tick exactly as the distributed services drive them). With --db the run is
// recorded in a learning history (fjm_store) with the rows fjm-memory would store for the same
// run of fjm-controller: the run, per iteration its figures, the n + 1 learning samples and the
// tracking samples of every --trace-every-th tick plus the iteration's last one.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fjm/cli.hpp"
#include "fjm/report.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/simulator.hpp"
#include "fjm/store.hpp"
#include "fjm/tracking_sample.hpp"

namespace {

std::set<int> parse_int_list(const std::string& s) {
  std::set<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t pos = 0;
    int v = std::stoi(item, &pos);
    if (pos != item.size() || v < 0) throw std::invalid_argument(item);
    out.insert(v);
  }
  return out;
}

struct Options {
  std::string scenario_path, trace_path, trace_iters, db, run_id = "default";
  int iterations = 0, trace_every = 0;
  bool json = false, quiet = false, new_run = false;
};

// The decimation of fjm-controller: every trace_every-th tick and the iteration's last one (n,
// or the abort tick). The last one is known only when the iteration ends: held back until then.
class Decimator {
 public:
  explicit Decimator(int every) : every_(every) {}
  void begin() { last_.reset(); }
  // Returns the sample to keep now, if any.
  bool offer(const fjm::TrackingSample& s) {
    if (s.tick % every_ == 0) {
      last_.reset();
      return true;
    }
    last_ = s;
    return false;
  }
  // The iteration's final sample if offer() did not keep it.
  const std::optional<fjm::TrackingSample>& held() const { return last_; }

 private:
  int every_;
  std::optional<fjm::TrackingSample> last_;
};

// The learning history of the run (--db): opened (a version-1 file is upgraded), the run created
// or resumed as fjm-memory would do it for fjm-controller --run-id ID [--new-run].
class Recorder {
 public:
  Recorder(const Options& o, const fjm::Scenario& sc) : store_(open(o.db)), run_id_(o.run_id) {
    if (const auto from = store_.upgraded_from(); from && !o.quiet)
      std::fprintf(stderr, "fjm-sim: %s: upgraded from schema version %d to %d\n", o.db.c_str(),
                   *from, store_.schema_version());
    const std::string hash = fjm::scenario_hash_hex(sc);
    auto run = store_.find_run(run_id_);
    if (run && run->archived_from)
      throw fjm::ExitError(fjm::kExitRefused, "run '" + run_id_ + "' is the archived history of '" +
                                                  *run->archived_from + "'; it is not resumed");
    if (run && o.new_run) {
      const std::string old = store_.archive_run(run_id_);
      if (!o.quiet) std::fprintf(stderr, "fjm-sim: previous history archived as %s\n", old.c_str());
      run.reset();
    }
    if (!run) {
      fjm::RunInfo info;
      info.run_id = run_id_;
      info.scenario_name = sc.name;
      info.method = fjm::to_string(sc.controller.method);
      info.scenario_yaml = fjm::scenario_to_yaml(sc);
      info.scenario_hash = hash;
      info.n_ticks = sc.timing.ticks();
      info.dt = sc.timing.dt;
      info.iterations_planned = sc.timing.iterations;
      info.created_by = fjm::LearningStore::software_version() + " (fjm-sim)";
      store_.create_run(info);
      return;
    }
    if (run->scenario_hash != hash)
      throw fjm::ExitError(fjm::kExitRefused,
                           "run '" + run_id_ + "' was stored with scenario " + run->scenario_hash +
                               " (" + run->scenario_name + "), not " + hash +
                               "; use --new-run or another --run-id");
    last_ = store_.last_committed(run_id_);
    dt_ = run->dt;
  }

  // The first iteration to run; on a resume the previous learning goes into sim.
  int resume_into(fjm::Simulator& sim) {
    if (last_ >= 0) sim.set_previous(store_.load_learning(run_id_, last_, dt_));
    return last_ + 1;
  }
  int last_committed() const { return last_; }

  void commit(const fjm::IterationFigures& f, const fjm::LearningTrajectory& lt,
              const std::vector<fjm::TraceRow>& traces, double wall) {
    store_.commit_iteration(run_id_, f, lt, traces, wall);
    last_ = f.iteration;
  }

 private:
  // The open failures with the table's codes (7 not a database / cannot open / upgrade failed,
  // 8 newer schema).
  static fjm::LearningStore open(const std::string& path) {
    try {
      return fjm::LearningStore(path);
    } catch (const fjm::StoreOpenError& e) {
      throw fjm::ExitError(e.kind() == fjm::StoreOpenError::NewerSchema ? fjm::kExitNewerSchema
                                                                       : fjm::kExitNotDatabase,
                           e.what());
    }
  }

  fjm::LearningStore store_;
  std::string run_id_;
  int last_ = -1;
  double dt_ = 0;
};

int run(const Options& o) {
  fjm::Scenario sc;
  try {
    sc = fjm::load_scenario_file(o.scenario_path);
  } catch (const std::exception& e) {
    throw fjm::ExitError(fjm::kExitUsage, e.what());
  }
  // As fjm-controller --iterations: the run stops there; the scenario (and its hash) is kept.
  const int last = o.iterations > 0 ? o.iterations : sc.timing.iterations;
  const int every = o.trace_every > 0 ? o.trace_every : (o.db.empty() ? 1 : 10);

  std::set<int> traced;
  const bool trace_all = o.trace_iters.empty();
  if (!trace_all) {
    try {
      traced = parse_int_list(o.trace_iters);
    } catch (const std::exception&) {
      throw fjm::ExitError(fjm::kExitUsage, "--trace-iterations: expected a list like 0,6 (got '" +
                                                o.trace_iters + "')");
    }
  }
  std::FILE* trace = nullptr;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace_owner(nullptr, &std::fclose);
  if (!o.trace_path.empty()) {
    trace = std::fopen(o.trace_path.c_str(), "w");
    if (!trace)
      throw fjm::ExitError(fjm::kExitUsage, "--trace: cannot open '" + o.trace_path + "' for writing");
    trace_owner.reset(trace);
    std::fprintf(trace, "%s\n", fjm::tracking_csv_header().c_str());
  }

  fjm::Simulator sim(sc);
  std::optional<Recorder> rec;
  int first = 0;
  if (!o.db.empty()) {
    rec.emplace(o, sc);
    first = rec->resume_into(sim);
    if (first > 0 && !o.quiet)
      std::fprintf(stderr, "fjm-sim: run '%s' resumed after iteration %d\n", o.run_id.c_str(),
                   first - 1);
  }
  if (!o.json && first < last) std::cout << fjm::table_header() << "\n" << std::flush;
  const int n = sc.timing.ticks();
  Decimator dec(every);
  std::vector<fjm::TraceRow> rows;
  std::string line;
  for (int k = first; k < last; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool tr = trace && (trace_all || traced.count(k));
    auto keep = [&](const fjm::TrackingSample& s) {
      if (rec) rows.push_back(s);
      if (tr) {
        line.clear();
        fjm::append_tracking_csv(line, k, s);
        std::fputs(line.c_str(), trace);
      }
    };
    fjm::Simulator::TickCallback cb;
    rows.clear();
    dec.begin();
    if (tr || rec) cb = [&](const fjm::TrackingSample& s) {
        if (dec.offer(s)) keep(s);
      };
    const fjm::IterationFigures f = sim.run_iteration(k, cb);
    if (dec.held()) keep(*dec.held());
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rec) rec->commit(f, *sim.previous(), rows, wall);
    std::cout << (o.json ? fjm::figures_to_json(f) : fjm::table_row(f)) << "\n" << std::flush;
    if (!o.quiet)
      std::fprintf(stderr, "fjm-sim: iteration %d/%d done in %.2f s (%d ticks)\n", k + 1, last,
                   wall, n + 1);
  }
  if (trace) {
    const bool bad = std::ferror(trace) != 0;
    trace_owner.release();
    if (std::fclose(trace) != 0 || bad)
      throw fjm::ExitError(fjm::kExitError, "--trace: write to '" + o.trace_path + "' failed");
  }
  return fjm::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-sim: run an fjm-ailc scenario in process (plant + controller in one process).\n"
      "Prints one row per iteration (k, J, max |e1| after Ts, violated, delta_hat(T));\n"
      "--json prints the golden-format JSON lines instead. --db records the run in a learning\n"
      "history (the rows fjm-memory stores for fjm-controller), read it with fjm-history."};
  Options o;
  app.add_option("scenario", o.scenario_path, "Scenario YAML file")->required();
  app.add_flag("--json", o.json, "One JSON object per iteration (the golden files' fields)");
  app.add_option("--iterations", o.iterations,
                 "Stop after iteration N-1 (default: timing.iterations; the scenario is kept)")
      ->check(CLI::PositiveNumber);
  app.add_option("--trace", o.trace_path,
                 "Write the tracking samples as CSV: " + fjm::tracking_csv_header() +
                     " (the format of fjm-history export --what trace)");
  app.add_option("--trace-iterations", o.trace_iters,
                 "Comma-separated iterations to trace (default: all)");
  app.add_option("--trace-every", o.trace_every,
                 "Keep every N-th tick (and each iteration's last one) in --trace and --db "
                 "(default: 10 with --db, like fjm-controller, else 1)")
      ->check(CLI::PositiveNumber);
  app.add_option("--db", o.db,
                 "Record the run in this learning history (SQLite; created if missing, a "
                 "schema-version-1 file is upgraded); a known --run-id is resumed");
  app.add_option("--run-id", o.run_id, "Run id in --db (default 'default')");
  app.add_flag("--new-run", o.new_run,
               "With --db: start the run id afresh, the old history kept as ID@archived-<time>");
  app.add_flag("-q,--quiet", o.quiet, "No progress on stderr");
  fjm::add_exit_code_footer(app);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("fjm-sim: error: ") + e.what() + " (see --help)\n";
  });
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return fjm::guarded_main("fjm-sim", [&] { return run(o); });
}

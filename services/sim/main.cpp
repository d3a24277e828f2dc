// fjm-sim: runs a scenario in one process (plant and controller objects of the core library,
// driven tick by tick exactly as the distributed services drive them). With --db the run is
// recorded in a learning history (fjm::RunRecorder: the rows fjm-memory stores for the same run
// of fjm-controller).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#endif

#include "fjm/cli/cli.hpp"
#include "fjm/core/report.hpp"
#include "fjm/store/run_recorder.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"
#include "fjm/store/store.hpp"

namespace {

struct Options {
  std::string scenario_path, trace_path, db, run_id = "default", learning_mode;
  std::vector<int> trace_iters;
  int iterations = 0, trace_every = 0;
  bool json = false, quiet = false, new_run = false;
};

// The store's open failures and refusals with the table's exit codes.
fjm::LearningStore open_store(const std::string& path) {
  try {
    return fjm::LearningStore(path);
  } catch (const fjm::StoreOpenError& e) {
    throw fjm::ExitError(e.kind() == fjm::StoreOpenError::NewerSchema ? fjm::kExitNewerSchema
                                                                     : fjm::kExitNotDatabase,
                         e.what());
  }
}

// Page faults: the two learning trajectories (this iteration's and the previous one,
// (n + 1) x (kRules + 1) doubles each: 5.8 MB for the paper scenario) are first written during
// the run, with 4 KiB pages ~1 500 page faults (~3 ms of a 30 ms run). They are taken from the
// heap instead of fresh mappings, and the heap they use is advised to transparent huge pages
// (the kernel's madvise mode): a handful of faults. Only the speed changes, never a result.
// reserve_learning_heap's alignment block. volatile: a pointer of internal linkage that is only
// written lets the compiler drop the store and then the malloc itself (GCC 12 did, and the
// buffers then started wherever the heap's top was: 2 of their 3 huge pages, ~420 page faults).
void* volatile heap_pad = nullptr;

void reserve_learning_heap(const fjm::Scenario& sc) {
#if defined(__linux__) && defined(__GLIBC__)
  constexpr std::size_t kHuge = std::size_t(2) << 20;
  const std::size_t per = (std::size_t(sc.timing.ticks()) + 1) * (fjm::kRules + 1) * sizeof(double);
  const std::size_t bytes = 2 * per + 2 * kHuge;  // both buffers, the alignment, some slack
  // glibc's largest mmap threshold is 32 MiB: longer scenarios keep the default.
  constexpr std::size_t kMaxThreshold = std::size_t(32) << 20;
  if (per < kHuge || bytes + kHuge > kMaxThreshold) return;
  mallopt(M_MMAP_THRESHOLD, int(bytes + kHuge));  // blocks this large come from the heap
  mallopt(M_TRIM_THRESHOLD, int(2 * bytes));       // and stay there when freed
  // The huge page at the heap's top also holds what was allocated so far (4 KiB pages already):
  // a block up to the next 2 MiB boundary, kept (untouched beyond its header), makes the buffers
  // start on a fresh huge page.
  void* p = std::malloc(bytes);  // from the top of the heap
  if (!p) return;
  const auto p0 = reinterpret_cast<std::uintptr_t>(p);
  std::free(p);
  const std::size_t gap = ((p0 + kHuge - 1) & ~(kHuge - 1)) - p0;
  if (gap > 64) heap_pad = std::malloc(gap - 32);  // where p was: p now starts near the boundary
  p = std::malloc(bytes);
  if (!p) return;
  const auto a = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto b = reinterpret_cast<std::uintptr_t>(p) & ~(kHuge - 1);
  const auto e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  // The boundary at or below p when the pad worked, else the one above.
  const auto from = b + kHuge - reinterpret_cast<std::uintptr_t>(p) > kHuge - 4096 ? b : a;
  if (e > from) madvise(reinterpret_cast<void*>(from), e - from, MADV_HUGEPAGE);  // may fail
  std::free(p);  // back to the top of the heap, where the learning buffers are taken from
#else
  (void)sc;
#endif
}

// An arm scenario (plant.links): the in-process arm, its table or JSON lines.
int run_arm(const Options& o, const fjm::ArmScenario& sc) {
  if (!o.db.empty() || !o.trace_path.empty())
    throw fjm::ExitError(fjm::kExitUsage, std::string(o.db.empty() ? "--trace" : "--db") +
                                              ": not available for arm scenarios yet");
  const int last = o.iterations > 0 ? o.iterations : sc.timing.iterations;
  fjm::ArmSimulator sim(sc);
  if (!o.json) std::cout << fjm::arm_table_header(sc.n()) << "\n";
  for (int k = 0; k < last; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const fjm::ArmFigures f = sim.run_iteration(k);
    if (f.nonfinite_tick >= 0)
      throw fjm::ExitError(fjm::kExitError, "iteration " + std::to_string(k) +
                                                ": non-finite numbers from tick " +
                                                std::to_string(f.nonfinite_tick) + ": the run is invalid");
    std::cout << (o.json ? fjm::arm_figures_to_json(f) : fjm::arm_table_row(f)) << "\n" << std::flush;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o.quiet)
      std::fprintf(stderr, "fjm-sim: iteration %d/%d done in %.2f s (%d ticks, %d joints)\n", k + 1,
                   last, wall, sc.timing.ticks() + 1, sc.n());
  }
  return fjm::kExitOk;
}

int run(const Options& o) {
  try {
    if (std::optional<fjm::ArmScenario> arm = fjm::load_if_arm_scenario_file(o.scenario_path))
      return run_arm(o, *arm);
  } catch (const fjm::ScenarioError& e) {
    throw fjm::ExitError(fjm::kExitUsage, e.what());
  }
  fjm::Scenario sc;
  try {
    sc = fjm::load_scenario_file(o.scenario_path);
  } catch (const std::exception& e) {
    throw fjm::ExitError(fjm::kExitUsage, e.what());
  }
  // --learning-mode overrides controller.learning_mode (the scenario, and so its hash, changes:
  // the history records the mode that ran).
  if (!o.learning_mode.empty()) {
    const std::vector<std::string> modes = {"learn", "freeze", "learn_until"};  // LearningMode's order
    for (std::size_t m = 0; m < modes.size(); ++m)
      if (o.learning_mode == modes[m]) sc.controller.learning_mode = static_cast<fjm::LearningMode>(m);
  }
  // As fjm-controller --iterations: the run stops there; the scenario (and its hash) is kept.
  const int last = o.iterations > 0 ? o.iterations : sc.timing.iterations;
  const std::set<int> traced(o.trace_iters.begin(), o.trace_iters.end());
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace(nullptr, &std::fclose);
  if (!o.trace_path.empty()) {
    trace.reset(std::fopen(o.trace_path.c_str(), "w"));
    if (!trace) throw fjm::ExitError(fjm::kExitUsage, "--trace: cannot open '" + o.trace_path + "'");
    // With plant.measurement the samples' x1 is the measured one; x1_true is added at the end.
    std::fprintf(trace.get(), "%s%s\n", fjm::tracking_csv_header().c_str(),
                 sc.plant.measurement ? ",x1_true" : "");
  }

  reserve_learning_heap(sc);
  fjm::Simulator sim(sc);
  std::optional<fjm::LearningStore> store;
  std::optional<fjm::RunRecorder> rec;
  int first = 0;
  if (!o.db.empty()) {
    store.emplace(open_store(o.db));
    if (const auto from = store->upgraded_from(); from && !o.quiet)
      std::fprintf(stderr, "fjm-sim: %s: upgraded from schema version %d to %d\n", o.db.c_str(),
                   *from, store->schema_version());
    try {
      rec.emplace(*store, sc, o.run_id, o.new_run,
                  fjm::LearningStore::software_version() + " (fjm-sim)");
    } catch (const fjm::RunRefused& e) {
      throw fjm::ExitError(fjm::kExitRefused, e.what());
    }
    if (!rec->archived_as().empty() && !o.quiet)
      std::fprintf(stderr, "fjm-sim: previous history archived as %s\n", rec->archived_as().c_str());
    first = rec->resume_into(sim);
    // learn_until decides from the J of the iterations run so far: replay the stored ones.
    if (first > 0 && sc.controller.learning_mode == fjm::LearningMode::LearnUntil)
      for (const fjm::IterationRow& r : store->iterations(o.run_id))
        sim.replay(r.figures.iteration, r.figures.J, r.figures.abort_tick >= 0);
    if (first > 0 && !o.quiet)
      std::fprintf(stderr, "fjm-sim: run '%s' resumed after iteration %d\n", o.run_id.c_str(), first - 1);
  }
  // The table's header comes with its first row: an invalid first iteration prints nothing on
  // stdout, only its one line on stderr.
  bool header = o.json;
  const bool measuring = sc.plant.measurement.has_value();
  fjm::TraceDecimator dec(o.trace_every > 0 ? o.trace_every : (rec ? 10 : 1));
  std::vector<fjm::TraceRow> rows;
  std::string line;
  for (int k = first; k < last; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool tr = trace && (traced.empty() || traced.count(k));
    auto keep = [&](const fjm::TrackingSample& s, double x1_true) {
      if (rec) rows.push_back(s);
      if (tr) {
        line.clear();
        fjm::append_tracking_csv(line, k, s);
        if (measuring) {
          line.pop_back();  // the '\n'
          (line += ',') += fjm::csv_double(x1_true);
          line += '\n';
        }
        std::fputs(line.c_str(), trace.get());
      }
    };
    rows.clear();
    dec.begin();
    double held_x1_true = 0;  // the true x1 of the sample the decimator holds
    fjm::Simulator::TickCallback cb;
    if (tr || rec)
      cb = [&](const fjm::TrackingSample& s) {
        const double x1_true = sim.true_state()[0];
        if (dec.offer(s))
          keep(s, x1_true);
        else
          held_x1_true = x1_true;
      };
    const fjm::IterationFigures f = sim.run_iteration(k, cb);
    if (dec.held()) keep(*dec.held(), held_x1_true);
    // A non-finite number ended the iteration: the run is invalid, nothing of it is committed
    // or printed (the trace file keeps the ticks before it).
    if (f.invalid()) throw fjm::ExitError(fjm::kExitError, fjm::nonfinite_message(f));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rec) rec->commit(f, sim.last_learning(), rows, wall);
    if (!header) std::cout << fjm::table_header(measuring, f.learning != nullptr) << "\n";
    header = true;
    std::cout << (o.json ? fjm::figures_to_json(f) : fjm::table_row(f)) << "\n" << std::flush;
    if (!o.quiet)
      std::fprintf(stderr, "fjm-sim: iteration %d/%d done in %.2f s (%d ticks)\n", k + 1, last,
                   wall, sc.timing.ticks() + 1);
  }
  if (trace && (std::ferror(trace.get()) || std::fclose(trace.release()) != 0))
    throw fjm::ExitError(fjm::kExitError, "--trace: write to '" + o.trace_path + "' failed");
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
                     " (the format of fjm-history export --what trace); with plant.measurement x1 "
                     "is the measured link angle and a last column x1_true the true one");
  app.add_option("--trace-iterations", o.trace_iters, "Iterations to trace, e.g. 0,6 (default: all)")
      ->delimiter(',')
      ->check(CLI::Range(0, 1000000000));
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
  app.add_option("--learning-mode", o.learning_mode,
                 "Override controller.learning_mode: learn (the paper's law), freeze (play the "
                 "previous iteration's learned trajectories back unchanged) or learn_until "
                 "(deploy/docs/learning.md); the table and JSON lines then say which mode each "
                 "iteration ran in")
      ->check(CLI::IsMember({"learn", "freeze", "learn_until"}));
  app.add_flag("-q,--quiet", o.quiet, "No progress on stderr");
  fjm::add_exit_code_footer(app);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("fjm-sim: error: ") + e.what() + " (see --help)\n";
  });
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return fjm::guarded_main("fjm-sim", [&] { return run(o); });
}

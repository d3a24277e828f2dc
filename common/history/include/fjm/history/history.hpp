// fjm-history internals: opening the store read-only, looking up runs and iterations with the
// tool's error messages and exit codes (fjm::ExitError with the one table, fjm/cli/exit_codes.hpp),
// CSV export and the gnuplot figures.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjm/cli/exit_codes.hpp"
#include "fjm/store/store.hpp"

namespace fjm::history {

// Opens PATH read-only (LearningStore(path, true)); never writes to it (a file of an older schema
// version is read as it is, see store.hpp). Throws ExitError with kExitNoFile /
// kExitNotDatabase / kExitNewerSchema. If the directory is not writable and the file has no WAL
// (so SQLite cannot create the -shm file a WAL-mode reader needs), it is opened as immutable.
LearningStore open_store(const std::string& path);

// The run, or ExitError(kExitUnknownRun, "no run 'X' in PATH; runs: a, b").
RunInfo require_run(LearningStore& st, const std::string& run_id);
// Committed iteration rows of the run (ascending).
std::vector<IterationRow> rows_of(LearningStore& st, const std::string& run_id);
// Resolves "first", "last" or a number against the committed iterations, or throws
// ExitError(kExitUnknownIteration, "run 'X' has iterations 0..6, not 9").
int resolve_iteration(const std::string& run_id, const std::vector<IterationRow>& rows,
                      const std::string& spec);

// %.17g, "nan" for NaN (fjm/core/tracking_sample.hpp).
using fjm::csv_double;
// The trace CSV of iteration k: tracking_csv_header() (iteration,tick,t,...,u_sat, from
// FJM_TRACKING_FIELDS), then one row per stored tick: the same format as fjm-sim --trace.
void write_trace_csv(std::FILE* f, int iteration, const std::vector<TraceRow>& rows);
// The 1-based column of a field in that CSV ("iteration" is 1, "tick" 2, ...); throws for an
// unknown name.
int trace_csv_column(const std::string& name);
// tick,t, then learning_columns() (delta_hat,theta_1..theta_11).
std::string learning_csv_header();
void write_learning_csv(std::FILE* f, const LearningTrajectory& lt, double dt);

// The subcommands (stdout; export: --csv FILE or stdout, "-" too); each returns kExitOk or throws
// ExitError.
//   runs: one line per run (id, method, scenario, iterations committed/planned, last J,
//         created, archived from); json: one JSON object per run and line.
//   iterations: the per-iteration figures; json: the lines of fjm-sim --json, byte for byte.
//   export: iteration K ("first", "last" or a number) as CSV, what = "learning" or "trace".
int cmd_runs(LearningStore& st, bool json);
int cmd_iterations(LearningStore& st, const std::string& run, bool json);
int cmd_export(LearningStore& st, const std::string& run, const std::string& iteration,
               const std::string& what, const std::string& csv);

// Writes DIR/<file> and refuses to overwrite the database itself.
struct OutFile {
  OutFile(const std::string& path, const std::string& db_path);
  ~OutFile();
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;
  void close();  // throws on a write error
  std::FILE* f = nullptr;
  std::string path;
};

struct PlotOptions {
  std::string out_dir;
  int width = 1000;
  int height = 600;
};

// The paper's figures for the runs (see plot.cpp); returns the files written.
std::vector<std::string> plot(LearningStore& st, const std::vector<std::string>& run_ids,
                              const PlotOptions& o);

}  // namespace fjm::history

// fjm-history internals: opening the store read-only, looking up runs and iterations with the
// tool's error messages and exit codes, CSV export and the gnuplot figures.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjm/store.hpp"

namespace fjm::history {

// Exit codes (also listed in fjm-history --help).
enum Exit : int {
  kOk = 0,
  kError = 1,         // any other failure (I/O, SQLite error while reading, checksum mismatch)
  kUsage = 2,         // bad command line
  kNoFile = 3,        // the database file does not exist
  kNotFjm = 4,        // not an SQLite file, not an fjm-ailc database, or cannot be opened
  kNewerSchema = 5,   // an fjm-ailc database of a newer schema version
  kUnknownRun = 6,
  kUnknownIteration = 7,
  kGnuplot = 8,       // gnuplot missing or failed
};

// One-line error with its exit code.
class Error : public std::runtime_error {
 public:
  Error(int code, const std::string& m) : std::runtime_error(m), code(code) {}
  int code;
};

// Opens PATH read-only (LearningStore(path, true)); never writes to it. Throws Error with
// kNoFile / kNotFjm / kNewerSchema. If the directory is not writable and the file has no WAL
// (so SQLite cannot create the -shm file a WAL-mode reader needs), it is opened as immutable.
LearningStore open_store(const std::string& path);

// The run, or Error(kUnknownRun, "no run 'X' in PATH; runs: a, b").
RunInfo require_run(LearningStore& st, const std::string& run_id);
// Committed iteration rows of the run (ascending).
std::vector<IterationRow> rows_of(LearningStore& st, const std::string& run_id);
// Resolves "first", "last" or a number against the committed iterations, or throws
// Error(kUnknownIteration, "run 'X' has iterations 0..6, not 9").
int resolve_iteration(const std::string& run_id, const std::vector<IterationRow>& rows,
                      const std::string& spec);

// %.17g, "nan" for NaN.
std::string csv_double(double x);
inline constexpr const char* kTraceHeader =
    "tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat";
void write_trace_csv(std::FILE* f, const std::vector<TraceRow>& rows);
void write_learning_csv(std::FILE* f, const LearningTrajectory& lt, double dt);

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

// fjm::LearningStore: the learning memory's SQLite file (one file, WAL mode, one transaction per
// committed iteration). No DDS: the memory service (fjm-memory), fjm-sim --db and the history
// tool (fjm-history) use it.
//
// Schema, version 3 (`sqlite3 FILE .schema` prints the same, with comments):
//
//   meta(key TEXT PRIMARY KEY, value TEXT)
//       rows: application = 'fjm-ailc', schema_version = '3';
//             upgraded_from_N = '<UTC time> by fjm-ailc <version>' in a file upgraded from vN
//   runs(run_id TEXT PRIMARY KEY,
//        scenario_name TEXT, method TEXT,          -- 'M1' | 'M2' | 'M3'
//        scenario_yaml TEXT,                       -- canonical scenario text (scenario_to_yaml)
//        scenario_hash TEXT,                       -- scenario_hash_hex: 16 lowercase hex digits
//        n_ticks INTEGER,                          -- n: ticks are 0..n (n + 1 samples)
//        dt REAL, iterations_planned INTEGER,
//        created_utc TEXT,                         -- ISO 8601, e.g. 2024-05-01T12:34:56.789Z
//        archived_from TEXT NULL,                  -- set on archived runs: the original run_id
//        created_by TEXT NULL)                     -- v2: 'fjm-ailc 0.1.0' (fjm-memory) or
//                                                  -- 'fjm-ailc 0.1.0 (fjm-sim)'; NULL: the
//                                                  -- run was created before version 2
//   iterations(run_id, iteration INTEGER,         -- one row per committed iteration
//        J, max_abs_e1_after_Ts, violated INTEGER (0/1), abort_tick INTEGER NULL (not aborted),
//        delta_T, theta_T_1 .. theta_T_11,
//        samples INTEGER,                          -- learning samples stored (n + 1)
//        checksum TEXT,                            -- 16 hex digits: FNV-1a 64 of theta then delta
//                                                  -- (then the model_state values, v3, if any)
//        wall_time_s REAL,                         -- the controller's wall time of the iteration
//        commit_time_s REAL,                       -- this iteration's transaction up to its
//                                                  -- COMMIT (the WAL write + fsync excluded)
//        committed_utc TEXT,
//        trace_rows INTEGER,                       -- v2: trace rows stored with the iteration
//                                                  -- (compare with count(*) of traces: a lost
//                                                  -- trace is visible); upgrade: counted
//        PRIMARY KEY(run_id, iteration))
//   learning(run_id, iteration, tick INTEGER, t,  -- t = tick * dt
//        delta_hat, theta_1 .. theta_11,          -- delta_hat(t_i), theta_hat(t_i)
//        PRIMARY KEY(run_id, iteration, tick)) WITHOUT ROWID
//   traces(run_id, iteration, tick INTEGER, t, y_d, x1, e1, e_r, eps1, s, lower, upper, u, u_sat,
//        PRIMARY KEY(run_id, iteration, tick)) WITHOUT ROWID
//        -- the (decimated) tracking error of the iteration, for plots; the columns after
//        -- iteration are FJM_TRACKING_FIELDS (fjm/core/tracking_sample.hpp), in that order
//
//   model_state(run_id, iteration, idx INTEGER,   -- v3: learned state beyond theta and delta:
//        name TEXT, value,                        -- the model identifier's a, b, P00, P01, P11
//        PRIMARY KEY(run_id, iteration, idx))      -- (idx 0..4) at the end of the iteration,
//        WITHOUT ROWID                             -- controller.model_adaptation only;
//                                                  -- the checksum covers them (after delta)
//
// Version 2 (fjm-ailc before the model_adaptation option) is version 3 without the
// model_state table, with schema_version = '2'. Version 1 (fjm-ailc up to commit 9b09b33;
// tests/fixtures/history_v1) is version 2 without runs.created_by and iterations.trace_rows,
// with schema_version = '1'. The upgrade 2 -> 3 creates the empty model_state table (every
// stored run had no model state); 1 -> 3 applies both steps in the same one transaction.
//
// Versions. A file of an older version opened read-write is upgraded to this version in ONE
// transaction (the ALTER TABLEs, the filling of trace_rows from a count of the stored trace
// rows, and the meta row, all or nothing: if any step fails the file stays exactly as it was and
// the open throws "PATH: upgrade from schema version 1 to 2 failed, the file is unchanged (still
// version 1): ..."); upgraded_from() then says it did, so that the caller can log it. A file of
// an older version opened read-only is read as it is, never written: created_by reads as NULL
// and trace_rows is counted from the traces table (the values the upgrade would store).
// A newer version is refused: "PATH: schema version 3 is newer than this fjm-ailc (2)".
//
// Value columns (every double of a run except runs.dt and the times) are declared WITHOUT a type
// (BLOB affinity; the values are stored as SQLite REAL, i.e. the 8 IEEE bytes, and typeof() says
// 'real'). A column declared REAL (or NUMERIC, FLOAT, ..., also in STRICT tables) stores a
// whole-number double as an integer on disk and so reads -0.0 back as +0.0; without affinity
// every double round-trips bit for bit, which the learning checksum requires. NaN is stored as
// NULL (SQLite itself turns a bound NaN into NULL) and read back as quiet NaN; +-inf round-trip.
//
// Every committed iteration is a single transaction (iteration row, n + 1 learning rows, trace
// rows): a crash at any point leaves either the whole iteration or nothing of it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjm/core/controller.hpp"
#include "fjm/core/learning_trajectory.hpp"
#include "fjm/core/tracking_sample.hpp"

namespace fjm {

inline constexpr int kStoreSchemaVersion = 3;

// The value columns of a learning row after (run_id, iteration, tick, t): delta_hat, theta_1 ..
// theta_11 (the store's table and fjm-history's CSV export).
const std::vector<std::string>& learning_columns();

struct RunInfo {
  std::string run_id;
  std::string scenario_name;
  std::string method;         // "M1", "M2", "M3"
  std::string scenario_yaml;  // canonical text
  std::string scenario_hash;  // 16 hex digits
  int n_ticks = 0;            // n: ticks 0..n
  double dt = 0;
  int iterations_planned = 0;
  std::string created_utc;    // ISO 8601 UTC; empty in create_run: now
  std::optional<std::string> archived_from;
  // The software that created the run (v2); create_run: unset means software_version(). Unset
  // when read from a run created before version 2.
  std::optional<std::string> created_by;
};

struct IterationRow {
  IterationFigures figures;
  int samples = 0;
  std::uint64_t checksum = 0;
  double wall_time_s = 0;
  double commit_time_s = 0;
  std::string committed_utc;
  long long trace_rows = 0;  // trace rows stored with the iteration
};

// One row of the traces table: the controller's tracking sample of one tick (FJM_TRACKING_FIELDS).
using TraceRow = TrackingSample;

// Why a file could not be opened (LearningStore's constructor), so that a program can choose
// its exit code (fjm-history, fjm-sim: CannotOpen / NotDatabase / UpgradeFailed -> 7,
// NewerSchema -> 8). what() is the one-line message.
class StoreOpenError : public std::runtime_error {
 public:
  enum Kind {
    CannotOpen,     // SQLite could not open the file (permissions, missing directory, ...)
    NotDatabase,    // not SQLite, not an fjm-ailc database, damaged, or an invalid version
    NewerSchema,    // "schema version N is newer than this fjm-ailc (2)"
    UpgradeFailed,  // an older version could not be upgraded (the file is unchanged)
  };
  StoreOpenError(Kind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

enum class Durability {
  Full,    // PRAGMA synchronous = FULL: a committed iteration survives a power cut (default)
  Normal,  // synchronous = NORMAL: survives a process crash; the last commits may roll back on
           // a power cut (WAL stays consistent either way)
};

class LearningStore {
 public:
  // Opens (read_only: never creates, never writes) or creates the file. Throws StoreOpenError
  // with a one-line message: "PATH: not an fjm-ailc database (no meta table)",
  // "PATH: schema version 3 is newer than this fjm-ailc (1)", "PATH: cannot open: ...", ...
  // A refused file is not modified. An older version is upgraded (read-write) or read as it is
  // (read-only): see "Versions" above.
  // Checks at open, before anything (journal mode included) is written: PRAGMA quick_check
  // ("PATH: damaged: PRAGMA quick_check found 9 problems (first: ...); the file is refused and
  // was not written ..."; about 0.1 s of CPU for a 35 MB history), the meta rows, and every
  // table and column of the file's schema version ("... (table traces has no column u_sat)").
  // SQLite's read errors by their code: not SQLite / damaged (NotDatabase), a read-only file or
  // directory ("cannot open: the directory D is not writable, and SQLite needs to create
  // PATH-shm and PATH-wal there (WAL journal) ...": CannotOpen, SQLite's text kept).
  explicit LearningStore(const std::string& path, bool read_only = false,
                         Durability durability = Durability::Full);
  ~LearningStore();
  LearningStore(LearningStore&&) noexcept;
  LearningStore& operator=(LearningStore&&) noexcept;
  LearningStore(const LearningStore&) = delete;
  LearningStore& operator=(const LearningStore&) = delete;

  const std::string& path() const;
  bool read_only() const;
  // The file's schema version: kStoreSchemaVersion, or an older one opened read-only.
  int schema_version() const;
  // The version this open upgraded the file from (nullopt: no upgrade happened).
  std::optional<int> upgraded_from() const;

  std::optional<RunInfo> find_run(const std::string& run_id);
  // All runs, oldest first (archived ones included).
  std::vector<RunInfo> runs();
  // Throws if the id exists or the info is inconsistent (empty id, n_ticks < 1, dt <= 0).
  void create_run(const RunInfo& info);
  // Renames the run and all its rows to "<id>@archived-<UTC yyyymmddThhmmss.mmmZ>" (plus "-2",
  // "-3", ... if taken) in one transaction, sets archived_from = id; returns the new id. Nothing
  // is deleted. Throws if the run does not exist.
  std::string archive_run(const std::string& run_id);

  // The highest k such that iterations 0..k are all committed; -1 if iteration 0 is not.
  int last_committed(const std::string& run_id);
  std::vector<IterationRow> iterations(const std::string& run_id);
  // Commits iteration f.iteration (= lt.iteration) of the run: one transaction with the figures,
  // the n + 1 learning samples (lt.n must be the run's n_ticks) and the trace rows (ticks unique,
  // any order). Throws (and leaves nothing) if the run is unknown, the iteration already exists,
  // the sizes do not match, or SQLite fails. Returns the whole transaction's duration [s],
  // COMMIT included; commit_time_s stores it up to the COMMIT (a row cannot hold the duration of
  // its own commit).
  double commit_iteration(const std::string& run_id, const IterationFigures& f,
                          const LearningTrajectory& lt, const std::vector<TraceRow>& traces,
                          double wall_time_s);
  // The stored learning trajectory of iteration k. dt is the caller's time step and must equal
  // the run's. Throws if the run or iteration is missing, the samples are incomplete, dt differs
  // or the samples do not match the stored checksum.
  LearningTrajectory load_learning(const std::string& run_id, int iteration, double dt);
  std::optional<std::uint64_t> stored_checksum(const std::string& run_id, int iteration);
  // The trace rows of iteration k, tick ascending (NULL -> NaN).
  std::vector<TraceRow> load_traces(const std::string& run_id, int iteration);

  // Row counts of one run: iterations, learning, traces (for tests and the history tool).
  struct Counts {
    long long iterations = 0, learning = 0, traces = 0;
  };
  Counts counts(const std::string& run_id);
  // WAL checkpoints. By default SQLite copies the WAL back into the file inside the COMMIT that
  // grows it past 1000 pages (every commit of a 30001-tick iteration). The memory service turns
  // that off and calls checkpoint() after it has confirmed a commit, off the controller's
  // critical path. checkpoint(): PASSIVE (never waits for readers); returns its duration [s].
  void set_auto_checkpoint(bool on);
  double checkpoint();

  // PRAGMA integrity_check: "ok" or SQLite's first message.
  std::string integrity_check();

  // "fjm-ailc <project version>", the default runs.created_by.
  static std::string software_version();
  // The current UTC time as ISO 8601 with milliseconds ("2024-05-01T12:34:56.789Z").
  static std::string utc_now_iso();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fjm

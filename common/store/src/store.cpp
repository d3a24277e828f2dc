#include "fjm/store/store.hpp"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include <unistd.h>
#include <cerrno>
#include <cstring>

#include <SQLiteCpp/SQLiteCpp.h>
#include <sqlite3.h>

namespace fjm {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The schema of a new file, version kStoreSchemaVersion (see store.hpp). Value columns carry no
// type on purpose: REAL affinity would store whole-number doubles as integers and lose the sign
// of -0.0. The columns a migration added come last in their table, as ALTER TABLE ADD COLUMN
// puts them, so that a new file and an upgraded one have the same column order.
constexpr const char* kSchemaFixed = R"sql(
CREATE TABLE meta(
  key TEXT PRIMARY KEY,
  value TEXT
);
CREATE TABLE runs(
  run_id TEXT PRIMARY KEY,
  scenario_name TEXT NOT NULL,
  method TEXT NOT NULL,               -- M1 | M2 | M3
  scenario_yaml TEXT NOT NULL,        -- canonical scenario text
  scenario_hash TEXT NOT NULL,        -- 16 hex digits (scenario_hash_hex)
  n_ticks INTEGER NOT NULL,           -- n: ticks are 0..n
  dt REAL NOT NULL,
  iterations_planned INTEGER NOT NULL,
  created_utc TEXT NOT NULL,          -- ISO 8601 UTC
  archived_from TEXT,                 -- original run_id of an archived run, else NULL
  created_by TEXT                     -- v2: 'fjm-ailc <version>' [' (fjm-sim)']; NULL: made before v2
);
CREATE TABLE iterations(
  run_id TEXT NOT NULL,
  iteration INTEGER NOT NULL,
  -- value columns without a type: IEEE doubles stored bit for bit (REAL affinity loses -0.0)
  J, max_abs_e1_after_Ts,
  violated INTEGER NOT NULL,          -- 0 / 1
  abort_tick INTEGER,                 -- NULL: not aborted
  delta_T,
  theta_T_1, theta_T_2, theta_T_3, theta_T_4, theta_T_5, theta_T_6,
  theta_T_7, theta_T_8, theta_T_9, theta_T_10, theta_T_11,
  samples INTEGER NOT NULL,           -- learning samples (n + 1)
  checksum TEXT NOT NULL,             -- FNV-1a 64 of theta then delta, 16 hex digits
  wall_time_s REAL,                   -- controller wall time of the iteration
  commit_time_s REAL,                 -- transaction time up to its COMMIT
  committed_utc TEXT NOT NULL,
  trace_rows INTEGER,                 -- v2: trace rows stored with the iteration (upgrade: counted)
  PRIMARY KEY(run_id, iteration)
);
CREATE TABLE model_state(             -- v3: learned state beyond theta/delta
  run_id TEXT NOT NULL,
  iteration INTEGER NOT NULL,
  idx INTEGER NOT NULL,               -- 0..4
  name TEXT NOT NULL,                 -- a, b, P00, P01, P11 (the model identifier's state)
  value,                              -- no type: the double bit for bit
  PRIMARY KEY(run_id, iteration, idx)
) WITHOUT ROWID;
)sql";

// learning(run_id, iteration, tick, t, delta_hat, theta_1 .. theta_11): value columns of
// learning_columns().
std::string learning_table_sql() {
  const auto& cols = learning_columns();
  std::string sql =
      "CREATE TABLE learning(\n  run_id TEXT NOT NULL,\n  iteration INTEGER NOT NULL,\n"
      "  tick INTEGER NOT NULL,\n  t,                                  -- tick * dt\n  " +
      cols[0] + ",                          -- delta_hat(t_i), then theta_hat(t_i)\n  ";
  for (std::size_t j = 1; j < cols.size(); ++j) sql += cols[j] + (j + 1 < cols.size() ? ", " : ",");
  return sql + "\n  PRIMARY KEY(run_id, iteration, tick)\n) WITHOUT ROWID;\n";
}

// traces(run_id, iteration, <FJM_TRACKING_FIELDS>): an int field is INTEGER NOT NULL, a double
// a value column without type (NULL where NaN: no bound / aborted tick).
std::string traces_table_sql() {
  std::string sql =
      "CREATE TABLE traces(\n  run_id TEXT NOT NULL,\n  iteration INTEGER NOT NULL,\n"
      "  -- the tracking fields (FJM_TRACKING_FIELDS, fjm/core/tracking_sample.hpp); NaN is stored as NULL\n";
  TrackingSample probe{};
  int j = 0;
  for_each_tracking_field(probe, [&](const char* name, const auto& v) {
    std::string col = std::string("  ") + name;
    if (std::is_integral_v<std::decay_t<decltype(v)>>) col += " INTEGER NOT NULL";
    col += ",";
    if (col.size() < 38) col.resize(38, ' ');
    sql += col + "-- " + kTrackingFieldDocs[j++] + "\n";
  });
  return sql + "  PRIMARY KEY(run_id, iteration, tick)\n) WITHOUT ROWID;\n";
}

std::string placeholders(int n) {
  std::string p = "(";
  for (int i = 0; i < n; ++i) p += i ? ",?" : "?";
  return p + ")";
}

std::string joined(const std::vector<std::string>& cols, const char* sep = ", ") {
  std::string s;
  for (const auto& c : cols) s += (s.empty() ? "" : sep) + c;
  return s;
}

// The traces columns after (run_id, iteration): the tracking fields.
std::string trace_field_list() {
  std::string s;
  for (const char* name : kTrackingFieldNames) s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

// Learning rows go in blocks of kBlockRows per INSERT (about a third less CPU than one row per
// statement); the remainder one by one.
constexpr int kBlockRows = 32;
// The bind columns of one learning row, in the INSERT's order (1-based); row r of a block binds
// column c at r * kLearningColumns + c.
enum LearningColumn : int {
  kLearnRunId = 1,
  kLearnIteration,
  kLearnTick,
  kLearnT,
  kLearnDelta,
  kLearnTheta,  // theta_1 .. theta_11: kLearnTheta + j
};
constexpr int kLearningColumns = kLearnTheta + kRules - 1;

std::string insert_learning_sql(int rows) {
  std::string sql = "INSERT INTO learning(run_id, iteration, tick, t, " + joined(learning_columns()) +
                    ") VALUES" + placeholders(kLearningColumns);
  for (int r = 1; r < rows; ++r) sql += "," + placeholders(kLearningColumns);
  return sql;
}

// The bind columns of a trace row: then the tracking fields, in FJM_TRACKING_FIELDS order.
enum TraceColumn : int { kTraceRunId = 1, kTraceIteration, kTraceFirstField };
std::string insert_trace_sql() {
  return "INSERT INTO traces(run_id, iteration, " + trace_field_list() + ") VALUES" +
         placeholders(kTraceFirstField - 1 + kTrackingFields);
}

// The bind columns of the iterations row, in the order of the INSERT's column list.
enum IterationColumn : int {
  kIterRunId = 1,
  kIterIteration,
  kIterJ,
  kIterMaxAbsE1,
  kIterViolated,
  kIterAbortTick,
  kIterDeltaT,
  kIterThetaT,  // theta_T_1 .. theta_T_11: kIterThetaT + j
  kIterSamples = kIterThetaT + kRules,
  kIterChecksum,
  kIterWallTime,
  kIterCommitTime,
  kIterCommittedUtc,
  kIterTraceRows,
};
std::string insert_iteration_sql() {
  return "INSERT INTO iterations(run_id, iteration, J, max_abs_e1_after_Ts, violated, abort_tick, "
         "delta_T, theta_T_1, theta_T_2, theta_T_3, theta_T_4, theta_T_5, theta_T_6, theta_T_7, "
         "theta_T_8, theta_T_9, theta_T_10, theta_T_11, samples, checksum, wall_time_s, "
         "commit_time_s, committed_utc, trace_rows) VALUES" +
         placeholders(kIterTraceRows);
}

// The bind columns of a model_state row.
enum ModelColumn : int { kModelRunId = 1, kModelIteration, kModelIdx, kModelName, kModelValue };
constexpr const char* kInsertModelState =
    "INSERT INTO model_state(run_id, iteration, idx, name, value) VALUES(?,?,?,?,?)";
// The runs columns read; created_by (v2) is NULL in a version-1 file read as it is.
constexpr const char* kRunColumnsV1 =
    "run_id, scenario_name, method, scenario_yaml, scenario_hash, n_ticks, dt, "
    "iterations_planned, created_utc, archived_from";

// NaN -> NULL (SQLite would do the same; explicit so that the rule is visible).
void bind_real(SQLite::Statement& st, int index, double v) {
  if (std::isnan(v)) {
    st.bind(index);
  } else {
    st.bind(index, v);
  }
}

double get_real(const SQLite::Column& c) {
  return c.isNull() ? std::numeric_limits<double>::quiet_NaN() : c.getDouble();
}

// A tracking field by its C++ type (FJM_TRACKING_FIELDS: int or double).
void bind_value(SQLite::Statement& st, int index, int v) { st.bind(index, v); }
void bind_value(SQLite::Statement& st, int index, double v) { bind_real(st, index, v); }
void get_value(const SQLite::Column& c, int& v) { v = c.getInt(); }
void get_value(const SQLite::Column& c, double& v) { v = get_real(c); }

RunInfo read_run(SQLite::Statement& st) {
  RunInfo r;
  r.run_id = st.getColumn(0).getString();
  r.scenario_name = st.getColumn(1).getString();
  r.method = st.getColumn(2).getString();
  r.scenario_yaml = st.getColumn(3).getString();
  r.scenario_hash = st.getColumn(4).getString();
  r.n_ticks = st.getColumn(5).getInt();
  r.dt = st.getColumn(6).getDouble();
  r.iterations_planned = st.getColumn(7).getInt();
  r.created_utc = st.getColumn(8).getString();
  if (!st.getColumn(9).isNull()) r.archived_from = st.getColumn(9).getString();
  if (!st.getColumn(10).isNull()) r.created_by = st.getColumn(10).getString();
  return r;
}

std::string utc_stamp(bool compact) {
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const long ms = static_cast<long>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, compact ? "%Y%m%dT%H%M%S" : "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03ldZ", buf, ms);
  return out;
}

// Resets a statement and drops its bindings (bindNoCopy pointers) when leaving a scope, also
// when an exception leaves it mid-step.
struct ResetOnExit {
  SQLite::Statement& st;
  ~ResetOnExit() {
    try {
      st.reset();
      st.clearBindings();
    } catch (...) {
    }
  }
};


// What commit_iteration accepts (else std::invalid_argument, prefixed with `what`): a
// non-negative iteration, finite figures, a learning trajectory of that iteration with n + 1
// finite samples (theta, delta, model state).
void check_commit(const std::string& what, int n, const IterationFigures& f,
                  const LearningTrajectory& lt) {
  const int k = f.iteration;
  if (k < 0) throw std::invalid_argument(what + ": negative iteration");
  if (f.invalid()) throw std::invalid_argument(what + ": " + nonfinite_message(f));
  if (lt.iteration != k)
    throw std::invalid_argument(what + ": learning trajectory is of iteration " +
                                std::to_string(lt.iteration));
  if (lt.n != n || lt.delta.size() != std::size_t(n) + 1 ||
      lt.theta.size() != (std::size_t(n) + 1) * kRules)
    throw std::invalid_argument(what + ": learning trajectory has n = " + std::to_string(lt.n) +
                                " (" + std::to_string(lt.delta.size()) + " samples), the run " +
                                std::to_string(n));
  for (double v : lt.theta)
    if (!std::isfinite(v)) throw std::invalid_argument(what + ": non-finite theta sample");
  for (double v : lt.delta)
    if (!std::isfinite(v)) throw std::invalid_argument(what + ": non-finite delta sample");
  for (double v : lt.model)
    if (!std::isfinite(v)) throw std::invalid_argument(what + ": non-finite model state");
}

// The n + 1 learning rows of lt: blocks of kBlockRows through `block`, the rest through `one`.
// @pre run_id outlives the statements' next reset (bound without a copy).
void insert_learning(SQLite::Statement& block, SQLite::Statement& one, const std::string& run_id,
                     const LearningTrajectory& lt, double dt) {
  const int n = lt.n;
  // Binds learning row i at parameter offset `base` of `stmt`.
  auto bind_row = [&](SQLite::Statement& stmt, int base, int i) {
    stmt.bindNoCopy(base + kLearnRunId, run_id);
    stmt.bind(base + kLearnIteration, lt.iteration);
    stmt.bind(base + kLearnTick, i);
    stmt.bind(base + kLearnT, i * dt);
    stmt.bind(base + kLearnDelta, lt.delta[std::size_t(i)]);
    const double* th = lt.theta_at(i);
    for (int j = 0; j < kRules; ++j) stmt.bind(base + kLearnTheta + j, th[j]);
  };
  int i = 0;
  for (; i + kBlockRows <= n + 1; i += kBlockRows) {
    block.reset();
    for (int r = 0; r < kBlockRows; ++r) bind_row(block, r * kLearningColumns, i + r);
    block.exec();
  }
  for (; i <= n; ++i) {
    one.reset();
    bind_row(one, 0, i);
    one.exec();
  }
}

// @pre as insert_learning.
void insert_traces(SQLite::Statement& st, const std::string& run_id, int k,
                   const std::vector<TraceRow>& traces) {
  st.reset();
  st.bindNoCopy(kTraceRunId, run_id);
  st.bind(kTraceIteration, k);
  for (const TraceRow& r : traces) {
    st.reset();
    int index = kTraceFirstField;
    for_each_tracking_field(r, [&](const char*, const auto& v) { bind_value(st, index++, v); });
    st.exec();
  }
}

void insert_model_state(SQLite::Database& db, const std::string& run_id,
                        const LearningTrajectory& lt) {
  static const char* const names[] = {"a", "b", "P00", "P01", "P11"};
  SQLite::Statement sm(db, kInsertModelState);
  for (std::size_t j = 0; j < lt.model.size(); ++j) {
    sm.reset();
    sm.bind(kModelRunId, run_id);
    sm.bind(kModelIteration, lt.iteration);
    sm.bind(kModelIdx, static_cast<int>(j));
    sm.bind(kModelName, j < 5 ? names[j] : "x");
    sm.bind(kModelValue, lt.model[j]);
    sm.exec();
  }
}

// The iterations row up to wall_time_s (the commit time, the time stamp and trace_rows are
// bound by the caller). @pre as insert_learning.
void bind_iteration_row(SQLite::Statement& si, const std::string& run_id,
                        const IterationFigures& f, std::size_t samples,
                        const std::string& checksum_hex, double wall_time_s) {
  si.bindNoCopy(kIterRunId, run_id);
  si.bind(kIterIteration, f.iteration);
  bind_real(si, kIterJ, f.J);
  bind_real(si, kIterMaxAbsE1, f.max_abs_e1_after_Ts);
  si.bind(kIterViolated, f.violated ? 1 : 0);
  if (f.abort_tick >= 0) {
    si.bind(kIterAbortTick, f.abort_tick);
  } else {
    si.bind(kIterAbortTick);
  }
  bind_real(si, kIterDeltaT, f.delta_T);
  for (int j = 0; j < kRules; ++j) bind_real(si, kIterThetaT + j, f.theta_T[std::size_t(j)]);
  si.bind(kIterSamples, static_cast<int64_t>(samples));
  si.bind(kIterChecksum, checksum_hex);
  bind_real(si, kIterWallTime, wall_time_s);
}

}  // namespace

struct LearningStore::Impl {
  std::string path;
  bool read_only = false;
  int version = kStoreSchemaVersion;   // the file's schema version (after an upgrade)
  std::optional<int> upgraded_from;    // set when this open upgraded the file
  SQLite::Database db;
  std::unique_ptr<SQLite::Statement> ins_learning, ins_learning_block, ins_trace, ins_iteration;

  Impl(const std::string& p, bool ro, int flags) : path(p), read_only(ro), db(p, flags, 5000) {}

  // The commit's INSERT statements, prepared once per open store.
  void prepare_inserts() {
    if (ins_learning) return;
    ins_learning = std::make_unique<SQLite::Statement>(db, insert_learning_sql(1));
    ins_learning_block = std::make_unique<SQLite::Statement>(db, insert_learning_sql(kBlockRows));
    ins_trace = std::make_unique<SQLite::Statement>(db, insert_trace_sql());
    ins_iteration = std::make_unique<SQLite::Statement>(db, insert_iteration_sql());
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path + ": " + what);
  }
  [[noreturn]] void fail_open(StoreOpenError::Kind kind, const std::string& what) const {
    throw StoreOpenError(kind, path + ": " + what);
  }
  void require_writable() const {
    if (read_only) fail("opened read-only");
  }
  bool has_table(const char* name) {
    SQLite::Statement st(db, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name=?");
    st.bind(1, name);
    st.executeStep();
    return st.getColumn(0).getInt() > 0;
  }
  std::optional<std::string> meta(const char* key) {
    SQLite::Statement st(db, "SELECT value FROM meta WHERE key=?");
    st.bind(1, key);
    if (!st.executeStep() || st.getColumn(0).isNull()) return std::nullopt;
    return st.getColumn(0).getString();
  }
  bool run_exists(const std::string& id) {
    SQLite::Statement st(db, "SELECT 1 FROM runs WHERE run_id=?");
    st.bind(1, id);
    return st.executeStep();
  }
  void check_or_create();
  [[noreturn]] void fail_read(const SQLite::Exception& e) const;
  void quick_check();
  void check_columns();
  void create_schema();
  void upgrade(int from);
  // Version-dependent column expressions: a version-1 file read as it is has no created_by and
  // no trace_rows column (trace_rows is then counted, as the upgrade would store it).
  std::string run_columns() const {
    return std::string(kRunColumnsV1) + (version >= 2 ? ", created_by" : ", NULL");
  }
  std::string trace_rows_column() const {
    return version >= 2 ? "trace_rows"
                        : "(SELECT count(*) FROM traces tr WHERE tr.run_id = iterations.run_id "
                          "AND tr.iteration = iterations.iteration)";
  }
};

namespace {

// One step of the schema history: applied to a file of version `from` (inside the upgrade's
// transaction), it leaves a file of version from + 1.
struct Migration {
  int from;
  const char* sql;
};

// Version 1 -> 2: iterations.trace_rows (the number of trace rows stored with the iteration, so
// that a lost trace is visible; filled by counting the stored rows) and runs.created_by (the
// software that created the run; NULL for runs created before version 2).
constexpr Migration kMigrations[] = {
    {1, R"sql(
ALTER TABLE iterations ADD COLUMN trace_rows INTEGER;
UPDATE iterations SET trace_rows = (SELECT count(*) FROM traces tr
  WHERE tr.run_id = iterations.run_id AND tr.iteration = iterations.iteration);
ALTER TABLE runs ADD COLUMN created_by TEXT;
)sql"},
    // Version 2 -> 3: the model_state table (the model identifier's state carried
    // across iterations; no rows for a run without controller.model_adaptation, so every
    // existing run reads as before).
    {2, R"sql(
CREATE TABLE model_state(
  run_id TEXT NOT NULL,
  iteration INTEGER NOT NULL,
  idx INTEGER NOT NULL,
  name TEXT NOT NULL,
  value,
  PRIMARY KEY(run_id, iteration, idx)
) WITHOUT ROWID;
)sql"},
};
static_assert(sizeof kMigrations / sizeof kMigrations[0] == kStoreSchemaVersion - 1,
              "one migration per schema version step");

}  // namespace

void LearningStore::Impl::check_or_create() {
  int tables = 0;
  try {
    SQLite::Statement st(db, "SELECT count(*) FROM sqlite_master");
    st.executeStep();
    tables = st.getColumn(0).getInt();
  } catch (const SQLite::Exception& e) {
    fail_open(StoreOpenError::NotDatabase, std::string("not an SQLite database (") + e.what() + ")");
  }
  if (!has_table("meta")) {
    if (tables == 0 && !read_only) {
      create_schema();
      return;
    }
    fail_open(StoreOpenError::NotDatabase, "not an fjm-ailc database (no meta table)");
  }
  const auto app = meta("application");
  if (!app) fail_open(StoreOpenError::NotDatabase, "not an fjm-ailc database (no application in its meta table)");
  if (*app != "fjm-ailc") fail_open(StoreOpenError::NotDatabase, "not an fjm-ailc database (application '" + *app + "')");
  const auto text = meta("schema_version");
  if (!text) fail_open(StoreOpenError::NotDatabase, "not an fjm-ailc database (no schema_version in its meta table)");
  long v = 0;
  try {
    std::size_t pos = 0;
    v = std::stol(*text, &pos);
    if (pos != text->size()) throw std::invalid_argument(*text);
  } catch (const std::exception&) {
    fail_open(StoreOpenError::NotDatabase, "schema version '" + *text + "' is not a number");
  }
  if (v > kStoreSchemaVersion) {
    fail_open(StoreOpenError::NewerSchema, "schema version " + std::to_string(v) + " is newer than this fjm-ailc (" +
         std::to_string(kStoreSchemaVersion) + ")");
  }
  if (v < 1) fail_open(StoreOpenError::NotDatabase, "schema version " + std::to_string(v) + " is not valid");
  version = int(v);
  if (version < kStoreSchemaVersion && !read_only) upgrade(version);
}

// Every step from `from` to kStoreSchemaVersion in ONE transaction, the meta row last: a failure
// at any point rolls everything back and leaves the file as it was (version `from`).
void LearningStore::Impl::upgrade(int from) {
  try {
    SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
    // Another process may have upgraded the file between our check and our write lock.
    const auto now = meta("schema_version");
    const int v = now ? std::atoi(now->c_str()) : from;
    if (v >= kStoreSchemaVersion) {
      version = v;
      return;
    }
    for (const Migration& m : kMigrations)
      if (m.from >= v) db.exec(m.sql);
    SQLite::Statement up(db, "UPDATE meta SET value=? WHERE key='schema_version'");
    up.bind(1, std::to_string(kStoreSchemaVersion));
    up.exec();
    SQLite::Statement note(db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    note.bind(1, "upgraded_from_" + std::to_string(v));
    note.bind(2, LearningStore::utc_now_iso() + " by " + LearningStore::software_version());
    note.exec();
    tx.commit();
    upgraded_from = v;
    version = kStoreSchemaVersion;
  } catch (const std::exception& e) {
    fail_open(StoreOpenError::UpgradeFailed, "upgrade from schema version " + std::to_string(from) + " to " +
         std::to_string(kStoreSchemaVersion) + " failed, the file is unchanged (still version " +
         std::to_string(from) + "): " + e.what());
  }
}

void LearningStore::Impl::create_schema() {
  SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
  if (has_table("meta")) return;  // another process created it meanwhile: checked on reopen
  db.exec(kSchemaFixed);
  db.exec(learning_table_sql());
  db.exec(traces_table_sql());
  SQLite::Statement ins(db, "INSERT INTO meta(key, value) VALUES(?, ?)");
  ins.bind(1, "application");
  ins.bind(2, "fjm-ailc");
  ins.exec();
  ins.reset();
  ins.bind(1, "schema_version");
  ins.bind(2, std::to_string(kStoreSchemaVersion));
  ins.exec();
  tx.commit();
}

namespace {

// The directory of a file name ("." for a bare name).
std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

bool exists(const std::string& p) { return ::access(p.c_str(), F_OK) == 0; }

}  // namespace

// Why SQLite could not read the file, by its error code: the file is not SQLite, is damaged, or
// cannot be read or written here (permissions, a read-only directory: a WAL-mode file needs
// FILE-wal and FILE-shm next to it). SQLite's own message stays in the text.
[[noreturn]] void LearningStore::Impl::fail_read(const SQLite::Exception& e) const {
  const int code = e.getErrorCode() & 0xff;
  const std::string sqlite = std::string(" (SQLite: ") + e.what() + ")";
  if (code == SQLITE_NOTADB) fail_open(StoreOpenError::NotDatabase, "not an SQLite database" + sqlite);
  if (code == SQLITE_CORRUPT)
    fail_open(StoreOpenError::NotDatabase, "damaged SQLite file, refused and not written" + sqlite);
  if (code == SQLITE_READONLY || code == SQLITE_CANTOPEN || code == SQLITE_PERM ||
      code == SQLITE_AUTH || code == SQLITE_IOERR) {
    const std::string dir = directory_of(path);
    if (!read_only && ::access(path.c_str(), W_OK) != 0)
      fail_open(StoreOpenError::CannotOpen,
                "cannot open for writing: the file is read-only here (" + std::string(std::strerror(errno)) +
                    "); this program writes into it" + sqlite);
    if (::access(dir.c_str(), W_OK) != 0)
      fail_open(StoreOpenError::CannotOpen,
                "cannot open: the directory " + dir + " is not writable, and SQLite needs to create " +
                    path + "-shm" + (read_only ? "" : " and " + path + "-wal") +
                    " there (WAL journal); the file itself was not read" + sqlite);
    fail_open(StoreOpenError::CannotOpen, std::string("cannot open") + sqlite);
  }
  fail_open(StoreOpenError::NotDatabase, "cannot be read as an SQLite database" + sqlite);
}

// PRAGMA quick_check (the b-tree structure, page use, record formats, NOT NULL: the checks of
// integrity_check without the index-content cross check): a damaged file is refused before
// anything writes into it.
void LearningStore::Impl::quick_check() {
  std::vector<std::string> problems;  // one per line of the answer (a row may hold several)
  try {
    SQLite::Statement st(db, "PRAGMA quick_check(20)");
    while (st.executeStep()) {
      const std::string text = st.getColumn(0).getString();
      if (text == "ok") break;
      std::size_t from = 0;
      while (from <= text.size()) {
        const std::size_t to = std::min(text.find('\n', from), text.size());
        const std::string line = text.substr(from, to - from);
        if (!line.empty() && line.rfind("*** in database", 0) != 0) problems.push_back(line);
        from = to + 1;
      }
    }
  } catch (const SQLite::Exception& e) {
    fail_read(e);
  }
  if (!problems.empty())
    fail_open(StoreOpenError::NotDatabase,
              "damaged: PRAGMA quick_check found " +
                  (problems.size() >= 20 ? std::string("20 or more") : std::to_string(problems.size())) +
                  " problem" + (problems.size() > 1 ? "s" : "") + " (first: " + problems.front() +
                  "); the file is refused and was not written (restore a backup, or try "
                  "sqlite3 FILE .recover on a copy)");
}

// The tables and columns of this schema version (a new file's, without the columns that later
// versions added): a file that lacks one is refused, not failed on at the first query.
void LearningStore::Impl::check_columns() {
  SQLite::Database ref(":memory:", SQLite::OPEN_READWRITE);
  ref.exec(kSchemaFixed);
  ref.exec(learning_table_sql());
  ref.exec(traces_table_sql());
  auto columns = [](SQLite::Database& d, const char* table) {
    std::vector<std::string> out;
    SQLite::Statement st(d, std::string("SELECT name FROM pragma_table_info('") + table + "')");
    while (st.executeStep()) out.push_back(st.getColumn(0).getString());
    return out;
  };
  for (const char* table : {"meta", "runs", "iterations", "learning", "traces", "model_state"}) {
    if (version < 3 && std::string(table) == "model_state") continue;  // added by v3
    const auto have = columns(db, table);
    if (have.empty())
      fail_open(StoreOpenError::NotDatabase, std::string("not an fjm-ailc database of schema version ") +
                                                 std::to_string(version) + " (no table " + table + ")");
    for (const auto& c : columns(ref, table)) {
      if (version < 2 && (c == "created_by" || c == "trace_rows")) continue;  // added by v2
      bool found = false;
      for (const auto& h : have) found = found || h == c;
      if (!found)
        fail_open(StoreOpenError::NotDatabase,
                  std::string("not an fjm-ailc database of schema version ") + std::to_string(version) +
                      " (table " + table + " has no column " + c + ")");
    }
  }
}

LearningStore::LearningStore(const std::string& path, bool read_only, Durability durability) {
  const int flags =
      read_only ? SQLite::OPEN_READONLY : (SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
  // A missing file in a directory this process cannot write: say so (SQLite's "unable to open
  // database file" does not).
  if (!read_only && !exists(path) && ::access(directory_of(path).c_str(), W_OK) != 0)
    throw StoreOpenError(StoreOpenError::CannotOpen,
                         path + ": cannot create: the directory " + directory_of(path) +
                             " is not writable (" + std::strerror(errno) + ")");
  try {
    impl_ = std::make_unique<Impl>(path, read_only, flags);
  } catch (const SQLite::Exception& e) {
    throw StoreOpenError(StoreOpenError::CannotOpen, path + ": cannot open: " + e.what());
  }
  try {
    // The first read: the header and the schema. A file SQLite cannot read is refused here.
    int tables = -1;
    bool ours = false;
    try {
      tables = impl_->db.execAndGet("SELECT count(*) FROM sqlite_master").getInt();
      ours = impl_->has_table("meta");
    } catch (const SQLite::Exception& e) {
      impl_->fail_read(e);
    }
    // Every existing file is checked before anything (journal_mode included) writes into it.
    if (tables > 0) impl_->quick_check();
    if (!read_only && (tables == 0 || ours)) {
      // journal_mode is persistent in the file; set only once the file is known to be ours or
      // new (a refused file must stay untouched).
      const std::string mode = impl_->db.execAndGet("PRAGMA journal_mode=WAL").getString();
      if (mode != "wal") impl_->fail_open(StoreOpenError::CannotOpen, "cannot switch to WAL journal mode (got '" + mode + "')");
    }
    impl_->check_or_create();
    impl_->check_columns();
    if (read_only) {
      impl_->db.exec("PRAGMA query_only=1");
    } else {
      impl_->db.exec(durability == Durability::Full ? "PRAGMA synchronous=FULL"
                                                    : "PRAGMA synchronous=NORMAL");
    }
  } catch (const SQLite::Exception& e) {
    impl_->fail_read(e);
  }
}

LearningStore::~LearningStore() = default;
LearningStore::LearningStore(LearningStore&&) noexcept = default;
LearningStore& LearningStore::operator=(LearningStore&&) noexcept = default;

const std::string& LearningStore::path() const { return impl_->path; }
bool LearningStore::read_only() const { return impl_->read_only; }

std::optional<RunInfo> LearningStore::find_run(const std::string& run_id) {
  SQLite::Statement st(impl_->db,
                       "SELECT " + impl_->run_columns() + " FROM runs WHERE run_id=?");
  st.bind(1, run_id);
  if (!st.executeStep()) return std::nullopt;
  return read_run(st);
}

std::vector<RunInfo> LearningStore::runs() {
  SQLite::Statement st(impl_->db, "SELECT " + impl_->run_columns() +
                                      " FROM runs ORDER BY created_utc, run_id");
  std::vector<RunInfo> out;
  while (st.executeStep()) out.push_back(read_run(st));
  return out;
}

void LearningStore::create_run(const RunInfo& info) {
  impl_->require_writable();
  if (info.run_id.empty()) throw std::invalid_argument("create_run: empty run id");
  if (info.n_ticks < 1)
    throw std::invalid_argument("create_run: n_ticks must be >= 1, got " +
                                std::to_string(info.n_ticks));
  if (!(info.dt > 0)) throw std::invalid_argument("create_run: dt must be > 0");
  SQLite::Transaction tx(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
  if (impl_->run_exists(info.run_id))
    throw std::runtime_error("run '" + info.run_id + "' already exists");
  SQLite::Statement st(impl_->db, std::string("INSERT INTO runs(") + kRunColumnsV1 +
                                      ", created_by) VALUES(?,?,?,?,?,?,?,?,?,?,?)");
  st.bind(1, info.run_id);
  st.bind(2, info.scenario_name);
  st.bind(3, info.method);
  st.bind(4, info.scenario_yaml);
  st.bind(5, info.scenario_hash);
  st.bind(6, info.n_ticks);
  st.bind(7, info.dt);
  st.bind(8, info.iterations_planned);
  st.bind(9, info.created_utc.empty() ? utc_now_iso() : info.created_utc);
  if (info.archived_from) {
    st.bind(10, *info.archived_from);
  } else {
    st.bind(10);
  }
  st.bind(11, info.created_by.value_or(software_version()));
  st.exec();
  tx.commit();
}

std::string LearningStore::archive_run(const std::string& run_id) {
  impl_->require_writable();
  SQLite::Transaction tx(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
  if (!impl_->run_exists(run_id)) throw std::runtime_error("run '" + run_id + "' does not exist");
  const std::string base = run_id + "@archived-" + utc_stamp(true);
  std::string new_id = base;
  for (int i = 2; impl_->run_exists(new_id); ++i) new_id = base + "-" + std::to_string(i);
  {
    SQLite::Statement st(impl_->db,
                         "UPDATE runs SET run_id=?, archived_from=? WHERE run_id=?");
    st.bind(1, new_id);
    st.bind(2, run_id);
    st.bind(3, run_id);
    st.exec();
  }
  for (const char* table : {"iterations", "learning", "traces", "model_state"}) {
    SQLite::Statement st(impl_->db,
                         std::string("UPDATE ") + table + " SET run_id=? WHERE run_id=?");
    st.bind(1, new_id);
    st.bind(2, run_id);
    st.exec();
  }
  tx.commit();
  return new_id;
}

int LearningStore::last_committed(const std::string& run_id) {
  SQLite::Statement st(impl_->db,
                       "SELECT iteration FROM iterations WHERE run_id=? ORDER BY iteration");
  st.bind(1, run_id);
  int expect = 0;
  while (st.executeStep()) {
    const int k = st.getColumn(0).getInt();
    if (k == expect) {
      ++expect;
    } else if (k > expect) {
      break;
    }
  }
  return expect - 1;
}

std::vector<IterationRow> LearningStore::iterations(const std::string& run_id) {
  SQLite::Statement st(
      impl_->db,
      "SELECT iteration, J, max_abs_e1_after_Ts, violated, abort_tick, delta_T, theta_T_1, "
      "theta_T_2, theta_T_3, theta_T_4, theta_T_5, theta_T_6, theta_T_7, theta_T_8, theta_T_9, "
      "theta_T_10, theta_T_11, samples, checksum, wall_time_s, commit_time_s, committed_utc, " +
          impl_->trace_rows_column() + " FROM iterations WHERE run_id=? ORDER BY iteration");
  st.bind(1, run_id);
  std::vector<IterationRow> out;
  while (st.executeStep()) {
    IterationRow r;
    IterationFigures& f = r.figures;
    f.iteration = st.getColumn(0).getInt();
    f.J = get_real(st.getColumn(1));
    f.max_abs_e1_after_Ts = get_real(st.getColumn(2));
    f.violated = st.getColumn(3).getInt() != 0;
    f.abort_tick = st.getColumn(4).isNull() ? -1 : st.getColumn(4).getInt();
    f.delta_T = get_real(st.getColumn(5));
    for (int j = 0; j < kRules; ++j) f.theta_T[std::size_t(j)] = get_real(st.getColumn(6 + j));
    r.samples = st.getColumn(17).getInt();
    r.checksum = std::strtoull(st.getColumn(18).getString().c_str(), nullptr, 16);
    r.wall_time_s = get_real(st.getColumn(19));
    r.commit_time_s = get_real(st.getColumn(20));
    r.committed_utc = st.getColumn(21).getString();
    r.trace_rows = st.getColumn(22).getInt64();
    out.push_back(std::move(r));
  }
  return out;
}

double LearningStore::commit_iteration(const std::string& run_id, const IterationFigures& f,
                                       const LearningTrajectory& lt,
                                       const std::vector<TraceRow>& traces, double wall_time_s) {
  impl_->require_writable();
  const auto t0 = Clock::now();
  const auto run = find_run(run_id);
  if (!run) throw std::runtime_error("commit: run '" + run_id + "' is unknown");
  const int k = f.iteration;
  check_commit("commit of iteration " + std::to_string(k) + " of run '" + run_id + "'",
               run->n_ticks, f, lt);
  const std::uint64_t sum = fjm::checksum(lt);

  impl_->prepare_inserts();
  SQLite::Statement& sl = *impl_->ins_learning;
  SQLite::Statement& sb = *impl_->ins_learning_block;
  SQLite::Statement& st = *impl_->ins_trace;
  SQLite::Statement& si = *impl_->ins_iteration;

  SQLite::Transaction tx(impl_->db, SQLite::TransactionBehavior::IMMEDIATE);
  // Declared after tx: on an exception the statements are reset before the rollback.
  ResetOnExit r1{sl}, r2{st}, r3{si}, r4{sb};
  insert_learning(sb, sl, run_id, lt, run->dt);
  insert_traces(st, run_id, k, traces);
  // v3: the learned model state, when the controller has one.
  if (!lt.model.empty()) insert_model_state(impl_->db, run_id, lt);
  // The iteration row last: it is what makes the iteration count as committed.
  si.reset();
  bind_iteration_row(si, run_id, f, lt.samples(), fjm::checksum_hex(sum), wall_time_s);
  si.bind(kIterCommitTime, seconds_since(t0));
  si.bind(kIterCommittedUtc, utc_now_iso());
  si.bind(kIterTraceRows, static_cast<int64_t>(traces.size()));
  si.exec();
  tx.commit();
  return seconds_since(t0);
}

LearningTrajectory LearningStore::load_learning(const std::string& run_id, int iteration,
                                                double dt) {
  const std::string what = "iteration " + std::to_string(iteration) + " of run '" + run_id + "'";
  const auto run = find_run(run_id);
  if (!run) throw std::runtime_error("run '" + run_id + "' is unknown");
  if (dt != run->dt) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "run '%s' was stored with dt = %.17g, not %.17g",
                  run_id.c_str(), run->dt, dt);
    throw std::runtime_error(buf);
  }
  const auto stored = stored_checksum(run_id, iteration);
  if (!stored) throw std::runtime_error(what + " is not committed");
  const int n = run->n_ticks;
  LearningTrajectory lt;
  lt.resize(n);
  lt.iteration = iteration;
  SQLite::Statement st(impl_->db, "SELECT tick, " + joined(learning_columns()) +
                                      " FROM learning WHERE run_id=? AND iteration=? ORDER BY tick");
  st.bind(1, run_id);
  st.bind(2, iteration);
  int expect = 0;
  while (st.executeStep()) {
    const int tick = st.getColumn(0).getInt();
    if (tick != expect || tick > n)
      throw std::runtime_error(what + ": learning samples incomplete (tick " +
                               std::to_string(tick) + " where " + std::to_string(expect) +
                               " was expected, n = " + std::to_string(n) + ")");
    lt.delta[std::size_t(tick)] = get_real(st.getColumn(1));
    double* th = lt.theta_at(tick);
    for (int j = 0; j < kRules; ++j) th[j] = get_real(st.getColumn(2 + j));
    ++expect;
  }
  if (expect != n + 1)
    throw std::runtime_error(what + ": learning samples incomplete (" + std::to_string(expect) +
                             " of " + std::to_string(n + 1) + ")");
  if (impl_->version >= 3) {  // v3: the learned model state, if the run has one
    SQLite::Statement sm(impl_->db, "SELECT idx, value FROM model_state WHERE run_id=? AND "
                                    "iteration=? ORDER BY idx");
    sm.bind(1, run_id);
    sm.bind(2, iteration);
    while (sm.executeStep()) {
      if (sm.getColumn(0).getInt() != int(lt.model.size()))
        throw std::runtime_error(what + ": model state incomplete");
      lt.model.push_back(get_real(sm.getColumn(1)));
    }
  }
  const std::uint64_t sum = fjm::checksum(lt);
  if (sum != *stored)
    throw std::runtime_error(what + ": learning samples do not match the stored checksum (" +
                             fjm::checksum_hex(sum) + " != " + fjm::checksum_hex(*stored) + ")");
  return lt;
}

std::optional<std::uint64_t> LearningStore::stored_checksum(const std::string& run_id,
                                                            int iteration) {
  SQLite::Statement st(impl_->db,
                       "SELECT checksum FROM iterations WHERE run_id=? AND iteration=?");
  st.bind(1, run_id);
  st.bind(2, iteration);
  if (!st.executeStep()) return std::nullopt;
  const std::string hex = st.getColumn(0).getString();
  char* end = nullptr;
  const std::uint64_t v = std::strtoull(hex.c_str(), &end, 16);
  if (hex.size() != 16 || end != hex.c_str() + hex.size())
    throw std::runtime_error("iteration " + std::to_string(iteration) + " of run '" + run_id +
                             "': stored checksum '" + hex + "' is not 16 hex digits");
  return v;
}

std::vector<TraceRow> LearningStore::load_traces(const std::string& run_id, int iteration) {
  SQLite::Statement st(impl_->db, "SELECT " + trace_field_list() +
                                      " FROM traces WHERE run_id=? AND iteration=? ORDER BY tick");
  st.bind(1, run_id);
  st.bind(2, iteration);
  std::vector<TraceRow> out;
  while (st.executeStep()) {
    TraceRow r;
    int index = 0;
    for_each_tracking_field(r, [&](const char*, auto& v) { get_value(st.getColumn(index++), v); });
    out.push_back(r);
  }
  return out;
}

LearningStore::Counts LearningStore::counts(const std::string& run_id) {
  Counts c;
  long long* dst[] = {&c.iterations, &c.learning, &c.traces};
  const char* tables[] = {"iterations", "learning", "traces"};
  for (int i = 0; i < 3; ++i) {
    SQLite::Statement st(impl_->db,
                         std::string("SELECT count(*) FROM ") + tables[i] + " WHERE run_id=?");
    st.bind(1, run_id);
    st.executeStep();
    *dst[i] = st.getColumn(0).getInt64();
  }
  return c;
}

void LearningStore::set_auto_checkpoint(bool on) {
  impl_->require_writable();
  impl_->db.exec(on ? "PRAGMA wal_autocheckpoint=1000" : "PRAGMA wal_autocheckpoint=0");
}

double LearningStore::checkpoint() {
  impl_->require_writable();
  const auto t0 = Clock::now();
  const int rc = sqlite3_wal_checkpoint_v2(impl_->db.getHandle(), nullptr,
                                           SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
  if (rc != SQLITE_OK && rc != SQLITE_BUSY)
    impl_->fail(std::string("checkpoint failed: ") + sqlite3_errstr(rc));
  return seconds_since(t0);
}

std::string LearningStore::integrity_check() {
  SQLite::Statement st(impl_->db, "PRAGMA integrity_check");
  if (!st.executeStep()) return "no answer";
  return st.getColumn(0).getString();
}

std::string LearningStore::utc_now_iso() { return utc_stamp(false); }

std::string LearningStore::software_version() { return "fjm-ailc " FJM_VERSION; }

int LearningStore::schema_version() const { return impl_->version; }

std::optional<int> LearningStore::upgraded_from() const { return impl_->upgraded_from; }

const std::vector<std::string>& learning_columns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c{"delta_hat"};
    for (int j = 1; j <= kRules; ++j) c.push_back("theta_" + std::to_string(j));
    return c;
  }();
  return cols;
}

}  // namespace fjm

// fjm::LearningStore (services/memory): round trips bit for bit, run archiving, refusals,
// read-only use, integrity and all-or-nothing transactions (also under SIGKILL).
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <SQLiteCpp/SQLiteCpp.h>
#include <gtest/gtest.h>

#include "temp_dir.hpp"

#include "fjm/core/learning_trajectory.hpp"
#include "fjm/core/report.hpp"
#include "fjm/store/store.hpp"
#include "fjm/core/tracking_sample.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using TempDir = fjm::testing::TempDir;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  // (memcmp of two empty vectors' null data() is undefined behaviour: UBSan, tests/sanitize.sh)
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

fjm::RunInfo make_run(const std::string& id, int n = 1000, double dt = 0.001) {
  fjm::RunInfo r;
  r.run_id = id;
  r.scenario_name = "synthetic";
  r.method = "M1";
  r.scenario_yaml = "name: synthetic\n# not a real scenario\n";
  r.scenario_hash = "0123456789abcdef";
  r.n_ticks = n;
  r.dt = dt;
  r.iterations_planned = 10;
  return r;
}

// Deterministic learning samples with the awkward doubles: -0.0, whole numbers (which a REAL
// column would store as integers), the smallest subnormal, huge values, 1 ulp above 1.
fjm::LearningTrajectory make_lt(int k, int n) {
  fjm::LearningTrajectory lt;
  lt.resize(n);
  lt.iteration = k;
  for (std::size_t i = 0; i < lt.theta.size(); ++i)
    lt.theta[i] = std::sin(0.37 * double(i) + k) * std::pow(10.0, double(i % 7) - 3.0);
  for (std::size_t i = 0; i < lt.delta.size(); ++i) lt.delta[i] = std::cos(0.11 * double(i) + k);
  lt.theta[0] = -0.0;
  lt.theta[1] = 1.0;
  lt.theta[2] = -3.0;
  lt.theta[3] = std::numeric_limits<double>::denorm_min();
  lt.theta[4] = 1.7e308;
  lt.theta[5] = std::nextafter(1.0, 2.0);
  lt.delta[0] = -0.0;
  lt.delta[1] = 0.0;
  lt.delta[2] = -std::numeric_limits<double>::denorm_min();
  return lt;
}

fjm::IterationFigures make_figures(int k) {
  fjm::IterationFigures f;
  f.iteration = k;
  f.J = 0.1 / (k + 1);
  f.max_abs_e1_after_Ts = -0.0;  // not a real value; checks the sign survives
  f.violated = (k % 2) == 1;
  f.abort_tick = (k % 2) == 1 ? 17 : -1;
  f.delta_T = 2.0;
  for (int j = 0; j < fjm::kRules; ++j) f.theta_T[std::size_t(j)] = std::exp(-j) * (k + 1);
  return f;
}

std::vector<fjm::TraceRow> make_traces(int n, int every) {
  std::vector<fjm::TraceRow> out;
  for (int i = 0; i <= n; i += every) {
    fjm::TraceRow r;
    r.tick = i;
    r.t = i * 0.001;
    r.y_d = std::sin(r.t);
    r.x1 = r.y_d + 1e-3;
    r.e1 = i == 0 ? -0.0 : 1e-3;
    r.e_r = 0.5;
    r.eps1 = r.e1 - r.e_r;
    r.s = -1.0;
    r.lower = i % 3 == 0 ? kNaN : r.y_d - 0.07;
    r.upper = i % 3 == 0 ? kNaN : r.y_d + 0.07;
    r.u = i == n ? kNaN : 3.0;
    r.u_sat = i == n ? kNaN : 3.0;
    out.push_back(r);
  }
  return out;
}

// Every field of FJM_TRACKING_FIELDS, as doubles, in order.
std::vector<double> fields_of(const fjm::TraceRow& r) {
  std::vector<double> v;
  fjm::for_each_tracking_field(r, [&](const char*, auto x) { v.push_back(double(x)); });
  return v;
}

void expect_same_trace(const fjm::TraceRow& a, const fjm::TraceRow& b) {
  EXPECT_EQ(a.tick, b.tick);
  const auto fa = fields_of(a), fb = fields_of(b);
  ASSERT_EQ(fa.size(), std::size_t(fjm::kTrackingFields));
  for (int j = 0; j < fjm::kTrackingFields; ++j) {
    if (std::isnan(fa[j])) {
      EXPECT_TRUE(std::isnan(fb[j])) << "tick " << a.tick << " field " << fjm::kTrackingFieldNames[j];
    } else {
      EXPECT_TRUE(same_bits(fa[j], fb[j])) << "tick " << a.tick << " field " << fjm::kTrackingFieldNames[j];
    }
  }
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

long long count_rows(const std::string& db_path, const std::string& sql) {
  SQLite::Database db(db_path, SQLite::OPEN_READONLY);
  return db.execAndGet(sql).getInt64();
}

}  // namespace

TEST(Store, CreatesSchemaAndMeta) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  { fjm::LearningStore store(path); }
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='application'").getString(),
            "fjm-ailc");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='schema_version'").getString(), "3");
  EXPECT_EQ(db.execAndGet("PRAGMA journal_mode").getString(), "wal");
  for (const char* t : {"meta", "runs", "iterations", "learning", "traces", "model_state"})
    EXPECT_TRUE(db.tableExists(t)) << t;
}

TEST(Store, RoundTripIsBitExact) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 1000;
  const auto lt = make_lt(0, n);
  const auto fig = make_figures(0);
  const auto traces = make_traces(n, 10);
  {
    fjm::LearningStore store(path);
    store.create_run(make_run("r1", n));
    EXPECT_FALSE(store.find_run("nope"));
    const double secs = store.commit_iteration("r1", fig, lt, traces, 1.25);
    EXPECT_GT(secs, 0.0);
  }
  fjm::LearningStore store(path);  // reopened: everything comes from the file
  const auto run = store.find_run("r1");
  ASSERT_TRUE(run);
  const auto want = make_run("r1", n);
  EXPECT_EQ(run->scenario_name, want.scenario_name);
  EXPECT_EQ(run->method, want.method);
  EXPECT_EQ(run->scenario_yaml, want.scenario_yaml);
  EXPECT_EQ(run->scenario_hash, want.scenario_hash);
  EXPECT_EQ(run->n_ticks, n);
  EXPECT_TRUE(same_bits(run->dt, want.dt));
  EXPECT_EQ(run->iterations_planned, 10);
  EXPECT_EQ(run->created_utc.size(), 24u) << run->created_utc;  // 2024-05-01T12:34:56.789Z
  EXPECT_FALSE(run->archived_from);

  const auto loaded = store.load_learning("r1", 0, 0.001);
  EXPECT_EQ(loaded.iteration, 0);
  EXPECT_EQ(loaded.n, n);
  EXPECT_TRUE(same_bits(loaded.theta, lt.theta));
  EXPECT_TRUE(same_bits(loaded.delta, lt.delta));
  EXPECT_TRUE(std::signbit(loaded.theta[0]));  // -0.0 survived
  EXPECT_TRUE(std::signbit(loaded.delta[0]));

  const auto rows = store.iterations("r1");
  ASSERT_EQ(rows.size(), 1u);
  const auto& f = rows[0].figures;
  EXPECT_EQ(f.iteration, 0);
  EXPECT_TRUE(same_bits(f.J, fig.J));
  EXPECT_TRUE(same_bits(f.max_abs_e1_after_Ts, fig.max_abs_e1_after_Ts));
  EXPECT_EQ(f.violated, fig.violated);
  EXPECT_EQ(f.abort_tick, -1);
  EXPECT_TRUE(same_bits(f.delta_T, fig.delta_T));
  EXPECT_EQ(std::memcmp(f.theta_T.data(), fig.theta_T.data(), sizeof f.theta_T), 0);
  EXPECT_EQ(rows[0].samples, n + 1);
  EXPECT_EQ(rows[0].checksum, fjm::checksum(lt));
  EXPECT_EQ(store.stored_checksum("r1", 0), fjm::checksum(lt));
  EXPECT_FALSE(store.stored_checksum("r1", 1));
  EXPECT_TRUE(same_bits(rows[0].wall_time_s, 1.25));
  EXPECT_GT(rows[0].commit_time_s, 0.0);
  EXPECT_EQ(rows[0].trace_rows, (long long)traces.size());
  EXPECT_EQ(run->created_by, fjm::LearningStore::software_version());
  EXPECT_EQ(fjm::LearningStore::software_version().rfind("fjm-ailc ", 0), 0u);

  const auto back = store.load_traces("r1", 0);
  ASSERT_EQ(back.size(), traces.size());
  for (std::size_t i = 0; i < back.size(); ++i) expect_same_trace(traces[i], back[i]);
  EXPECT_TRUE(std::signbit(back[0].e1));
  // NaN is stored as NULL.
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM traces WHERE lower IS NULL"),
            (n / 10) / 3 + 1);
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM traces WHERE u IS NULL"), 1);
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM learning WHERE typeof(theta_2) != 'real'"), 0);
  // The t column is tick * dt.
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM learning WHERE t != tick * 0.001"), 0);
}

TEST(Store, AbortedIterationFigures) {
  TempDir dir;
  fjm::LearningStore store(dir.file("m.db"));
  store.create_run(make_run("r", 50));
  store.commit_iteration("r", make_figures(0), make_lt(0, 50), {}, 0);
  store.commit_iteration("r", make_figures(1), make_lt(1, 50), {}, 0);
  const auto rows = store.iterations("r");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].figures.abort_tick, 17);
  EXPECT_TRUE(rows[1].figures.violated);
  EXPECT_FALSE(rows[0].figures.violated);
}

TEST(Store, LastCommittedWithGaps) {
  TempDir dir;
  fjm::LearningStore store(dir.file("m.db"));
  const int n = 20;
  store.create_run(make_run("a", n));
  store.create_run(make_run("b", n));
  EXPECT_EQ(store.last_committed("a"), -1);
  EXPECT_EQ(store.last_committed("unknown"), -1);
  for (int k : {0, 1, 3, 4}) store.commit_iteration("a", make_figures(k), make_lt(k, n), {}, 0);
  EXPECT_EQ(store.last_committed("a"), 1);
  store.commit_iteration("a", make_figures(2), make_lt(2, n), {}, 0);
  EXPECT_EQ(store.last_committed("a"), 4);
  store.commit_iteration("b", make_figures(1), make_lt(1, n), {}, 0);
  EXPECT_EQ(store.last_committed("b"), -1);  // 0 missing
  EXPECT_EQ(store.iterations("a").size(), 5u);
}

TEST(Store, ArchiveRunKeepsEveryRow) {
  TempDir dir;
  fjm::LearningStore store(dir.file("m.db"));
  const int n = 100;
  store.create_run(make_run("r", n));
  store.create_run(make_run("other", n));
  for (int k = 0; k < 3; ++k)
    store.commit_iteration("r", make_figures(k), make_lt(k, n), make_traces(n, 7), 0);
  store.commit_iteration("other", make_figures(0), make_lt(0, n), make_traces(n, 7), 0);
  const auto before = store.counts("r");
  const auto other_before = store.counts("other");
  EXPECT_EQ(before.iterations, 3);
  EXPECT_EQ(before.learning, 3 * (n + 1));

  const std::string a1 = store.archive_run("r");
  EXPECT_EQ(a1.rfind("r@archived-", 0), 0u) << a1;
  EXPECT_FALSE(store.find_run("r"));
  const auto arch = store.find_run(a1);
  ASSERT_TRUE(arch);
  EXPECT_EQ(arch->archived_from, std::optional<std::string>("r"));
  const auto after = store.counts(a1);
  EXPECT_EQ(after.iterations, before.iterations);
  EXPECT_EQ(after.learning, before.learning);
  EXPECT_EQ(after.traces, before.traces);
  const auto gone = store.counts("r");
  EXPECT_EQ(gone.iterations + gone.learning + gone.traces, 0);
  EXPECT_EQ(store.last_committed(a1), 2);
  const auto lt = store.load_learning(a1, 2, 0.001);
  EXPECT_TRUE(same_bits(lt.theta, make_lt(2, n).theta));
  // Other runs untouched.
  const auto other_after = store.counts("other");
  EXPECT_EQ(other_after.learning, other_before.learning);
  EXPECT_EQ(other_after.traces, other_before.traces);

  // The id is free again; a second archive within the same millisecond still gets its own id.
  store.create_run(make_run("r", n));
  store.commit_iteration("r", make_figures(0), make_lt(0, n), {}, 0);
  const std::string a2 = store.archive_run("r");
  store.create_run(make_run("r", n));
  const std::string a3 = store.archive_run("r");
  EXPECT_NE(a1, a2);
  EXPECT_NE(a2, a3);
  EXPECT_EQ(store.runs().size(), 4u);  // other + three archives
  EXPECT_THROW(store.archive_run("r"), std::runtime_error);
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST(Store, RefusesAForeignSqliteFile) {
  TempDir dir;
  const std::string path = dir.file("foreign.db");
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db.exec("CREATE TABLE foo(x); INSERT INTO foo VALUES(1)");
  }
  const std::string bytes = read_bytes(path);
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path); }),
            path + ": not an fjm-ailc database (no meta table)");
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path, true); }),
            path + ": not an fjm-ailc database (no meta table)");
  EXPECT_EQ(read_bytes(path), bytes);  // untouched (no WAL switch either)

  // A meta table of someone else.
  const std::string path2 = dir.file("other_app.db");
  {
    SQLite::Database db(path2, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db.exec("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
            "INSERT INTO meta VALUES('application', 'photos')");
  }
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path2); }),
            path2 + ": not an fjm-ailc database (application 'photos')");

  // Not SQLite at all.
  const std::string path3 = dir.file("text.db");
  std::ofstream(path3) << "this is not a database, it is a text file of some length\n"
                       << std::string(600, 'x');
  const std::string text = read_bytes(path3);
  const std::string msg = message_of([&] { fjm::LearningStore s(path3); });
  EXPECT_EQ(msg.rfind(path3 + ": not an SQLite database", 0), 0u) << msg;
  EXPECT_EQ(read_bytes(path3), text);
}

TEST(Store, RefusesANewerSchemaVersion) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  { fjm::LearningStore store(path); }
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("UPDATE meta SET value='4' WHERE key='schema_version'");
  }
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path); }),
            path + ": schema version 4 is newer than this fjm-ailc (3)");
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path, true); }),
            path + ": schema version 4 is newer than this fjm-ailc (3)");
}

TEST(Store, ReadOnlyNeverModifiesTheFile) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 200;
  {
    fjm::LearningStore store(path);
    store.create_run(make_run("r", n));
    store.commit_iteration("r", make_figures(0), make_lt(0, n), make_traces(n, 5), 0);
  }  // last connection closed: WAL checkpointed into the file
  const std::string bytes = read_bytes(path);
  struct stat st0 {};
  ASSERT_EQ(stat(path.c_str(), &st0), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // an mtime change would show
  {
    fjm::LearningStore ro(path, true);
    EXPECT_TRUE(ro.read_only());
    ASSERT_TRUE(ro.find_run("r"));
    EXPECT_EQ(ro.last_committed("r"), 0);
    EXPECT_TRUE(same_bits(ro.load_learning("r", 0, 0.001).theta, make_lt(0, n).theta));
    EXPECT_EQ(ro.integrity_check(), "ok");
    EXPECT_THROW(ro.create_run(make_run("s", n)), std::runtime_error);
    EXPECT_THROW(ro.commit_iteration("r", make_figures(1), make_lt(1, n), {}, 0),
                 std::runtime_error);
    EXPECT_THROW(ro.archive_run("r"), std::runtime_error);
    EXPECT_EQ(message_of([&] { ro.create_run(make_run("s", n)); }), path + ": opened read-only");
  }
  struct stat st1 {};
  ASSERT_EQ(stat(path.c_str(), &st1), 0);
  EXPECT_EQ(read_bytes(path), bytes);
  EXPECT_EQ(st0.st_mtim.tv_sec, st1.st_mtim.tv_sec);
  EXPECT_EQ(st0.st_mtim.tv_nsec, st1.st_mtim.tv_nsec);
  EXPECT_EQ(st0.st_size, st1.st_size);

  // Read-only never creates a file.
  const std::string missing = dir.file("missing.db");
  const std::string msg = message_of([&] { fjm::LearningStore s(missing, true); });
  EXPECT_EQ(msg.rfind(missing + ": cannot open", 0), 0u) << msg;
  EXPECT_FALSE(fs::exists(missing));
}

TEST(Store, ReadOnlyWhileAWriterIsOpen) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 50;
  fjm::LearningStore rw(path);
  rw.create_run(make_run("r", n));
  rw.commit_iteration("r", make_figures(0), make_lt(0, n), {}, 0);
  fjm::LearningStore ro(path, true);  // WAL: readers and the writer side by side
  EXPECT_EQ(ro.last_committed("r"), 0);
  rw.commit_iteration("r", make_figures(1), make_lt(1, n), {}, 0);
  EXPECT_EQ(ro.last_committed("r"), 1);
}

TEST(Store, IntegrityCheckAfterCommits) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 2000;
  {
    fjm::LearningStore store(path);
    store.create_run(make_run("r", n));
    for (int k = 0; k < 5; ++k)
      store.commit_iteration("r", make_figures(k), make_lt(k, n), make_traces(n, 10), 0);
    EXPECT_EQ(store.integrity_check(), "ok");
  }
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM learning").getInt64(), 5 * (n + 1));
}

TEST(Store, AFailedTransactionLeavesNothing) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 300;
  fjm::LearningStore store(path);
  store.create_run(make_run("r", n));
  store.commit_iteration("r", make_figures(0), make_lt(0, n), make_traces(n, 3), 0);
  const auto c0 = store.counts("r");

  // The same iteration again: the first learning row already conflicts.
  EXPECT_THROW(store.commit_iteration("r", make_figures(0), make_lt(0, n), make_traces(n, 3), 0),
               std::exception);
  auto c = store.counts("r");
  EXPECT_EQ(c.iterations, c0.iterations);
  EXPECT_EQ(c.learning, c0.learning);
  EXPECT_EQ(c.traces, c0.traces);

  // Iteration 1 failing at its very end (a duplicate trace tick, after all learning rows).
  auto bad = make_traces(n, 3);
  bad.push_back(bad.back());
  EXPECT_THROW(store.commit_iteration("r", make_figures(1), make_lt(1, n), bad, 0),
               std::exception);
  c = store.counts("r");
  EXPECT_EQ(c.iterations, c0.iterations);
  EXPECT_EQ(c.learning, c0.learning);
  EXPECT_EQ(c.traces, c0.traces);
  EXPECT_EQ(store.last_committed("r"), 0);
  EXPECT_FALSE(store.stored_checksum("r", 1));

  // The store is still usable and the proper commit goes through.
  store.commit_iteration("r", make_figures(1), make_lt(1, n), make_traces(n, 3), 0);
  EXPECT_EQ(store.last_committed("r"), 1);
  EXPECT_EQ(store.counts("r").learning, 2 * (n + 1));
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST(Store, RejectsInconsistentCommits) {
  TempDir dir;
  fjm::LearningStore store(dir.file("m.db"));
  const int n = 40;
  store.create_run(make_run("r", n));
  EXPECT_THROW(store.create_run(make_run("r", n)), std::runtime_error);
  EXPECT_THROW(store.create_run(make_run("", n)), std::invalid_argument);
  EXPECT_THROW(store.commit_iteration("nope", make_figures(0), make_lt(0, n), {}, 0),
               std::runtime_error);
  EXPECT_THROW(store.commit_iteration("r", make_figures(0), make_lt(0, n + 1), {}, 0),
               std::invalid_argument);
  EXPECT_THROW(store.commit_iteration("r", make_figures(1), make_lt(0, n), {}, 0),
               std::invalid_argument);
  auto lt = make_lt(0, n);
  lt.theta[7] = kNaN;
  EXPECT_THROW(store.commit_iteration("r", make_figures(0), lt, {}, 0), std::invalid_argument);
  const auto c = store.counts("r");
  EXPECT_EQ(c.iterations + c.learning + c.traces, 0);
}

TEST(Store, LoadLearningDetectsMissingAndDamagedSamples) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 60;
  fjm::LearningStore store(path);
  store.create_run(make_run("r", n));
  for (int k = 0; k < 3; ++k) store.commit_iteration("r", make_figures(k), make_lt(k, n), {}, 0);
  EXPECT_THROW(store.load_learning("r", 3, 0.001), std::runtime_error);     // not committed
  EXPECT_THROW(store.load_learning("x", 0, 0.001), std::runtime_error);     // unknown run
  EXPECT_THROW(store.load_learning("r", 0, 0.002), std::runtime_error);     // other dt
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("DELETE FROM learning WHERE iteration=1 AND tick=30");
    db.exec("UPDATE learning SET theta_5 = theta_5 * 2 + 1 WHERE iteration=2 AND tick=10");
  }
  const std::string m1 = message_of([&] { store.load_learning("r", 1, 0.001); });
  EXPECT_NE(m1.find("incomplete"), std::string::npos) << m1;
  const std::string m2 = message_of([&] { store.load_learning("r", 2, 0.001); });
  EXPECT_NE(m2.find("checksum"), std::string::npos) << m2;
  EXPECT_NO_THROW(store.load_learning("r", 0, 0.001));
}

// SIGKILL a process in the middle of its commits, again and again: every iteration is either
// fully there (all n + 1 learning rows, its trace) or not at all.
TEST(Store, SigkillNeverLeavesAPartialIteration) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 30000;
  {
    fjm::LearningStore store(path);
    store.create_run(make_run("r", n));
  }
  // Kill at varied points; go on until at least two iterations made it (a loaded machine commits
  // slowly), at most 30 rounds.
  const int delays_ms[] = {5, 40, 90, 150, 23, 61, 120, 210, 75, 300};
  int last_seen = -1;
  for (int round = 0; round < 30 && (round < 6 || last_seen < 1); ++round) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        fjm::LearningStore store(path);
        for (int k = store.last_committed("r") + 1;; ++k)
          store.commit_iteration("r", make_figures(k), make_lt(k, n), make_traces(n, 10), 0);
      } catch (...) {
      }
      _exit(3);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delays_ms[round % 10] + 30 * round));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status)) << "the child ended on its own: " << status;

    fjm::LearningStore store(path);
    EXPECT_EQ(store.integrity_check(), "ok");
    const auto rows = store.iterations("r");
    const int last = store.last_committed("r");
    EXPECT_EQ(int(rows.size()), last + 1);
    const auto c = store.counts("r");
    EXPECT_EQ(c.learning, (last + 1) * (long long)(n + 1)) << "round " << round;
    EXPECT_EQ(c.traces, (last + 1) * (long long)(n / 10 + 1)) << "round " << round;
    if (last >= 0) {
      EXPECT_TRUE(same_bits(store.load_learning("r", last, 0.001).theta, make_lt(last, n).theta));
    }
    EXPECT_GE(last, last_seen);
    last_seen = last;
  }
  fjm::LearningStore store(path);
  EXPECT_GE(store.last_committed("r"), 1) << "the commits were too slow to test anything";
}

// Not a pass/fail benchmark: prints the commit time of a 30001-tick iteration (30001 learning
// rows, 3001 trace rows) for both synchronous modes, with SQLite's automatic checkpoints and with
// the deferred ones fjm-memory uses; fails only if it is absurdly slow.
TEST(Store, CommitTimeOfA30001TickIteration) {
  TempDir dir;
  const int n = 30000;
  const auto traces = make_traces(n, 10);
  for (auto mode : {fjm::Durability::Full, fjm::Durability::Normal}) {
    for (bool deferred : {false, true}) {
      const char* sync = mode == fjm::Durability::Full ? "FULL" : "NORMAL";
      const std::string path = dir.file(std::string(sync) + (deferred ? "_d.db" : "_a.db"));
      fjm::LearningStore store(path, false, mode);
      if (deferred) store.set_auto_checkpoint(false);
      store.create_run(make_run("r", n, 1e-4));
      std::vector<double> times, cpu, checkpoints;
      for (int k = 0; k < 8; ++k) {
        const auto lt = make_lt(k, n);
        const double c0 = thread_cpu_s();
        times.push_back(store.commit_iteration("r", make_figures(k), lt, traces, 0));
        cpu.push_back(thread_cpu_s() - c0);
        if (deferred) checkpoints.push_back(store.checkpoint());
      }
      const auto t0 = std::chrono::steady_clock::now();
      const auto lt = store.load_learning("r", 7, 1e-4);
      const double load_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      auto median = [](std::vector<double> v) {
        if (v.empty()) return 0.0;
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
      };
      char extra[64] = "";
      if (deferred)
        std::snprintf(extra, sizeof extra, ", then checkpoint median %.1f ms",
                      median(checkpoints) * 1e3);
      std::printf("[ timing ] synchronous=%-6s %s checkpoints: commit median %.1f ms "
                  "(cpu %.1f ms), max %.1f ms%s; load_learning %.1f ms\n",
                  sync, deferred ? "deferred" : "auto    ", median(times) * 1e3,
                  median(cpu) * 1e3, *std::max_element(times.begin(), times.end()) * 1e3, extra,
                  load_ms);
      EXPECT_LT(median(times), 2.0);
      EXPECT_EQ(lt.samples(), std::size_t(n + 1));
      EXPECT_EQ(store.integrity_check(), "ok");
    }
  }
}

// ---- schema version 2 and the upgrade of version-1 files ------------------------------------

namespace {

const std::string kFixtureDir = FJM_FIXTURE_DIR;  // tests/fixtures/history_v1

// A copy of the version-1 fixture in dir (the fixture itself is never opened read-write).
std::string fixture_copy(const TempDir& dir) {
  const std::string p = dir.file("history_v1.db");
  fs::copy_file(kFixtureDir + "/history_v1.db", p);
  return p;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string meta_value(const std::string& path, const std::string& key) {
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  SQLite::Statement st(db, "SELECT value FROM meta WHERE key=?");
  st.bind(1, key);
  return st.executeStep() ? st.getColumn(0).getString() : "(none)";
}

// "name type" of every column of a table, in order.
std::vector<std::string> columns_of(const std::string& path, const std::string& table) {
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  SQLite::Statement st(db, "SELECT name, type FROM pragma_table_info(?)");
  st.bind(1, table);
  std::vector<std::string> out;
  while (st.executeStep()) out.push_back(st.getColumn(0).getString() + " " + st.getColumn(1).getString());
  return out;
}

bool has_column(const std::string& path, const std::string& table, const std::string& col) {
  for (const auto& c : columns_of(path, table))
    if (c.substr(0, c.find(' ')) == col) return true;
  return false;
}

// Everything a reader gets from a store: per run the info, the iteration rows, every learning
// trajectory (load_learning checks the stored checksum) and every trace row.
struct Snapshot {
  std::vector<fjm::RunInfo> runs;
  std::map<std::string, std::vector<fjm::IterationRow>> rows;
  std::map<std::pair<std::string, int>, fjm::LearningTrajectory> learning;
  std::map<std::pair<std::string, int>, std::vector<fjm::TraceRow>> traces;
};

Snapshot snapshot(fjm::LearningStore& st) {
  Snapshot s;
  s.runs = st.runs();
  for (const auto& r : s.runs) {
    s.rows[r.run_id] = st.iterations(r.run_id);
    for (const auto& it : s.rows[r.run_id]) {
      const int k = it.figures.iteration;
      s.learning[{r.run_id, k}] = st.load_learning(r.run_id, k, r.dt);
      s.traces[{r.run_id, k}] = st.load_traces(r.run_id, k);
    }
  }
  return s;
}

void expect_same(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].run_id, b.runs[i].run_id);
    EXPECT_EQ(a.runs[i].scenario_yaml, b.runs[i].scenario_yaml);
    EXPECT_EQ(a.runs[i].scenario_hash, b.runs[i].scenario_hash);
    EXPECT_EQ(a.runs[i].created_utc, b.runs[i].created_utc);
    EXPECT_EQ(a.runs[i].archived_from, b.runs[i].archived_from);
    EXPECT_EQ(a.runs[i].created_by, b.runs[i].created_by);
  }
  for (const auto& [id, rows] : a.rows) {
    const auto& other = b.rows.at(id);
    ASSERT_EQ(rows.size(), other.size()) << id;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(fjm::figures_to_json(rows[i].figures), fjm::figures_to_json(other[i].figures));
      EXPECT_EQ(rows[i].checksum, other[i].checksum);
      EXPECT_EQ(rows[i].samples, other[i].samples);
      EXPECT_EQ(rows[i].trace_rows, other[i].trace_rows);
      EXPECT_EQ(rows[i].committed_utc, other[i].committed_utc);
    }
  }
  ASSERT_EQ(a.learning.size(), b.learning.size());
  for (const auto& [key, lt] : a.learning) {
    EXPECT_TRUE(same_bits(lt.theta, b.learning.at(key).theta)) << key.first << " " << key.second;
    EXPECT_TRUE(same_bits(lt.delta, b.learning.at(key).delta)) << key.first << " " << key.second;
    EXPECT_TRUE(same_bits(lt.model, b.learning.at(key).model)) << key.first << " " << key.second;
  }
  for (const auto& [key, tr] : a.traces) {
    const auto& other = b.traces.at(key);
    ASSERT_EQ(tr.size(), other.size());
    for (std::size_t i = 0; i < tr.size(); ++i) expect_same_trace(tr[i], other[i]);
  }
}

}  // namespace

TEST(StoreSchema, TracesColumnsAreTheTrackingFields) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  { fjm::LearningStore store(path); }
  const auto cols = columns_of(path, "traces");
  ASSERT_EQ(cols.size(), std::size_t(2 + fjm::kTrackingFields));
  EXPECT_EQ(cols[0], "run_id TEXT");
  EXPECT_EQ(cols[1], "iteration INTEGER");
  for (int j = 0; j < fjm::kTrackingFields; ++j) {
    const std::string name = fjm::kTrackingFieldNames[j];
    // tick is INTEGER; the doubles have no declared type (bit-exact storage).
    EXPECT_EQ(cols[std::size_t(2 + j)], name + (name == "tick" ? " INTEGER" : " ")) << j;
  }
  const auto lcols = columns_of(path, "learning");
  ASSERT_EQ(lcols.size(), 4 + fjm::learning_columns().size());
  for (std::size_t j = 0; j < fjm::learning_columns().size(); ++j)
    EXPECT_EQ(lcols[4 + j], fjm::learning_columns()[j] + " ");
  EXPECT_EQ(fjm::learning_columns().front(), "delta_hat");
  EXPECT_EQ(fjm::learning_columns().back(), "theta_11");
}

TEST(StoreSchema, TheFixtureIsVersion1) {
  TempDir dir;  // a copy: a reader of a WAL file creates -shm next to it
  const std::string p = fixture_copy(dir);
  EXPECT_EQ(meta_value(p, "schema_version"), "1");
  EXPECT_FALSE(has_column(p, "iterations", "trace_rows"));
  EXPECT_FALSE(has_column(p, "runs", "created_by"));
}

TEST(StoreSchema, ReadOnlyReadsAVersion1FileAsItIs) {
  TempDir dir;
  const std::string path = fixture_copy(dir);
  const std::string bytes = read_bytes(path);
  {
    fjm::LearningStore store(path, true);
    EXPECT_EQ(store.schema_version(), 1);
    EXPECT_FALSE(store.upgraded_from());
    const auto snap = snapshot(store);
    ASSERT_EQ(snap.runs.size(), 3u);
    for (const auto& r : snap.runs) EXPECT_FALSE(r.created_by) << r.run_id;
    // trace_rows is counted from the traces table.
    for (const auto& [id, rows] : snap.rows)
      for (const auto& row : rows)
        EXPECT_EQ(row.trace_rows,
                  (long long)snap.traces.at({id, row.figures.iteration}).size());
    EXPECT_EQ(snap.rows.at("fixture").size(), 3u);
    EXPECT_EQ(snap.traces.at({"fixture", 0}).size(), 51u);
    EXPECT_EQ(store.integrity_check(), "ok");
  }
  EXPECT_EQ(read_bytes(path), bytes);
  EXPECT_EQ(meta_value(path, "schema_version"), "1");
}

TEST(StoreSchema, OpeningAVersion1FileReadWriteUpgradesIt) {
  TempDir dir;
  const std::string path = fixture_copy(dir);
  Snapshot before;
  {
    fjm::LearningStore ro(path, true);
    before = snapshot(ro);
  }
  {
    fjm::LearningStore store(path);
    EXPECT_EQ(store.upgraded_from(), 1);
    EXPECT_EQ(store.schema_version(), 3);
    const auto after = snapshot(store);
    expect_same(before, after);  // every run, iteration, learning sample and trace row
    EXPECT_EQ(store.integrity_check(), "ok");
    // The figures are those the controller printed (fixture.jsonl == fjm-sim --json).
    for (const auto& [run, file] : {std::pair<std::string, std::string>{"fixture", "fixture.jsonl"},
                                    {"fixture-abort", "fixture-abort.jsonl"}}) {
      const auto want = lines_of(kFixtureDir + "/" + file);
      const auto rows = store.iterations(run);
      ASSERT_EQ(rows.size(), want.size()) << run;
      for (std::size_t i = 0; i < rows.size(); ++i)
        EXPECT_EQ(fjm::figures_to_json(rows[i].figures), want[i]) << run << " " << i;
    }
    // The new columns: trace_rows counted, created_by NULL for the runs made before v2.
    for (const auto& r : store.runs()) EXPECT_FALSE(r.created_by) << r.run_id;
    EXPECT_EQ(count_rows(path, "SELECT count(*) FROM iterations WHERE trace_rows IS NULL OR "
                               "trace_rows != (SELECT count(*) FROM traces t WHERE t.run_id = "
                               "iterations.run_id AND t.iteration = iterations.iteration)"),
              0);
    EXPECT_EQ(count_rows(path, "SELECT sum(trace_rows) FROM iterations"),
              count_rows(path, "SELECT count(*) FROM traces"));
    // The upgraded file takes new runs and iterations like a new one.
    store.create_run(make_run("after", 100));
    store.commit_iteration("after", make_figures(0), make_lt(0, 100), make_traces(100, 10), 0.5);
    EXPECT_EQ(store.iterations("after").at(0).trace_rows, 11);
    EXPECT_EQ(store.find_run("after")->created_by, fjm::LearningStore::software_version());
  }
  EXPECT_EQ(meta_value(path, "schema_version"), "3");
  EXPECT_NE(meta_value(path, "upgraded_from_1").find(fjm::LearningStore::software_version()),
            std::string::npos);
  // The same columns, in the same order, as a file created by version 3.
  const std::string fresh = dir.file("fresh.db");
  { fjm::LearningStore s(fresh); }
  for (const char* t : {"meta", "runs", "iterations", "learning", "traces", "model_state"})
    EXPECT_EQ(columns_of(path, t), columns_of(fresh, t)) << t;
  // A second open does nothing.
  const std::string note = meta_value(path, "upgraded_from_1");
  {
    fjm::LearningStore again(path);
    EXPECT_FALSE(again.upgraded_from());
    EXPECT_EQ(again.schema_version(), 3);
    EXPECT_EQ(again.integrity_check(), "ok");
  }
  EXPECT_EQ(meta_value(path, "upgraded_from_1"), note);
}

// A fault in the middle of the upgrade (a trigger that aborts the trace_rows fill, after the
// first ALTER TABLE) or at its last step (the schema_version row): the file stays version 1,
// byte for byte, and upgrades once the fault is gone.
TEST(StoreSchema, AFailedUpgradeLeavesVersion1) {
  for (const char* table : {"iterations", "meta"}) {
    SCOPED_TRACE(table);
    TempDir dir;
    const std::string path = fixture_copy(dir);
    {
      SQLite::Database db(path, SQLite::OPEN_READWRITE);
      db.exec(std::string("CREATE TRIGGER fault BEFORE UPDATE ON ") + table +
              " BEGIN SELECT RAISE(ABORT, 'injected fault'); END");
    }
    const std::string bytes = read_bytes(path);
    const std::string msg = message_of([&] { fjm::LearningStore s(path); });
    EXPECT_EQ(msg.rfind(path + ": upgrade from schema version 1 to 3 failed, the file is "
                               "unchanged (still version 1): ", 0), 0u) << msg;
    EXPECT_NE(msg.find("injected fault"), std::string::npos) << msg;
    EXPECT_EQ(read_bytes(path), bytes);
    EXPECT_FALSE(fs::exists(path + "-wal") && fs::file_size(path + "-wal") > 0);
    EXPECT_EQ(meta_value(path, "schema_version"), "1");
    EXPECT_FALSE(has_column(path, "iterations", "trace_rows"));
    EXPECT_FALSE(has_column(path, "runs", "created_by"));
    {
      fjm::LearningStore ro(path, true);  // still readable as version 1
      EXPECT_EQ(ro.schema_version(), 1);
      EXPECT_EQ(ro.integrity_check(), "ok");
      EXPECT_EQ(ro.iterations("fixture").size(), 3u);
    }
    {
      SQLite::Database db(path, SQLite::OPEN_READWRITE);
      db.exec("DROP TRIGGER fault");
    }
    fjm::LearningStore store(path);
    EXPECT_EQ(store.upgraded_from(), 1);
    EXPECT_EQ(store.iterations("fixture").size(), 3u);
  }
}

// A version-1 file the process may not write: the upgrade fails, the file is untouched.
TEST(StoreSchema, AReadOnlyVersion1FileIsNotUpgraded) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes read-only files";
  TempDir dir;
  const std::string path = fixture_copy(dir);
  ::chmod(path.c_str(), 0444);
  const std::string bytes = read_bytes(path);
  const std::string msg = message_of([&] { fjm::LearningStore s(path); });
  EXPECT_NE(msg.find("still version 1"), std::string::npos) << msg;
  EXPECT_EQ(read_bytes(path), bytes);
}

// --- the file is checked at open ------------------------------------------

namespace {

// A closed history of `iterations` iterations of n ticks (a few MB for n = 2000).
void make_history(const std::string& path, int n, int iterations) {
  fjm::LearningStore store(path);
  store.create_run(make_run("r", n));
  for (int k = 0; k < iterations; ++k)
    store.commit_iteration("r", make_figures(k), make_lt(k, n), make_traces(n, 10), 0);
}

// Overwrites `blocks` runs of 64 pseudo-random bytes at pseudo-random offsets (seeded).
void scribble(const std::string& path, unsigned seed, int blocks = 8) {
  std::string bytes = read_bytes(path);
  std::uint64_t x = 0x9e3779b97f4a7c15ull * (seed + 1);
  auto next = [&] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  for (int b = 0; b < blocks; ++b) {
    const std::size_t at = std::size_t(next() % (bytes.size() - 64));
    for (int j = 0; j < 64; ++j) bytes[at + std::size_t(j)] = char(next() & 0xff);
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::string integrity_of(const std::string& path) {
  try {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    return db.execAndGet("PRAGMA integrity_check").getString();
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

// One damaged page in the learning table: refused at open (read-write and read-only), with the
// quick_check's first finding, the file not written (not even the journal mode).
TEST(StoreOpenCheck, RefusesADamagedFileAndDoesNotWriteIt) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  make_history(path, 2000, 3);
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("PRAGMA journal_mode=DELETE");  // the header then says rollback journal
  }
  // Page 9 (a leaf of learning, well inside the file; page 8 is the root of the empty
  // model_state table since version 3): its cell pointers scribbled.
  std::string bytes = read_bytes(path);
  const std::size_t page = 4096;
  ASSERT_GT(bytes.size(), 20 * page);
  for (std::size_t j = 8; j < 200; ++j) bytes[8 * page + j] = char(0x5a ^ j);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  ASSERT_NE(integrity_of(path), "ok");
  for (bool ro : {false, true}) {
    SCOPED_TRACE(ro ? "read-only" : "read-write");
    try {
      fjm::LearningStore s(path, ro);
      ADD_FAILURE() << "a damaged file was opened";
    } catch (const fjm::StoreOpenError& e) {
      EXPECT_EQ(e.kind(), fjm::StoreOpenError::NotDatabase);
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(path + ": damaged", 0), 0u) << m;
      EXPECT_NE(m.find("was not written"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;  // one line
    }
    EXPECT_EQ(read_bytes(path), bytes);  // untouched: no WAL switch, no write
    EXPECT_FALSE(fs::exists(path + "-wal"));
  }
}

// Random damage: 8 x 64 random bytes overwritten, then the memory opens the file and
// writes a run. Every seed: the open refuses the file (and leaves its bytes as they were), or the
// file was not damaged where it matters and stays intact after a new run is written into it.
TEST(StoreOpenCheck, RandomDamageIsRefusedOrHarmless) {
  TempDir dir;
  const std::string clean = dir.file("clean.db");
  make_history(clean, 2000, 4);
  const std::string clean_bytes = read_bytes(clean);
  int refused = 0, opened = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::string path = dir.file("d" + std::to_string(seed) + ".db");
    std::ofstream(path, std::ios::binary) << clean_bytes;
    scribble(path, seed);
    const std::string damaged = read_bytes(path);
    bool ok = false;
    try {
      fjm::LearningStore s(path);
      ok = true;
      s.create_run(make_run("new", 50));
      s.commit_iteration("new", make_figures(0), make_lt(0, 50), make_traces(50, 10), 0);
    } catch (const fjm::StoreOpenError& e) {
      ++refused;
      if (refused <= 3) std::printf("%s\n", e.what());
      EXPECT_EQ(read_bytes(path), damaged) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      continue;
    } catch (const std::exception& e) {
      // Opened, then a query met damage that the quick check does not see (a record's content):
      // the write failed, SQLite rolled it back.
      ADD_FAILURE() << "opened, then failed: " << e.what();
    }
    if (ok) {
      ++opened;
      EXPECT_EQ(integrity_of(path), "ok");
    }
  }
  std::printf("8 x 64 random bytes, 40 seeds: %d refused at open, %d opened (intact)\n", refused,
              opened);
  EXPECT_GT(refused, 0);
}

// A valid file in a directory the process cannot write (a WAL file needs FILE-wal and FILE-shm
// next to it): said so, not "not an SQLite database". Run as an unprivileged user (root writes
// anywhere): a child process drops to nobody.
TEST(StoreOpenCheck, ValidFileInAReadOnlyDirectoryIsSaidSo) {
  TempDir dir;
  const std::string sub = dir.file("ro");
  fs::create_directory(sub);
  const std::string path = sub + "/m.db";
  make_history(path, 100, 1);
  const bool root = geteuid() == 0;
  if (root) {
    ASSERT_EQ(chown(dir.path().c_str(), 65534, 65534), 0);
    ASSERT_EQ(chown(sub.c_str(), 65534, 65534), 0);
    ASSERT_EQ(chown(path.c_str(), 65534, 65534), 0);
  }
  ASSERT_EQ(chmod(sub.c_str(), 0555), 0);
  // The messages of a read-write and a read-only open, from a process that is not root.
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    if (root && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
    std::string out;
    for (bool ro : {false, true}) {
      out += message_of([&] { fjm::LearningStore s(path, ro); });
      out += "\n";
    }
    if (write(fds[1], out.data(), out.size()) != ssize_t(out.size())) _exit(4);
    _exit(0);
  }
  close(fds[1]);
  std::string got;
  char buf[512];
  for (ssize_t r; (r = read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, std::size_t(r));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  chmod(sub.c_str(), 0755);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const std::string rw = got.substr(0, got.find('\n'));
  const std::string ro = got.substr(got.find('\n') + 1);
  EXPECT_EQ(rw.find("not an SQLite database"), std::string::npos) << rw;
  EXPECT_EQ(rw.rfind(path + ": cannot open: the directory " + sub + " is not writable", 0), 0u) << rw;
  EXPECT_NE(rw.find(path + "-wal"), std::string::npos) << rw;
  // Read-only: SQLite's own text stays in the message (fjm-history then reads the file as
  // immutable).
  EXPECT_EQ(ro.find("not an SQLite database"), std::string::npos) << ro;
  EXPECT_EQ(ro.rfind(path + ": cannot open: the directory " + sub + " is not writable", 0), 0u) << ro;
  EXPECT_NE(ro.find("readonly database"), std::string::npos) << ro;
  std::printf("read-write: %s\nread-only: %s\n", rw.c_str(), ro.c_str());
}

// A file of ours that lacks a table or a column of its version is refused at open.
TEST(StoreOpenCheck, RefusesAMissingTableOrColumn) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  make_history(path, 100, 1);
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("ALTER TABLE traces DROP COLUMN u_sat");
  }
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path); }),
            path + ": not an fjm-ailc database of schema version 3 (table traces has no column u_sat)");
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("DROP TABLE learning");
  }
  EXPECT_EQ(message_of([&] { fjm::LearningStore s(path, true); }),
            path + ": not an fjm-ailc database of schema version 3 (no table learning)");
}

// Nothing of an invalid iteration (a non-finite number) is committed.
TEST(StoreOpenCheck, RefusesToCommitAnInvalidIteration) {
  TempDir dir;
  fjm::LearningStore store(dir.file("m.db"));
  store.create_run(make_run("r", 50));
  fjm::IterationFigures f = make_figures(0);
  f.nonfinite_tick = 7;
  f.nonfinite_what = "theta_hat NaN";
  EXPECT_NE(message_of([&] { store.commit_iteration("r", f, make_lt(0, 50), {}, 0); })
                .find("iteration 0: non-finite numbers from tick 7 (theta_hat NaN): the run is invalid"),
            std::string::npos);
  EXPECT_EQ(store.counts("r").iterations + store.counts("r").learning, 0);
}

// ---------------------------------------------------------------------------------------------
// Schema version 3: the learned model state (controller.model_adaptation).

namespace {

fjm::LearningTrajectory make_lt_with_model(int k, int n) {
  fjm::LearningTrajectory lt = make_lt(k, n);
  lt.model = {20.0 + k, -0.0, std::numeric_limits<double>::denorm_min(), 1.0 / 3.0, 1e300};
  return lt;
}

// A version-2 file: what version 2 created (a v3 file without model_state, schema_version 2),
// with one run of 3 iterations (no model state: version 2 had none).
std::string make_v2_file(TempDir& dir, int n) {
  const std::string path = dir.file("v2.db");
  {
    fjm::LearningStore store(path);
    store.create_run(make_run("r", n));
    for (int k = 0; k < 3; ++k)
      store.commit_iteration("r", make_figures(k), make_lt(k, n), make_traces(n, 10), 0.1);
  }
  SQLite::Database db(path, SQLite::OPEN_READWRITE);
  db.exec("DROP TABLE model_state");
  db.exec("UPDATE meta SET value='2' WHERE key='schema_version'");
  return path;
}

}  // namespace

TEST(StoreV3, ModelStateRoundTripsBitExactAndIsInTheChecksum) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 200;
  fjm::LearningStore store(path);
  store.create_run(make_run("r", n));
  const auto lt0 = make_lt_with_model(0, n);
  const auto plain = make_lt(1, n);
  store.commit_iteration("r", make_figures(0), lt0, {}, 0);
  store.commit_iteration("r", make_figures(1), plain, {}, 0);
  const auto back = store.load_learning("r", 0, 0.001);
  EXPECT_TRUE(same_bits(back.model, lt0.model));
  EXPECT_TRUE(same_bits(back.theta, lt0.theta));
  EXPECT_EQ(*store.stored_checksum("r", 0), fjm::checksum(lt0));
  // The model state changes the checksum; without one it is the checksum of before version 3.
  fjm::LearningTrajectory no_model = lt0;
  no_model.model.clear();
  EXPECT_NE(fjm::checksum(lt0), fjm::checksum(no_model));
  EXPECT_TRUE(store.load_learning("r", 1, 0.001).model.empty());
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM model_state WHERE run_id='r' AND iteration=0"), 5);
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM model_state WHERE iteration=1"), 0);
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM model_state WHERE typeof(value)='real'"), 5);
  // A value changed behind the store's back: load_learning refuses it (checksum).
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("UPDATE model_state SET value = 21.5 WHERE idx = 0");
  }
  EXPECT_THROW(store.load_learning("r", 0, 0.001), std::runtime_error);
  // A missing row too.
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("UPDATE model_state SET value = 20.0 WHERE idx = 0");
    EXPECT_NO_THROW(store.load_learning("r", 0, 0.001));
    db.exec("DELETE FROM model_state WHERE idx = 2");
  }
  EXPECT_THROW(store.load_learning("r", 0, 0.001), std::runtime_error);
  // A non-finite model state is refused at commit, and nothing of the iteration is stored.
  auto bad = make_lt_with_model(2, n);
  bad.model[1] = kNaN;
  EXPECT_THROW(store.commit_iteration("r", make_figures(2), bad, {}, 0), std::invalid_argument);
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM model_state WHERE iteration=2"), 0);
}

TEST(StoreV3, ArchiveMovesTheModelState) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  const int n = 50;
  fjm::LearningStore store(path);
  store.create_run(make_run("r", n));
  store.commit_iteration("r", make_figures(0), make_lt_with_model(0, n), {}, 0);
  const std::string old = store.archive_run("r");
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM model_state WHERE run_id='r'"), 0);
  EXPECT_TRUE(same_bits(store.load_learning(old, 0, 0.001).model, make_lt_with_model(0, n).model));
}

// A version-2 file opened read-write: one transaction adds model_state; every row reads as
// before; the file takes iterations with a model state; the columns are those of a new file.
TEST(StoreV3, AVersion2FileUpgradesToVersion3) {
  TempDir dir;
  const int n = 100;
  const std::string path = make_v2_file(dir, n);
  Snapshot before;
  {
    fjm::LearningStore ro(path, true);  // read as it is: version 2, never written
    EXPECT_EQ(ro.schema_version(), 2);
    EXPECT_FALSE(ro.upgraded_from());
    before = snapshot(ro);
    EXPECT_TRUE(ro.load_learning("r", 2, 0.001).model.empty());
  }
  EXPECT_EQ(meta_value(path, "schema_version"), "2");
  {
    fjm::LearningStore store(path);
    EXPECT_EQ(store.upgraded_from(), 2);
    EXPECT_EQ(store.schema_version(), 3);
    expect_same(before, snapshot(store));
    EXPECT_EQ(store.integrity_check(), "ok");
    store.commit_iteration("r", make_figures(3), make_lt_with_model(3, n), {}, 0);
    EXPECT_TRUE(same_bits(store.load_learning("r", 3, 0.001).model, make_lt_with_model(3, n).model));
  }
  EXPECT_EQ(meta_value(path, "schema_version"), "3");
  EXPECT_NE(meta_value(path, "upgraded_from_2").find(fjm::LearningStore::software_version()),
            std::string::npos);
  const std::string fresh = dir.file("fresh.db");
  { fjm::LearningStore s(fresh); }
  for (const char* t : {"meta", "runs", "iterations", "learning", "traces", "model_state"})
    EXPECT_EQ(columns_of(path, t), columns_of(fresh, t)) << t;
}

// The version-1 fixture goes to version 3 in one step (both migrations, one transaction).
TEST(StoreV3, TheVersion1FixtureUpgradesToVersion3) {
  TempDir dir;
  const std::string path = fixture_copy(dir);
  {
    fjm::LearningStore store(path);
    EXPECT_EQ(store.upgraded_from(), 1);
    EXPECT_EQ(store.schema_version(), 3);
  }
  EXPECT_TRUE(has_column(path, "model_state", "value"));
  EXPECT_EQ(count_rows(path, "SELECT count(*) FROM model_state"), 0);
}

// A fault at the last step of the 2 -> 3 upgrade (the schema_version row): the file stays
// version 2 byte for byte (no model_state table), and upgrades once the fault is gone.
TEST(StoreV3, AFailedUpgradeLeavesVersion2) {
  TempDir dir;
  const std::string path = make_v2_file(dir, 50);
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("PRAGMA journal_mode=DELETE");
    db.exec("CREATE TRIGGER fault BEFORE UPDATE ON meta BEGIN SELECT RAISE(ABORT, 'injected fault'); END");
  }
  const std::string msg = message_of([&] { fjm::LearningStore s(path); });
  EXPECT_EQ(msg.rfind(path + ": upgrade from schema version 2 to 3 failed, the file is "
                             "unchanged (still version 2): ", 0), 0u) << msg;
  EXPECT_EQ(meta_value(path, "schema_version"), "2");
  EXPECT_FALSE(has_column(path, "model_state", "value"));
  EXPECT_EQ(integrity_of(path), "ok");
  {
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("DROP TRIGGER fault");
  }
  fjm::LearningStore store(path);
  EXPECT_EQ(store.upgraded_from(), 2);
  EXPECT_EQ(store.iterations("r").size(), 3u);
}

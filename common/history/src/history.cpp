#include "fjm/history/history.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

namespace fjm::history {

namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  if (from.empty()) return;
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

// SQLite URI of a file name (RFC 3986 escapes for the characters that matter in a path).
std::string file_uri(const std::string& path) {
  std::string abs = fs::absolute(path).string();
  std::string out = "file:";
  for (unsigned char c : abs) {
    if (c == '%' || c == '?' || c == '#' || c < 0x21 || c >= 0x7f) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out + "?mode=ro&immutable=1";
}

// The store's open failure with the table's code: a newer schema 8, anything else 7.
ExitError classify(const std::exception& e, const std::string& msg) {
  const auto* open = dynamic_cast<const StoreOpenError*>(&e);
  if (open && open->kind() == StoreOpenError::NewerSchema) return ExitError(kExitNewerSchema, msg);
  return ExitError(kExitNotDatabase, msg);
}

long long file_size(const std::string& p) {
  struct stat sb {};
  if (::stat(p.c_str(), &sb) != 0) return -1;
  return (long long)sb.st_size;
}

}  // namespace

LearningStore open_store(const std::string& path) {
  struct stat sb {};
  if (::stat(path.c_str(), &sb) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw ExitError(kExitNoFile, path + ": no such file");
    throw ExitError(kExitNotDatabase, path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(sb.st_mode)) throw ExitError(kExitNotDatabase, path + ": is a directory, not a database file");
  if (::access(path.c_str(), R_OK) != 0)
    throw ExitError(kExitNotDatabase, path + ": cannot open: " + std::strerror(errno));
  // SQLITE_CONFIG_URI is on (main.cpp): a plain name that starts with "file:" would be read as
  // a URI.
  const std::string name = path.rfind("file:", 0) == 0 ? "./" + path : path;
  try {
    return LearningStore(name, true);
  } catch (const std::exception& e) {
    std::string msg = e.what();
    if (name != path) replace_all(msg, name, path);
    // A reader of a WAL-mode file needs FILE-shm; SQLite creates it, which fails when the
    // directory is not writable. Without a pending WAL (the writer closed cleanly and SQLite
    // removed FILE-wal) the main file is complete and can be read as immutable.
    if (contains(msg, "unable to open database file") || contains(msg, "readonly database")) {
      const std::string dir = fs::path(path).has_parent_path()
                                  ? fs::path(path).parent_path().string()
                                  : std::string(".");
      const long long wal = file_size(path + "-wal");
      const bool dir_writable = ::access(dir.c_str(), W_OK) == 0;
      if (!dir_writable && wal <= 0) {
        const std::string uri = file_uri(path);
        try {
          return LearningStore(uri, true);
        } catch (const std::exception& e2) {
          std::string m2 = e2.what();
          replace_all(m2, uri, path);
          throw classify(e2, m2);
        }
      }
      if (!dir_writable)
        throw ExitError(kExitNotDatabase, path + ": cannot read: its write-ahead log " + path +
                                 "-wal is pending and " + dir +
                                 " is not writable (a reader needs the -shm file); read a copy "
                                 "of the .db, -wal and -shm files or ask the owner to checkpoint");
    }
    throw classify(e, msg);
  }
}

RunInfo require_run(LearningStore& st, const std::string& run_id) {
  if (auto r = st.find_run(run_id)) return *r;
  std::string list;
  for (const auto& r : st.runs()) list += (list.empty() ? "" : ", ") + r.run_id;
  throw ExitError(kExitUnknownRun, "no run '" + run_id + "' in " + st.path() + "; runs: " +
                               (list.empty() ? std::string("none") : list));
}

std::vector<IterationRow> rows_of(LearningStore& st, const std::string& run_id) {
  return st.iterations(run_id);
}

int resolve_iteration(const std::string& run_id, const std::vector<IterationRow>& rows,
                      const std::string& spec) {
  if (rows.empty())
    throw ExitError(kExitUnknownIteration, "run '" + run_id + "' has no committed iterations, not " + spec);
  if (spec == "first") return rows.front().figures.iteration;
  if (spec == "last") return rows.back().figures.iteration;
  long k = 0;
  bool ok = !spec.empty();
  try {
    std::size_t pos = 0;
    k = std::stol(spec, &pos);
    ok = ok && pos == spec.size();
  } catch (const std::exception&) {
    ok = false;
  }
  if (ok)
    for (const auto& r : rows)
      if (r.figures.iteration == k) return int(k);
  // Describe what there is: "iterations 0..6" (contiguous) or "iterations 0, 1, 3".
  const int lo = rows.front().figures.iteration, hi = rows.back().figures.iteration;
  std::string have;
  if (rows.size() == 1) {
    have = "iteration " + std::to_string(lo);
  } else if (hi - lo + 1 == int(rows.size())) {
    have = "iterations " + std::to_string(lo) + ".." + std::to_string(hi);
  } else {
    have = "iterations ";
    for (std::size_t i = 0; i < rows.size(); ++i)
      have += (i ? ", " : "") + std::to_string(rows[i].figures.iteration);
  }
  throw ExitError(kExitUnknownIteration, "run '" + run_id + "' has " + have + ", not " + spec);
}

void write_trace_csv(std::FILE* f, int iteration, const std::vector<TraceRow>& rows) {
  std::fprintf(f, "%s\n", tracking_csv_header().c_str());
  std::string line;
  for (const auto& r : rows) {
    line.clear();
    append_tracking_csv(line, iteration, r);
    std::fputs(line.c_str(), f);
  }
}

int trace_csv_column(const std::string& name) {
  if (name == "iteration") return 1;
  for (int j = 0; j < kTrackingFields; ++j)
    if (name == kTrackingFieldNames[j]) return j + 2;
  throw std::invalid_argument("no trace column '" + name + "'");
}

std::string learning_csv_header() {
  std::string h = "tick,t";
  for (const auto& c : learning_columns()) h += "," + c;
  return h;
}

void write_learning_csv(std::FILE* f, const LearningTrajectory& lt, double dt) {
  std::fprintf(f, "%s\n", learning_csv_header().c_str());
  std::string line;
  for (int i = 0; i <= lt.n; ++i) {
    line = std::to_string(i) + ',' + csv_double(double(i) * dt) + ',' +
           csv_double(lt.delta[std::size_t(i)]);
    const double* th = lt.theta_at(i);
    for (int j = 0; j < kRules; ++j) {
      line += ',';
      line += csv_double(th[j]);
    }
    line += '\n';
    std::fputs(line.c_str(), f);
  }
}

OutFile::OutFile(const std::string& p, const std::string& db_path) : path(p) {
  std::error_code ec;
  if (fs::exists(p, ec) && fs::equivalent(p, db_path, ec))
    throw ExitError(kExitError, p + ": is the database itself; not overwritten");
  f = std::fopen(p.c_str(), "w");
  if (!f) throw ExitError(kExitError, p + ": cannot write: " + std::strerror(errno));
}

OutFile::~OutFile() {
  if (f) std::fclose(f);
}

void OutFile::close() {
  if (!f) return;
  const bool bad = std::ferror(f) != 0;
  const int rc = std::fclose(f);
  f = nullptr;
  if (bad || rc != 0) throw ExitError(kExitError, path + ": write failed: " + std::strerror(errno));
}

}  // namespace fjm::history

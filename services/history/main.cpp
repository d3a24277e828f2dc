// fjm-history: the learning memory's SQLite file, read-only: runs, per-iteration figures, CSV
// export of the stored learning and trace samples, and the paper's figures (gnuplot).
#include <CLI/CLI.hpp>
#include <sqlite3.h>

#include <cstdio>
#include <functional>
#include <optional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fjm/report.hpp"
#include "fjm/store.hpp"
#include "fjm/history.hpp"

namespace {

using namespace fjm::history;

const char* kExitCodes =
    "Exit codes:\n"
    "  0  success\n"
    "  1  other error (cannot write the output, SQLite error, stored samples do not match "
    "their checksum)\n"
    "  2  bad command line\n"
    "  3  the database file does not exist (\"PATH: no such file\")\n"
    "  4  not an SQLite file or not an fjm-ailc database, or it cannot be opened\n"
    "  5  an fjm-ailc database of a newer schema version\n"
    "  6  unknown run (\"no run 'X' in PATH; runs: a, b\")\n"
    "  7  unknown iteration (\"run 'X' has iterations 0..6, not 9\")\n"
    "  8  gnuplot missing or failed (plot)\n"
    "The database is opened read-only; its bytes never change. For a WAL-mode file SQLite\n"
    "needs FILE-shm: in a writable directory it creates FILE-shm and an empty FILE-wal if they\n"
    "are missing (owned by the reader: if fjm-memory runs as another user, read a copy). In a\n"
    "read-only directory a file without a pending FILE-wal is read as immutable; one with a\n"
    "pending FILE-wal (a writer crashed or is running) cannot be read there: read a copy of the\n"
    "three files.";

// Writes to --csv FILE or stdout.
void with_output(const std::string& csv, const std::string& db,
                 const std::function<void(std::FILE*)>& write) {
  if (csv.empty() || csv == "-") {
    write(stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw Error(kError, "stdout: write failed");
    return;
  }
  OutFile f(csv, db);
  write(f.f);
  f.close();
}

int cmd_runs(fjm::LearningStore& st, bool json) {
  struct Line {
    fjm::RunInfo info;
    std::size_t committed = 0;
    std::optional<double> last_J;
  };
  std::vector<Line> lines;
  for (auto& info : st.runs()) {
    Line l;
    const auto rows = st.iterations(info.run_id);
    l.committed = rows.size();
    if (!rows.empty()) l.last_J = rows.back().figures.J;
    l.info = std::move(info);
    lines.push_back(std::move(l));
  }
  if (json) {
    for (const auto& l : lines) {
      nlohmann::ordered_json j;
      j["run_id"] = l.info.run_id;
      j["method"] = l.info.method;
      j["scenario_name"] = l.info.scenario_name;
      j["iterations"] = l.committed;
      j["iterations_planned"] = l.info.iterations_planned;
      j["last_J"] = l.last_J ? nlohmann::ordered_json(*l.last_J) : nlohmann::ordered_json();
      j["n_ticks"] = l.info.n_ticks;
      j["dt"] = l.info.dt;
      j["scenario_hash"] = l.info.scenario_hash;
      j["created_utc"] = l.info.created_utc;
      j["archived_from"] = l.info.archived_from ? nlohmann::ordered_json(*l.info.archived_from)
                                                : nlohmann::ordered_json();
      std::cout << j.dump() << "\n";
    }
    std::cout << std::flush;
    return kOk;
  }
  std::vector<std::vector<std::string>> cells = {
      {"run", "method", "scenario", "iterations", "last J", "created (UTC)", "archived from"}};
  for (const auto& l : lines) {
    char j[32] = "-";
    if (l.last_J) std::snprintf(j, sizeof j, "%.6e", *l.last_J);
    cells.push_back({l.info.run_id, l.info.method, l.info.scenario_name,
                     std::to_string(l.committed) + "/" + std::to_string(l.info.iterations_planned),
                     j, l.info.created_utc, l.info.archived_from.value_or("")});
  }
  bool any_archived = false;
  for (const auto& l : lines) any_archived = any_archived || l.info.archived_from.has_value();
  const std::size_t ncol = any_archived ? 7 : 6;
  std::vector<std::size_t> w(ncol, 0);
  for (const auto& row : cells)
    for (std::size_t c = 0; c < ncol; ++c) w[c] = std::max(w[c], row[c].size());
  for (const auto& row : cells) {
    std::string line;
    for (std::size_t c = 0; c < ncol; ++c) {
      const bool right = c == 3 || c == 4;  // numbers
      std::string cell = row[c];
      const std::string pad(w[c] - cell.size(), ' ');
      line += right ? pad + cell : cell + (c + 1 < ncol ? pad : "");
      if (c + 1 < ncol) line += "  ";
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::cout << line << "\n";
  }
  if (lines.empty()) std::cout << "(no runs in " << st.path() << ")\n";
  std::cout << std::flush;
  return kOk;
}

int cmd_iterations(fjm::LearningStore& st, const std::string& run, bool json) {
  require_run(st, run);
  const auto rows = rows_of(st, run);
  if (json) {
    for (const auto& r : rows) std::cout << fjm::figures_to_json(r.figures) << "\n";
  } else {
    std::cout << fjm::table_header() << "  " << "wall [s]" << "  committed (UTC)\n";
    for (const auto& r : rows) {
      char extra[96];
      std::snprintf(extra, sizeof extra, "  %8.3f  %s", r.wall_time_s, r.committed_utc.c_str());
      std::cout << fjm::table_row(r.figures) << extra << "\n";
    }
    if (rows.empty()) std::cout << "(run '" << run << "' has no committed iterations)\n";
  }
  std::cout << std::flush;
  return kOk;
}

int cmd_export(fjm::LearningStore& st, const std::string& run, const std::string& iteration,
               const std::string& what, const std::string& csv) {
  const auto info = require_run(st, run);
  const int k = resolve_iteration(run, rows_of(st, run), iteration);
  if (what == "learning") {
    const auto lt = st.load_learning(run, k, info.dt);
    with_output(csv, st.path(), [&](std::FILE* f) { write_learning_csv(f, lt, info.dt); });
  } else {
    const auto rows = st.load_traces(run, k);
    with_output(csv, st.path(), [&](std::FILE* f) { write_trace_csv(f, rows); });
  }
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  // URI file names for the immutable read-only fallback (history.cpp); before SQLite starts.
  sqlite3_config(SQLITE_CONFIG_URI, 1);

  CLI::App app{
      "fjm-history: reads the fjm-ailc learning memory (the SQLite file of fjm-memory), "
      "read-only."};
  app.footer(kExitCodes);
  app.require_subcommand(1);
  std::string db;
  app.add_option("--db", db, "SQLite file of fjm-memory")->required();

  bool runs_json = false;
  auto* runs = app.add_subcommand("runs", "One line per run: id, method, scenario, iterations "
                                          "committed/planned, last J, created");
  runs->add_flag("--json", runs_json, "One JSON object per run and line");

  std::string it_run;
  bool it_json = false;
  auto* its = app.add_subcommand("iterations", "The per-iteration figures of a run");
  its->add_option("RUN", it_run, "Run id")->required();
  its->add_flag("--json", it_json,
                "JSON lines, byte-identical to fjm-sim --json / fjm-controller --json");

  std::string ex_run, ex_iter, ex_what = "learning", ex_csv;
  auto* ex = app.add_subcommand(
      "export",
      "One iteration's samples as CSV with a header, doubles as %.17g, NaN (NULL) as nan:\n"
      "  learning: tick,t,delta_hat,theta_1..theta_11 (n + 1 rows, checked against the stored "
      "checksum)\n  trace:    tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat (the stored, "
      "decimated tracking trace)");
  ex->add_option("RUN", ex_run, "Run id")->required();
  ex->add_option("--iteration,-k", ex_iter, "Iteration K (a number, 'first' or 'last')")
      ->required();
  ex->add_option("--what", ex_what, "learning (default) or trace")
      ->check(CLI::IsMember({"learning", "trace"}));
  ex->add_option("--csv", ex_csv, "Output file (default: stdout)");

  std::vector<std::string> pl_runs;
  PlotOptions po;
  auto* pl = app.add_subcommand(
      "plot",
      "The paper's figures as SVG and PNG (gnuplot) into DIR: per run RUN_tracking (x1, y_d "
      "and the band y_d + e_r -/+ kc), RUN_control (sat(u)), RUN_error (e1 and e_r) at the "
      "first and last iteration; for all runs J_comparison (J_k against k, kc). The CSV data "
      "and the gnuplot scripts are written to DIR too. gnuplot: $FJM_GNUPLOT, else from $PATH "
      "(apt-get install gnuplot-nox).");
  pl->add_option("RUN", pl_runs, "Run ids")->required();
  pl->add_option("--out", po.out_dir, "Output directory (created)")->required();
  pl->add_option("--width", po.width, "Image width [px] (default 1000)")->check(CLI::Range(100, 10000));
  pl->add_option("--height", po.height, "Image height [px] (default 600)")->check(CLI::Range(100, 10000));

  for (auto* sub : {runs, its, ex, pl}) sub->footer(kExitCodes);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fjm-history: " << e.what() << " (see --help)\n";
    return kUsage;
  }

  try {
    auto st = open_store(db);
    if (*runs) return cmd_runs(st, runs_json);
    if (*its) return cmd_iterations(st, it_run, it_json);
    if (*ex) return cmd_export(st, ex_run, ex_iter, ex_what, ex_csv);
    if (*pl) {
      for (const auto& f : plot(st, pl_runs, po)) std::cout << f << "\n";
      return kOk;
    }
  } catch (const Error& e) {
    std::cerr << "fjm-history: " << e.what() << "\n";
    return e.code;
  } catch (const std::exception& e) {
    std::cerr << "fjm-history: " << e.what() << "\n";
    return kError;
  }
  return kUsage;
}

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

#include "fjm/cli.hpp"
#include "fjm/report.hpp"
#include "fjm/store.hpp"
#include "fjm/history.hpp"

namespace {

using namespace fjm::history;

// The --help footer: the one exit-code table (fjm/exit_codes.hpp), then how the file is read.
std::string help_footer() {
  return std::string(fjm::exit_code_table()) +
         "Errors are one line on stderr (\"fjm-history: error: no run 'X' in PATH; runs: a, b\").\n"
         "The database is opened read-only; its bytes never change. A file of an older schema\n"
         "version (1) is read as it is (fjm-memory and fjm-sim --db upgrade it when they open\n"
         "it). For a WAL-mode file SQLite needs FILE-shm: in a writable directory it creates\n"
         "FILE-shm and an empty FILE-wal if they are missing (owned by the reader: if fjm-memory\n"
         "runs as another user, read a copy). In a read-only directory a file without a pending\n"
         "FILE-wal is read as immutable; one with a pending FILE-wal (a writer crashed or is\n"
         "running) cannot be read there: read a copy of the three files.";
}

// Writes to --csv FILE or stdout.
void with_output(const std::string& csv, const std::string& db,
                 const std::function<void(std::FILE*)>& write) {
  if (csv.empty() || csv == "-") {
    write(stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw fjm::ExitError(fjm::kExitError, "stdout: write failed");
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
      j["created_by"] = l.info.created_by ? nlohmann::ordered_json(*l.info.created_by)
                                          : nlohmann::ordered_json();
      std::cout << j.dump() << "\n";
    }
    std::cout << std::flush;
    return fjm::kExitOk;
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
  return fjm::kExitOk;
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
  return fjm::kExitOk;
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
    with_output(csv, st.path(), [&](std::FILE* f) { write_trace_csv(f, k, rows); });
  }
  return fjm::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // URI file names for the immutable read-only fallback (history.cpp); before SQLite starts.
  sqlite3_config(SQLITE_CONFIG_URI, 1);

  CLI::App app{
      "fjm-history: reads the fjm-ailc learning memory (the SQLite file of fjm-memory), "
      "read-only."};
  const std::string footer = help_footer();
  app.footer(footer);
  // A bad command line: one line on stderr and exit 2.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("fjm-history: error: ") + e.what() + " (see --help)\n";
  });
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
      "  learning: " + learning_csv_header() + "\n"
      "            (n + 1 rows, checked against the stored checksum)\n"
      "  trace:    " + fjm::tracking_csv_header() + "\n"
      "            (the stored, decimated tracking trace; the format of fjm-sim --trace)");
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

  for (auto* sub : {runs, its, ex, pl}) sub->footer(footer);

  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;

  return fjm::guarded_main("fjm-history", [&]() -> int {
    auto st = open_store(db);
    if (*runs) return cmd_runs(st, runs_json);
    if (*its) return cmd_iterations(st, it_run, it_json);
    if (*ex) return cmd_export(st, ex_run, ex_iter, ex_what, ex_csv);
    if (*pl) {
      for (const auto& f : plot(st, pl_runs, po)) std::cout << f << "\n";
      return fjm::kExitOk;
    }
    return fjm::kExitUsage;
  });
}

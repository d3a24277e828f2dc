// fjm-history: the learning memory's SQLite file, read-only: runs, per-iteration figures, CSV
// export of the stored learning and trace samples, and the paper's figures (gnuplot).
#include <CLI/CLI.hpp>
#include <sqlite3.h>

#include <iostream>
#include <string>
#include <vector>

#include "fjm/cli/cli.hpp"
#include "fjm/core/report.hpp"
#include "fjm/store/store.hpp"
#include "fjm/history/history.hpp"

namespace {

using namespace fjm::history;

// The --help footer: the one exit-code table (fjm/cli/exit_codes.hpp), then how the file is read.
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

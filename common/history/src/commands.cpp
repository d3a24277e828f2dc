// fjm-history's subcommands runs, iterations and export (output on stdout or a --csv file).
#include <algorithm>
#include <cstdio>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fjm/history/history.hpp"
#include "fjm/core/report.hpp"

namespace fjm::history {

namespace {

// Writes to --csv FILE or stdout.
void with_output(const std::string& csv, const std::string& db,
                 const std::function<void(std::FILE*)>& write) {
  if (csv.empty() || csv == "-") {
    write(stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw ExitError(kExitError, "stdout: write failed");
    return;
  }
  OutFile f(csv, db);
  write(f.f);
  f.close();
}

}  // namespace

int cmd_runs(LearningStore& st, bool json) {
  struct Line {
    RunInfo info;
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
    return kExitOk;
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
  return kExitOk;
}

int cmd_iterations(LearningStore& st, const std::string& run, bool json) {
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
  return kExitOk;
}

int cmd_export(LearningStore& st, const std::string& run, const std::string& iteration,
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
  return kExitOk;
}

}  // namespace fjm::history

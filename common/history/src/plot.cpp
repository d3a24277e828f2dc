// fjm-history plot: the paper's figures from the stored traces and figures, drawn by gnuplot.
//
// Per run (file names from the run id, characters other than [A-Za-z0-9._@-] become '_'):
//   RUN_tracking  x1 against y_d with the constraint band y_d + e_r -/+ kc, first and last
//                 iteration (paper Figs. 2, 3, 7, 8)
//   RUN_control   sat(u) at the first and last iteration, with u_min / u_max (Fig. 4)
//   RUN_error     e1 against the desired error trajectory e_r with e_r -/+ kc, first and last
//                 iteration, over [0, T] and zoomed to t >= Ts (Figs. 5, 9)
// For all runs: J_comparison  J_k against k, log y, kc as a horizontal line (Figs. 6, 10).
// Each figure is written as .svg and .png by one gnuplot script (.gp, kept) from CSV files
// (kept): RUN_trace_kK.csv (the `export --what trace` format) and RUN_iterations.csv.
// Re-plot with `cd DIR && gnuplot RUN_tracking.gp`.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "fjm/scenario_io.hpp"
#include "fjm/history.hpp"

namespace fjm::history {

namespace fs = std::filesystem;

namespace {

const char* kFirstColor = "#1f77b4";  // first iteration
const char* kLastColor = "#d62728";   // last iteration
const char* kBandColor = "#2ca02c";   // constraint band

// Column numbers (gnuplot, from 1) of the trace CSV (tracking_csv_header()): by field name.
std::string col(const char* name) { return std::to_string(trace_csv_column(name)); }
std::string cols(std::initializer_list<const char*> names) {
  std::string s;
  for (const char* n : names) s += (s.empty() ? "" : ":") + col(n);
  return s;
}
const char* kRunColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                            "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string short_num(double x, const char* fmt = "%.3g") {
  char buf[40];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

// Plain text (run ids, scenario names) inside enhanced-text markup: the markup characters are
// escaped (gnuplot reads '\_' in a single-quoted string as a literal underscore).
std::string esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\') {
      out += '/';
    } else {
      if (std::strchr("_^@&~{}", c)) out += '\\';
      out += c;
    }
  }
  return out;
}

// A gnuplot single-quoted string of enhanced-text markup ('' stands for a quote).
std::string q(const std::string& markup) {
  std::string out = "'";
  for (char c : markup) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// A round tic step (1, 2 or 5 times a power of ten) giving about `target` intervals.
double nice_step(double range, int target) {
  if (!(range > 0)) return 1;
  const double raw = range / target, p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

std::string file_base(const std::string& run_id) {
  std::string b;
  for (char c : run_id)
    b += (std::isalnum(static_cast<unsigned char>(c)) || std::strchr("._@-", c)) ? c : '_';
  if (b.empty() || b[0] == '.') b = "_" + b;
  return b;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

bool executable(const std::string& p) {
  struct stat sb {};
  return ::stat(p.c_str(), &sb) == 0 && S_ISREG(sb.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

// $FJM_GNUPLOT, else gnuplot on $PATH.
std::string find_gnuplot() {
  if (const char* env = std::getenv("FJM_GNUPLOT"); env && *env) {
    if (executable(env)) return env;
    throw ExitError(kExitGnuplot, std::string("gnuplot not found: apt-get install gnuplot-nox (FJM_GNUPLOT=") +
                              env + " is not an executable)");
  }
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string p = dir + "/gnuplot";
    if (executable(p)) return p;
  }
  throw ExitError(kExitGnuplot, "gnuplot not found: apt-get install gnuplot-nox");
}

struct RunData {
  RunInfo info;
  std::string base;
  std::vector<IterationRow> rows;
  std::optional<Scenario> sc;
  std::optional<double> kc;
  // iteration -> traces (first and last iteration only)
  std::map<int, std::vector<TraceRow>> traces;
  std::vector<int> shown;  // iterations with traces drawn: first and last (one if equal)
};

std::string trace_file(const RunData& r, int k) {
  return r.base + "_trace_k" + std::to_string(k) + ".csv";
}

std::string iteration_caption(const RunData& r, int k) {
  const IterationRow* row = nullptr;
  for (const auto& x : r.rows)
    if (x.figures.iteration == k) row = &x;
  std::string s = "iteration " + std::to_string(k);
  if (!row) return s;
  const auto& f = row->figures;
  s += ": J = " + short_num(f.J, "%.4g");
  if (f.abort_tick >= 0)
    s += ", aborted at t = " + short_num(double(f.abort_tick) * r.info.dt, "%.4g") + " s";
  else if (f.violated)
    s += ", leaves the k_c band";
  else if (r.kc)
    s += ", inside the k_c band";
  return s;
}

std::string run_caption(const RunData& r) {
  return r.info.run_id + " (" + r.info.method + ", " + r.info.scenario_name + ")";
}

// The head of every script: CSV input, then a loop over the two output formats; `body` is
// drawn once per format.
std::string script(const std::string& out_base, const PlotOptions& o, const std::string& body) {
  std::ostringstream s;
  s << "# Generated by fjm-history plot. Re-plot: cd into this directory, gnuplot " << out_base
    << ".gp\n"
    << "set encoding utf8\n"
    << "set datafile separator ','\n"
    << "set datafile missing 'nan'\n"
    << "W = " << o.width << "; H = " << o.height << "\n"
    << "do for [fmt in 'svg png'] {\n"
    << "  if (fmt eq 'svg') {\n"
    << "    set terminal svg size W,H enhanced font 'DejaVu Sans,12' background rgb 'white'\n"
    << "  } else {\n"
    << "    if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
    << "      set terminal pngcairo size W,H enhanced font 'DejaVu Sans,10' background rgb 'white'\n"
    << "    } else {\n"
    << "      set terminal png size W,H truecolor enhanced font ',9' background rgb 'white'\n"
    << "    }\n"
    << "  }\n"
    << "  set output '" << out_base << ".'.fmt\n"
    << "  reset\n"
    << "  set datafile separator ','\n"
    << "  set datafile missing 'nan'\n"
    << "  set grid lc rgb '#dddddd'\n"
    << "  set border lc rgb '#444444'\n"
    << body << "  set output\n"
    << "}\n";
  return s.str();
}

// Fixed left/right margins (screen fractions) so that the panels line up and the key sits
// outside the data, right of the plot.
std::string margins(const PlotOptions& o) {
  const double right = std::clamp(1.0 - 260.0 / o.width, 0.55, 0.85);
  const double left = std::clamp(80.0 / o.width, 0.05, 0.15);
  std::ostringstream s;
  s << "  set lmargin at screen " << left << "; set rmargin at screen " << right << "\n"
    << "  set key at screen " << right + 0.015 << ", graph 1 left top Left reverse samplen 2.5 "
    << "spacing 1.15 box lc rgb '#bbbbbb' opaque\n";
  return s.str();
}

std::string panel_layout(const RunData& r, const std::string& title) {
  std::ostringstream s;
  s << "  set multiplot layout " << r.shown.size() << ",1 title " << q(title)
    << " font ',12'\n";
  return s.str();
}

std::string ts_marker(const RunData& r) {
  if (!r.sc) return "";
  return "  set arrow 1 from " + num(r.sc->timing.Ts) + ", graph 0 to " + num(r.sc->timing.Ts) +
         ", graph 1 nohead dt 3 lc rgb '#888888'\n  set label 1 'T_s' at " +
         num(r.sc->timing.Ts) + ", graph 0.06 offset 0.5,0 tc rgb '#666666'\n";
}

std::string xrange(const RunData& r) {
  const double T = double(r.info.n_ticks) * r.info.dt;
  return "  set xrange [0:" + num(T) + "]\n";
}

std::string tracking_body(const RunData& r, const PlotOptions& o) {
  std::ostringstream s;
  s << margins(o) << panel_layout(r, "Tracking: x_1 and y_d, " + esc(run_caption(r)));
  for (std::size_t p = 0; p < r.shown.size(); ++p) {
    const int k = r.shown[p];
    const std::string f = "'" + trace_file(r, k) + "'";
    const char* color = (p == 0 && r.shown.size() > 1) ? kFirstColor : kLastColor;
    s << "  set title " << q(iteration_caption(r, k)) << "\n"
      << xrange(r) << "  set xlabel 't [s]'\n  set ylabel 'angle [rad]'\n"
      << ts_marker(r) << "  plot ";
    if (r.kc) {
      s << f << " skip 1 using " << cols({"t", "lower", "upper"}) << " with filledcurves fc rgb '" << kBandColor
        << "' fs transparent solid 0.18 noborder title 'y_d + e_r ± k_c (k_c = "
        << short_num(*r.kc, "%g") << ")', \\\n"
        << "    " << f << " skip 1 using " << cols({"t", "lower"}) << " with lines lc rgb '" << kBandColor
        << "' lw 1 notitle, \\\n"
        << "    " << f << " skip 1 using " << cols({"t", "upper"}) << " with lines lc rgb '" << kBandColor
        << "' lw 1 notitle, \\\n    ";
    }
    // y_d drawn last (dashed), so that it stays visible where x1 follows it closely.
    s << f << " skip 1 using " << cols({"t", "x1"}) << " with lines lc rgb '" << color
      << "' lw 2 title 'x_1 (link angle)', \\\n"
      << "    " << f << " skip 1 using " << cols({"t", "y_d"}) << " with lines lc rgb 'black' dt 2 lw 1.2 title 'y_d (reference)'\n";
  }
  s << "  unset multiplot\n";
  return s.str();
}

std::string error_body(const RunData& r, const PlotOptions& o) {
  std::ostringstream s;
  const double Ts = r.sc ? r.sc->timing.Ts : 0.0;
  const double T = double(r.info.n_ticks) * r.info.dt;
  // Left column [0, T], right column t >= Ts zoomed to the error there.
  const double right = std::clamp(1.0 - 260.0 / o.width, 0.55, 0.85);
  const double left = std::clamp(80.0 / o.width, 0.05, 0.15);
  const double mid = left + (right - left) * 0.52;
  const double gap = std::clamp(70.0 / o.width, 0.04, 0.12);
  s << "  set multiplot layout " << r.shown.size() << ",2 title "
    << q("Tracking error: e_1 and the desired error trajectory e_r, " + esc(run_caption(r)))
    << " font ',12'\n";
  for (std::size_t p = 0; p < r.shown.size(); ++p) {
    const int k = r.shown[p];
    const std::string f = "'" + trace_file(r, k) + "'";
    const char* color = (p == 0 && r.shown.size() > 1) ? kFirstColor : kLastColor;
    const auto& tr = r.traces.at(k);
    double zmax = 0;
    for (const auto& x : tr)
      if (x.t >= Ts - 1e-12) {
        if (std::isfinite(x.e1)) zmax = std::max(zmax, std::fabs(x.e1));
        if (std::isfinite(x.e_r)) zmax = std::max(zmax, std::fabs(x.e_r));
      }
    if (!(zmax > 0)) zmax = r.kc ? *r.kc : 1.0;
    zmax *= 1.15;
    const std::string kc = r.kc ? num(*r.kc) : "NaN";
    // Left panel.
    s << "  set lmargin at screen " << left << "; set rmargin at screen " << mid - gap / 2 << "\n"
      << "  unset key\n"
      << "  set title " << q(iteration_caption(r, k)) << "\n"
      << "  set xrange [0:" << num(T) << "]\n  set autoscale y\n"
      << "  set xlabel 't [s]'\n  set ylabel 'error [rad]'\n"
      << ts_marker(r) << "  plot ";
    if (r.kc)
      s << f << " skip 1 using " << col("t") << ":($" << col("e_r") << "-" << kc << "):($" << col("e_r") << "+" << kc
        << ") with filledcurves fc rgb '" << kBandColor << "' fs transparent solid 0.18 noborder "
        << "notitle, \\\n    ";
    s << f << " skip 1 using " << cols({"t", "e_r"}) << " with lines lc rgb 'black' dt 2 lw 1.5 notitle, \\\n"
      << "    " << f << " skip 1 using " << cols({"t", "e1"}) << " with lines lc rgb '" << color << "' lw 2 notitle\n";
    // Right panel: zoom to t >= Ts, with the key.
    s << "  set lmargin at screen " << mid + gap / 2 << "; set rmargin at screen " << right << "\n"
      << "  set key at screen " << right + 0.015
      << ", graph 1 left top Left reverse samplen 2.5 spacing 1.15 box lc rgb '#bbbbbb' opaque\n"
      << "  set title "
      << q(std::string("zoom: t ≥ T_s") + (r.kc && *r.kc > zmax ? ", the band edges are off scale" : ""))
      << "\n"
      << "  unset arrow 1; unset label 1\n"
      << "  set xrange [" << num(Ts) << ":" << num(T) << "]\n"
      << "  set xtics " << num(nice_step(T - Ts, 5)) << "\n"
      << "  set yrange [" << num(-zmax) << ":" << num(zmax) << "]\n"
      << "  set ylabel ''\n  plot ";
    if (r.kc)
      s << f << " skip 1 using " << col("t") << ":($" << col("e_r") << "-" << kc << "):($" << col("e_r") << "+" << kc
        << ") with filledcurves fc rgb '" << kBandColor
        << "' fs transparent solid 0.18 noborder title 'e_r ± k_c (k_c = "
        << short_num(*r.kc, "%g") << ")', \\\n"
        << "    " << f << " skip 1 using " << col("t") << ":($" << col("e_r") << "-" << kc << ") with lines lc rgb '" << kBandColor
        << "' lw 1 notitle, \\\n"
        << "    " << f << " skip 1 using " << col("t") << ":($" << col("e_r") << "+" << kc << ") with lines lc rgb '" << kBandColor
        << "' lw 1 notitle, \\\n    ";
    s << f << " skip 1 using " << cols({"t", "e_r"}) << " with lines lc rgb 'black' dt 2 lw 1.5 title 'e_r (desired)', \\\n"
      << "    " << f << " skip 1 using " << cols({"t", "e1"}) << " with lines lc rgb '" << color << "' lw 2 title "
      << q("e_1, iteration " + std::to_string(k)) << "\n"
      << "  set autoscale y\n  set xtics autofreq\n  unset key\n";
  }
  s << "  unset multiplot\n";
  return s.str();
}

std::string control_body(const RunData& r, const PlotOptions& o) {
  std::ostringstream s;
  s << margins(o) << "  set title "
    << q("Control input sat(u), " + esc(run_caption(r))) << " font ',12'\n"
    << xrange(r) << "  set xlabel 't [s]'\n  set ylabel 'sat(u) [N m]'\n";
  if (r.sc) {
    const double lo = r.sc->plant.u_min, hi = r.sc->plant.u_max, pad = 0.08 * (hi - lo);
    s << "  set yrange [" << num(lo - pad) << ":" << num(hi + pad) << "]\n";
  }
  s << "  plot ";
  if (r.sc)
    s << num(r.sc->plant.u_min) << " with lines lc rgb '#888888' dt 3 lw 1.5 title 'u_{min}, u_{max}', "
      << num(r.sc->plant.u_max) << " with lines lc rgb '#888888' dt 3 lw 1.5 notitle, \\\n    ";
  for (std::size_t p = 0; p < r.shown.size(); ++p) {
    const int k = r.shown[p];
    const char* color = (p == 0 && r.shown.size() > 1) ? kFirstColor : kLastColor;
    if (p) s << ", \\\n    ";
    s << "'" << trace_file(r, k) << "' skip 1 using " << cols({"t", "u_sat"}) << " with lines lc rgb '" << color
      << "' lw " << (p == 0 ? "1.5" : "1.2") << " title "
      << q("iteration " + std::to_string(k));
  }
  s << "\n";
  return s.str();
}

std::string j_body(const std::vector<RunData>& runs, const PlotOptions& o) {
  std::ostringstream s;
  int kmax = 0;
  double jmin = INFINITY, jmax = 0;
  std::set<double> kcs;
  for (const auto& r : runs) {
    for (const auto& x : r.rows) {
      kmax = std::max(kmax, x.figures.iteration);
      if (x.figures.J > 0 && std::isfinite(x.figures.J)) {
        jmin = std::min(jmin, x.figures.J);
        jmax = std::max(jmax, x.figures.J);
      }
    }
    if (r.kc) kcs.insert(*r.kc);
  }
  for (double kc : kcs) {
    jmin = std::min(jmin, kc);
    jmax = std::max(jmax, kc);
  }
  if (!(jmax > 0)) jmin = 1e-3, jmax = 1;
  const double lo = std::pow(10.0, std::floor(std::log10(jmin) - 0.15));
  const double hi = std::pow(10.0, std::ceil(std::log10(jmax) + 0.15));
  std::string ids;
  for (const auto& r : runs) ids += (ids.empty() ? "" : ", ") + r.info.run_id;
  s << margins(o) << "  set title " << q("J_k = max_i |ε_1(t_i)| per iteration: " + esc(ids))
    << " font ',12'\n"
    << "  set xlabel 'iteration k'\n  set ylabel 'J_k [rad]'\n"
    << "  set logscale y\n  set format y '%g'\n  set mytics 10\n"
    << "  set yrange [" << num(lo) << ":" << num(hi) << "]\n"
    << "  set xrange [-0.3:" << kmax + 0.3 << "]\n";
  if (kmax <= 30) s << "  set xtics 1\n";
  s << "  plot ";
  bool first = true;
  int ci = 0;
  for (double kc : kcs) {
    if (!first) s << ", \\\n    ";
    first = false;
    s << num(kc) << " with lines lc rgb '#555555' dt 2 lw 1.5 title 'k_c = " << short_num(kc, "%g")
      << "'";
  }
  for (const auto& r : runs) {
    if (!first) s << ", \\\n    ";
    first = false;
    const char* c = kRunColors[ci++ % (sizeof kRunColors / sizeof *kRunColors)];
    s << "'" << r.base << "_iterations.csv' skip 1 using 1:2 with linespoints lc rgb '" << c
      << "' lw 2 pt 7 ps 1.1 title " << q(esc(r.info.run_id + " (" + r.info.method + ")"));
  }
  s << "\n";
  return s.str();
}

void write_text(const std::string& path, const std::string& text, const std::string& db) {
  OutFile f(path, db);
  std::fputs(text.c_str(), f.f);
  f.close();
}

void run_gnuplot(const std::string& gnuplot, const std::string& dir, const std::string& base) {
  const std::string log = base + ".gnuplot.log";
  const std::string cmd = "cd " + shell_quote(dir) + " && " + shell_quote(gnuplot) + " " +
                          shell_quote(base + ".gp") + " >" + shell_quote(log) + " 2>&1";
  const int st = std::system(cmd.c_str());
  const fs::path logp = fs::path(dir) / log;
  if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::string first_err, last;
    std::ifstream in(logp);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      last = line;
      if (first_err.empty() && line.find("rror") != std::string::npos) first_err = line;
    }
    const std::string what = first_err.empty() ? last : first_err;
    throw ExitError(kExitGnuplot, "gnuplot failed on " + (fs::path(dir) / (base + ".gp")).string() +
                              " (" + (WIFEXITED(st) ? "exit " + std::to_string(WEXITSTATUS(st))
                                                    : std::string("killed")) +
                              ")" + (what.empty() ? "" : ": " + what) + "; see " + logp.string());
  }
  std::error_code ec;
  fs::remove(logp, ec);
  for (const char* ext : {".svg", ".png"}) {
    const fs::path out = fs::path(dir) / (base + ext);
    if (!fs::exists(out, ec) || fs::file_size(out, ec) == 0)
      throw ExitError(kExitGnuplot, "gnuplot wrote no " + out.string());
  }
}

}  // namespace

std::vector<std::string> plot(LearningStore& st, const std::vector<std::string>& run_ids,
                              const PlotOptions& o) {
  // Everything is checked before anything is written.
  std::vector<RunData> runs;
  std::set<std::string> seen, bases;
  for (const auto& id : run_ids) {
    if (!seen.insert(id).second) continue;
    RunData r;
    r.info = require_run(st, id);
    r.base = file_base(id);
    while (!bases.insert(r.base).second) r.base += "_";
    r.rows = rows_of(st, id);
    if (r.rows.empty())
      throw ExitError(kExitUnknownIteration, "run '" + id + "' has no committed iterations to plot");
    try {
      r.sc = parse_scenario(r.info.scenario_yaml, "run '" + id + "'");
      r.kc = r.sc->controller.kc;
    } catch (const std::exception&) {
      r.sc.reset();
    }
    const int first = r.rows.front().figures.iteration, last = r.rows.back().figures.iteration;
    r.shown = first == last ? std::vector<int>{first} : std::vector<int>{first, last};
    for (int k : r.shown) {
      r.traces[k] = st.load_traces(id, k);
      if (r.traces[k].empty())
        throw ExitError(kExitError, "run '" + id + "', iteration " + std::to_string(k) +
                                ": no trace rows stored; nothing to plot");
    }
    if (!r.kc) {  // kc from the band (upper = y_d + e_r + kc), if the scenario did not parse
      for (const auto& x : r.traces[r.shown[0]])
        if (std::isfinite(x.upper)) {
          r.kc = x.upper - (x.y_d + x.e_r);
          break;
        }
    }
    runs.push_back(std::move(r));
  }
  if (o.width < 100 || o.height < 100 || o.width > 10000 || o.height > 10000)
    throw ExitError(kExitUsage, "--width and --height must be within 100..10000 pixels");
  const std::string gnuplot = find_gnuplot();
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec || !fs::is_directory(o.out_dir))
    throw ExitError(kExitError, o.out_dir + ": cannot create the output directory" +
                            (ec ? ": " + ec.message() : std::string()));

  std::vector<std::string> written;
  const std::string& db = st.path();
  auto out = [&](const std::string& name) { return (fs::path(o.out_dir) / name).string(); };
  auto figure = [&](const std::string& base, const std::string& body) {
    write_text(out(base + ".gp"), script(base, o, body), db);
    run_gnuplot(gnuplot, o.out_dir, base);
    written.push_back(out(base + ".svg"));
    written.push_back(out(base + ".png"));
  };

  for (const auto& r : runs) {
    {
      OutFile f(out(r.base + "_iterations.csv"), db);
      std::fprintf(f.f, "iteration,J,max_abs_e1_after_Ts,violated,abort_tick,delta_T\n");
      for (const auto& x : r.rows)
        std::fprintf(f.f, "%d,%s,%s,%d,%d,%s\n", x.figures.iteration, csv_double(x.figures.J).c_str(),
                     csv_double(x.figures.max_abs_e1_after_Ts).c_str(), x.figures.violated ? 1 : 0,
                     x.figures.abort_tick, csv_double(x.figures.delta_T).c_str());
      f.close();
      written.push_back(f.path);
    }
    for (int k : r.shown) {
      OutFile f(out(trace_file(r, k)), db);
      write_trace_csv(f.f, k, r.traces.at(k));
      f.close();
      written.push_back(f.path);
    }
    figure(r.base + "_tracking", tracking_body(r, o));
    figure(r.base + "_control", control_body(r, o));
    figure(r.base + "_error", error_body(r, o));
  }
  figure("J_comparison", j_body(runs, o));
  return written;
}

}  // namespace fjm::history

// fjm-sweep's outputs: the CSV, the summary table, the gnuplot figure.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "fjm/cli/exit_codes.hpp"
#include "fjm/cli/gnuplot.hpp"
#include "fjm/core/report.hpp"
#include "fjm/sweep/sweep.hpp"

namespace fjm::sweep {

namespace fs = std::filesystem;

namespace {

// Recursive descent over the flat JSON of figures_to_json (and anything a scenario option adds:
// nested objects become name.sub, arrays name[i]).
class FlatJson {
 public:
  explicit FlatJson(const std::string& s) : s_(s) {}

  std::vector<std::pair<std::string, std::string>> run() {
    ws();
    value("");
    ws();
    if (i_ != s_.size()) fail();
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail() const {
    throw std::runtime_error("malformed figures line at offset " + std::to_string(i_) + ": " +
                             s_.substr(0, 80));
  }
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  std::string str() {
    if (s_[i_] != '"') fail();
    std::string out;
    for (++i_; i_ < s_.size() && s_[i_] != '"'; ++i_) {
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) ++i_;
      out += s_[i_];
    }
    if (i_ == s_.size()) fail();
    ++i_;
    return out;
  }
  // At an opening bracket: consumes it; true if the container is empty (`close` consumed too).
  bool open_empty(char close) {
    ++i_;
    ws();
    if (s_[i_] != close) return false;
    ++i_;
    return true;
  }
  // After an element: true at ',' (consumed; another element follows), false at `close`
  // (consumed); anything else fails.
  bool another(char close) {
    ws();
    if (i_ < s_.size() && s_[i_] == ',') {
      ++i_;
      return true;
    }
    if (i_ < s_.size() && s_[i_] == close) {
      ++i_;
      return false;
    }
    fail();
  }
  void value(const std::string& name) {
    ws();
    if (i_ >= s_.size()) fail();
    const char c = s_[i_];
    if (c == '{') {
      if (open_empty('}')) return;
      do {
        ws();
        const std::string k = str();
        ws();
        if (i_ >= s_.size() || s_[i_] != ':') fail();
        ++i_;
        value(name.empty() ? k : name + "." + k);
      } while (another('}'));
      return;
    }
    if (c == '[') {
      if (open_empty(']')) return;
      int idx = 0;
      do {
        value(name + "[" + std::to_string(idx++) + "]");
      } while (another(']'));
      return;
    }
    if (c == '"') {
      std::string v = str();
      std::replace(v.begin(), v.end(), ',', ';');
      out_.emplace_back(name, v);
      return;
    }
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != ',' && s_[i_] != '}' && s_[i_] != ']' &&
           !std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
    std::string tok = s_.substr(start, i_ - start);
    if (tok.empty()) fail();
    if (tok == "true") tok = "1";
    else if (tok == "false") tok = "0";
    else if (tok == "null") tok = "NaN";
    out_.emplace_back(name, tok);
  }

  const std::string& s_;
  std::size_t i_ = 0;
  std::vector<std::pair<std::string, std::string>> out_;
};

bool fixed_field(const std::string& name) {
  static const std::set<std::string> fixed = {"iteration", "J", "violated", "delta_T",
                                              "abort_tick"};
  return fixed.count(name) || name.rfind("theta_T[", 0) == 0;
}

double theta_norm(const IterationFigures& f) {
  double s = 0;
  for (double x : f.theta_T) s += x * x;
  return std::sqrt(s);
}

const char* status(const IterationFigures& f) {
  return f.invalid() ? "invalid" : f.abort_tick >= 0 ? "aborted" : "ok";
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Per case: what the summary and the figure show.
struct CaseSummary {
  int iterations = 0, aborted = 0, first_abort = -1;
  bool last_aborted = false, invalid = false, interrupted = false;
  double J_last = std::numeric_limits<double>::quiet_NaN();
  double J_min = std::numeric_limits<double>::quiet_NaN();
};

CaseSummary summarize(const CaseResult& r) {
  CaseSummary s;
  s.iterations = int(r.figures.size());
  s.invalid = r.invalid;
  s.interrupted = r.interrupted;
  for (const IterationFigures& f : r.figures) {
    if (f.abort_tick >= 0) {
      ++s.aborted;
      if (s.first_abort < 0) s.first_abort = f.iteration;
    }
    if (std::isfinite(f.J) && !(f.J >= s.J_min)) s.J_min = f.J;
  }
  if (!r.figures.empty()) {
    s.J_last = r.figures.back().J;
    s.last_aborted = r.figures.back().abort_tick >= 0;
  }
  return s;
}

std::string pad(const std::string& s, std::size_t w, bool right = false) {
  if (s.size() >= w) return s;
  return right ? std::string(w - s.size(), ' ') + s : s + std::string(w - s.size(), ' ');
}

// gnuplot single-quoted string, enhanced-text markup characters escaped.
std::string gq(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else {
      if (std::strchr("_^@&~{}", c)) out += '\\';
      out += c;
    }
  }
  return out + "'";
}

std::string num(double x) { return fmt("%.17g", x); }

}  // namespace

std::string progress_line(const Progress& p, double elapsed_s, int bar_width) {
  const long done = p.iterations_done.load(), total = std::max(1L, p.iterations_total);
  const double frac = std::min(1.0, double(done) / double(total));
  std::string s;
  if (bar_width > 0) {
    const int full = int(frac * bar_width + 1e-9);
    s = "[" + std::string(std::size_t(full), '#') + std::string(std::size_t(bar_width - full), '.') +
        "]  ";
  }
  s += fmt("%3.0f%%", 100.0 * frac) + "  " + std::to_string(p.cases_done.load()) + "/" +
       std::to_string(p.cases_total) + " cases  " + fmt("%.1f s", elapsed_s);
  if (done >= total)
    s += ", done";
  else if (done > 0)
    s += ", ETA " + fmt("%.1f s", elapsed_s * double(total - done) / double(done));
  else
    s += ", ETA ?";
  return s;
}

std::vector<std::pair<std::string, std::string>> flat_json_fields(const std::string& line) {
  return FlatJson(line).run();
}

void write_csv(std::FILE* f, const Plan& plan, const std::vector<CaseResult>& results) {
  // The extra columns: every other field of any iteration's JSON line, in first-seen order.
  std::vector<std::string> extras;
  std::set<std::string> seen;
  std::vector<std::vector<std::vector<std::pair<std::string, std::string>>>> parsed(results.size());
  for (std::size_t c = 0; c < results.size(); ++c)
    for (const std::string& line : results[c].json) {
      parsed[c].push_back(flat_json_fields(line));
      for (const auto& [name, v] : parsed[c].back())
        if (!fixed_field(name) && seen.insert(name).second) extras.push_back(name);
    }
  std::string head = "case";
  for (const KeyInfo& k : plan.keys) head += "," + k.key;
  head += ",k,J,violated,abort_tick,delta_T,theta_T_norm,status";
  for (const std::string& e : extras) head += "," + e;
  std::fprintf(f, "%s\n", head.c_str());
  std::string line;
  for (std::size_t c = 0; c < results.size(); ++c) {
    const Case& cs = plan.cases[c];
    std::string prefix = std::to_string(cs.id);
    for (std::size_t j = 0; j < plan.keys.size(); ++j)
      prefix += "," + value_text(cs.values[j], plan.keys[j].integer);
    for (std::size_t k = 0; k < results[c].figures.size(); ++k) {
      const IterationFigures& fig = results[c].figures[k];
      line = prefix + "," + std::to_string(fig.iteration) + "," + format_double(fig.J) + "," +
             (fig.violated ? "1" : "0") + "," + std::to_string(fig.abort_tick) + "," +
             format_double(fig.delta_T) + "," + format_double(theta_norm(fig)) + "," + status(fig);
      const auto& fields = parsed[c][k];
      for (const std::string& e : extras) {
        line += ",";
        for (const auto& [name, v] : fields)
          if (name == e) {
            line += v;
            break;
          }
      }
      std::fprintf(f, "%s\n", line.c_str());
    }
  }
}

std::string summary_table(const Plan& plan, const std::vector<CaseResult>& results) {
  std::vector<std::string> cols = {"case"};
  for (const KeyInfo& k : plan.keys) cols.push_back(k.key);
  for (const char* c : {"iters", "aborted", "first_abort", "J_last", "J_min", "last_iteration"})
    cols.push_back(c);
  std::vector<std::vector<std::string>> rows;
  int with_aborts = 0, last_aborted = 0, invalid = 0, interrupted = 0;
  int best = -1, worst = -1;
  double best_J = 0, worst_J = 0;
  for (std::size_t c = 0; c < results.size(); ++c) {
    const CaseSummary s = summarize(results[c]);
    std::vector<std::string> r = {std::to_string(plan.cases[c].id)};
    for (std::size_t j = 0; j < plan.keys.size(); ++j)
      r.push_back(plan.keys[j].integer ? value_text(plan.cases[c].values[j], true)
                                       : fmt("%.6g", plan.cases[c].values[j]));
    r.push_back(std::to_string(s.iterations));
    r.push_back(std::to_string(s.aborted));
    r.push_back(s.first_abort >= 0 ? std::to_string(s.first_abort) : "-");
    r.push_back(fmt("%.4e", s.J_last));
    r.push_back(fmt("%.4e", s.J_min));
    r.push_back(s.invalid ? "invalid@k" + std::to_string(s.iterations - 1)
                : s.interrupted ? (s.iterations ? "interrupted@k" + std::to_string(s.iterations)
                                                : std::string("not run"))
                : s.last_aborted ? "aborted" : "ok");
    rows.push_back(std::move(r));
    with_aborts += s.aborted > 0;
    last_aborted += s.last_aborted;
    invalid += s.invalid;
    interrupted += s.interrupted;
    if (!s.invalid && !s.interrupted && std::isfinite(s.J_last)) {
      if (best < 0 || s.J_last < best_J) best = int(c), best_J = s.J_last;
      if (worst < 0 || s.J_last > worst_J) worst = int(c), worst_J = s.J_last;
    }
  }
  std::vector<std::size_t> w(cols.size());
  for (std::size_t j = 0; j < cols.size(); ++j) {
    w[j] = cols[j].size();
    for (const auto& r : rows) w[j] = std::max(w[j], r[j].size());
  }
  std::ostringstream o;
  auto emit = [&](const std::vector<std::string>& r) {
    std::string line;
    for (std::size_t j = 0; j < r.size(); ++j)
      line += (j ? "  " : "") + pad(r[j], w[j], j == 0 || (j > plan.keys.size() && j + 1 < r.size()));
    while (!line.empty() && line.back() == ' ') line.pop_back();
    o << line << "\n";
  };
  emit(cols);
  for (const auto& r : rows) emit(r);
  o << "total: " << results.size() << " cases, " << with_aborts << " with aborted iterations ("
    << last_aborted << " aborted in the last iteration), " << invalid << " invalid";
  if (interrupted) o << ", " << interrupted << " interrupted";
  if (best >= 0)
    o << "; J_last from " << fmt("%.4e", best_J) << " (case " << plan.cases[std::size_t(best)].id
      << ") to " << fmt("%.4e", worst_J) << " (case " << plan.cases[std::size_t(worst)].id << ")";
  o << "\n";
  return o.str();
}

namespace {

using Halves = std::map<double, std::pair<double, double>>;

// Cell half-widths of a heat map axis (key j): half the distance to the neighbouring values.
Halves cell_halves(const Plan& plan, std::size_t j) {
  std::set<double> vs;
  for (const Case& c : plan.cases) vs.insert(c.values[j]);
  const std::vector<double> v(vs.begin(), vs.end());
  Halves h;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double single = std::fabs(v[i]) > 0 ? std::fabs(v[i]) * 0.05 : 0.5;
    const double left = i > 0 ? (v[i] - v[i - 1]) / 2
                              : i + 1 < v.size() ? (v[i + 1] - v[i]) / 2 : single;
    const double right = i + 1 < v.size() ? (v[i + 1] - v[i]) / 2 : left;
    h[v[i]] = {v[i] - left, v[i] + right};
  }
  return h;
}

// What the figure shows: a heat map over the first keys of 2 grid axes (x: key 0, y: key
// ky_index), else one panel of J per key.
struct PlotLayout {
  bool heat = false;
  std::size_t ky_index = 1;
  std::size_t nk = 0;  // keys
  // gnuplot columns of the .dat file
  std::size_t cJ() const { return nk + 2; }
  std::size_t cAborted_last() const { return nk + 3; }
  std::size_t cAborted_any() const { return nk + 4; }
  std::size_t cInvalid() const { return nk + 5; }
};

// The .dat file: one row per case (its keys, J_last, aborts, invalid; a heat map's cell
// bounds); jmin, jmax: the finite J_last range (jmax 0: none).
std::string plot_data(const Plan& plan, const std::vector<CaseResult>& results,
                      const PlotLayout& L, double& jmin, double& jmax) {
  jmin = std::numeric_limits<double>::infinity();
  jmax = 0;
  std::ostringstream d;
  d << "# case";
  for (const KeyInfo& k : plan.keys) d << " " << k.key;
  d << " J_last aborted_last aborted_any invalid";
  if (L.heat) d << " x_lo x_hi y_lo y_hi";
  d << "\n";
  const Halves hx = L.heat ? cell_halves(plan, 0) : Halves{};
  const Halves hy = L.heat ? cell_halves(plan, L.ky_index) : Halves{};
  for (std::size_t c = 0; c < results.size(); ++c) {
    const CaseSummary s = summarize(results[c]);
    const double J = std::isfinite(s.J_last) && s.J_last > 0 && !s.invalid && !s.interrupted
                         ? s.J_last : std::numeric_limits<double>::quiet_NaN();
    if (std::isfinite(J)) jmin = std::min(jmin, J), jmax = std::max(jmax, J);
    d << plan.cases[c].id;
    for (double v : plan.cases[c].values) d << " " << num(v);
    d << " " << (std::isfinite(J) ? num(J) : "NaN") << " " << s.last_aborted << " "
      << (s.aborted > 0) << " " << s.invalid;
    if (L.heat) {
      const auto& x = hx.at(plan.cases[c].values[0]);
      const auto& y = hy.at(plan.cases[c].values[L.ky_index]);
      d << " " << num(x.first) << " " << num(x.second) << " " << num(y.first) << " "
        << num(y.second);
    }
    d << "\n";
  }
  return d.str();
}

// The script's terminal (pngcairo, else png), output and common settings.
void script_preamble(std::ostringstream& s, const std::string& gp, const std::string& png_name,
                     int width, int height) {
  s << "# Generated by fjm-sweep --plot. Re-plot: cd into this directory, gnuplot " << gp << "\n"
    << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
    << "  set terminal pngcairo size " << width << "," << height
    << " enhanced font 'DejaVu Sans,10' background rgb 'white'\n"
    << "} else {\n"
    << "  set terminal png size " << width << "," << height
    << " truecolor enhanced font ',9' background rgb 'white'\n"
    << "}\n"
    << "set output '" << png_name << "'\n"
    << "set datafile missing 'NaN'\n"
    << "set grid lc rgb '#dddddd'\n";
}

void heat_map_script(std::ostringstream& s, const Plan& plan, const PlotLayout& L,
                     const std::string& dat, const std::string& title,
                     const std::string& cases_text, double jmin, double jmax) {
  const std::size_t nk = L.nk, cJ = L.cJ(), cAl = L.cAborted_last(), cAa = L.cAborted_any(),
                    cInv = L.cInvalid();
  const std::string& kx = plan.keys[0].key;
  const std::string& ky = plan.keys[L.ky_index].key;
  const std::string cy = std::to_string(L.ky_index + 2);
  s << "set title " << gq(title + ": J at the last iteration (" + cases_text + "; x: aborted in the "
                                   "last iteration, o: aborted earlier)")
    << "\n"
    << "set xlabel " << gq(kx) << "\nset ylabel " << gq(ky) << "\n"
    << "set logscale cb\nset cbrange [" << num(jmin) << ":" << num(jmax) << "]\n"
    << "set cblabel 'J (log scale)'\nset format cb '%.1e'\n"
    << "set palette defined (0 '#2c7bb6', 1 '#abd9e9', 2 '#ffffbf', 3 '#fdae61', 4 '#d7191c')\n"
    << "set grid front\nset key off\nset offsets 0,0,0,0\nset autoscale fix\n"
    << "plot '" << dat << "' using 2:" << cy << ":" << nk + 6 << ":" << nk + 7 << ":" << nk + 8 << ":"
    << nk + 9 << ":" << cJ << " with boxxyerror fs solid 1.0 noborder fc palette, \\\n"
    << "  '' using 2:($" << cAl << " > 0 ? $" << cy << " : NaN) with points pt 2 ps 2 lw 2 lc rgb 'black', \\\n"
    << "  '' using 2:($" << cAl << " == 0 && $" << cAa
    << " > 0 ? $" << cy << " : NaN) with points pt 6 ps 2 lw 2 lc rgb 'black', \\\n"
    << "  '' using 2:($" << cInv << " > 0 ? $" << cy << " : NaN) with points pt 5 ps 2 lc rgb '#777777'\n";
}

void panels_script(std::ostringstream& s, const Plan& plan, const PlotLayout& L,
                   const std::string& dat, const std::string& title,
                   const std::string& cases_text, double jmin, double jmax) {
  const std::size_t nk = L.nk, cJ = L.cJ(), cAl = L.cAborted_last(), cAa = L.cAborted_any();
  const int cols = nk <= 3 ? int(nk) : nk == 4 ? 2 : 3;
  const int rows = int((nk + std::size_t(cols) - 1) / std::size_t(cols));
  s << "set multiplot layout " << rows << "," << cols << " title "
    << gq(title + ": J at the last iteration (" + cases_text + ")") << "\n"
    << "set logscale y\nset yrange [" << num(jmin / 1.5) << ":" << num(jmax * 1.5) << "]\n"
    << "set format y '%.1e'\nset ylabel 'J (last iteration)'\nset key top left opaque box\n";
  for (std::size_t j = 0; j < nk; ++j) {
    const std::size_t cx = j + 2;
    s << "set xlabel " << gq(plan.keys[j].key) << "\n"
      << "plot '" << dat << "' using " << cx << ":($" << cAa << " == 0 ? $" << cJ
      << " : NaN) with points pt 7 ps 1.2 lc rgb '#1f77b4' title 'no abort', \\\n"
      << "  '' using " << cx << ":($" << cAa << " > 0 && $" << cAl << " == 0 ? $" << cJ
      << " : NaN) with points pt 6 ps 1.4 lw 2 lc rgb '#ff7f0e' title 'aborted earlier', \\\n"
      << "  '' using " << cx << ":($" << cAl << " > 0 ? $" << cJ
      << " : NaN) with points pt 2 ps 1.4 lw 2 lc rgb '#d62728' title 'aborted in the last iteration'\n";
  }
  s << "unset multiplot\n";
}

}  // namespace

void plot(const std::string& gnuplot, const std::string& png, const Plan& plan,
          const std::vector<CaseResult>& results, int width, int height) {
  const fs::path out(png);
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const std::string stem = out.stem().string();
  const std::string dat = stem + ".dat", gp = stem + ".gp", name = out.filename().string();
  if (plan.keys.empty()) throw ExitError(kExitUsage, "--plot: nothing was varied");
  PlotLayout layout;
  layout.nk = plan.keys.size();
  layout.heat = !plan.random && plan.shape.size() == 2;
  if (layout.heat)
    while (plan.axis[layout.ky_index] == 0) ++layout.ky_index;

  double jmin = 0, jmax = 0;
  const std::string data = plot_data(plan, results, layout, jmin, jmax);
  if (!(jmax > 0)) throw ExitError(kExitError, "--plot: no case has a finite J to draw");
  if (jmin == jmax) jmin /= 2, jmax *= 2;
  const std::string title =
      plan.base_name.empty() ? std::string("fjm-sweep") : "fjm-sweep: " + plan.base_name;
  const std::string cases_text =
      std::to_string(results.size()) + (plan.random ? " random cases" : " cases");

  std::ostringstream s;
  script_preamble(s, gp, name, width, height);
  if (layout.heat)
    heat_map_script(s, plan, layout, dat, title, cases_text, jmin, jmax);
  else
    panels_script(s, plan, layout, dat, title, cases_text, jmin, jmax);
  s << "set output\n";
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (const auto& [file, text] : {std::pair<std::string, std::string>{dat, data}, {gp, s.str()}}) {
    std::ofstream f(dir / file, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw ExitError(kExitError, "--plot: cannot write " + (dir / file).string());
  }
  run_gnuplot(gnuplot, dir.string(), gp, {name});
}

}  // namespace fjm::sweep

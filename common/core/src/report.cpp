#include "fjm/core/report.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace fjm {

std::string format_double(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
  if (x == 0.0) return std::signbit(x) ? "-0.0" : "0.0";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  std::string sci(buf, res.ptr);
  // sci = [-]d[.ddd]e[+-]XX
  const std::size_t epos = sci.find('e');
  const int exp10 = std::atoi(sci.c_str() + epos + 1);
  std::string mant = sci.substr(0, epos);
  const bool neg = mant[0] == '-';
  if (neg) mant.erase(0, 1);
  std::string digits;
  for (char c : mant)
    if (c != '.') digits += c;
  const int decpt = exp10 + 1;  // value = 0.digits * 10^decpt
  std::string out = neg ? "-" : "";
  if (decpt > -4 && decpt <= 16) {
    if (decpt <= 0) {
      out += "0." + std::string(std::size_t(-decpt), '0') + digits;
    } else if (std::size_t(decpt) >= digits.size()) {
      out += digits + std::string(std::size_t(decpt) - digits.size(), '0') + ".0";
    } else {
      out += digits.substr(0, std::size_t(decpt)) + "." + digits.substr(std::size_t(decpt));
    }
  } else {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char e[16];
    std::snprintf(e, sizeof e, "e%c%02d", exp10 < 0 ? '-' : '+', std::abs(exp10));
    out += e;
  }
  return out;
}

std::string figures_to_json(const IterationFigures& f) {
  std::string s = "{\"iteration\": " + std::to_string(f.iteration);
  s += ", \"J\": " + format_double(f.J);
  s += ", \"max_abs_e1_after_Ts\": " + format_double(f.max_abs_e1_after_Ts);
  s += std::string(", \"violated\": ") + (f.violated ? "true" : "false");
  s += ", \"delta_T\": " + format_double(f.delta_T);
  s += ", \"theta_T\": [";
  for (int l = 0; l < kRules; ++l) {
    if (l) s += ", ";
    s += format_double(f.theta_T[l]);
  }
  s += "]";
  if (f.abort_tick >= 0) s += ", \"abort_tick\": " + std::to_string(f.abort_tick);
  if (f.truth) {  // plant.measurement only: the golden lines never have these
    s += ", \"J_true\": " + format_double(f.truth->J_true);
    s += ", \"max_abs_e1_true_after_Ts\": " + format_double(f.truth->max_abs_e1_true_after_Ts);
    s += ", \"max_abs_x1_error\": " + format_double(f.truth->max_abs_x1_error);
  }
  // controller.learning_mode other than learn only: the mode this iteration ran in
  if (f.learning) s += std::string(", \"learning\": \"") + f.learning + "\"";
  s += "}";
  return s;
}

std::string table_header(bool truth, bool learning) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%4s  %14s  %14s  %-14s  %12s", "k", "J", "max|e1| t>=Ts",
                "violated", "delta_hat(T)");
  std::string h = buf;
  if (truth) {
    std::snprintf(buf, sizeof buf, "  %14s  %14s", "J_true", "max|x1-x1true|");
    h += buf;
  }
  if (learning) h += "  learning";
  return h;
}

std::string table_row(const IterationFigures& f) {
  char viol[32];
  if (f.abort_tick >= 0)
    std::snprintf(viol, sizeof viol, "abort@%d", f.abort_tick);
  else
    std::snprintf(viol, sizeof viol, "%s", f.violated ? "yes" : "no");
  char buf[160];
  std::snprintf(buf, sizeof buf, "%4d  %14.6e  %14.6e  %-14s  %12.6f", f.iteration, f.J,
                f.max_abs_e1_after_Ts, viol, f.delta_T);
  std::string row = buf;
  if (f.truth) {
    std::snprintf(buf, sizeof buf, "  %14.6e  %14.6e", f.truth->J_true, f.truth->max_abs_x1_error);
    row += buf;
  }
  if (f.learning) {
    std::snprintf(buf, sizeof buf, "  %-8s", f.learning);
    row += buf;
  }
  return row;
}

std::string arm_figures_to_json(const ArmFigures& f) {
  std::string o = "{\"iteration\": " + std::to_string(f.iteration) +
                  ", \"violated\": " + (f.violated ? "true" : "false");
  if (f.abort_tick >= 0)
    o += ", \"abort_tick\": " + std::to_string(f.abort_tick) + ", \"abort_joint\": " + std::to_string(f.abort_joint);
  o += ", \"joints\": [";
  for (std::size_t j = 0; j < f.joints.size(); ++j) {
    const JointFigures& g = f.joints[j];
    o += (j ? ", " : "") + std::string("{\"J\": ") + format_double(g.J) +
         ", \"max_abs_e1_after_Ts\": " + format_double(g.max_abs_e1_after_Ts) +
         ", \"delta_T\": " + format_double(g.delta_T) +
         ", \"saturated_ticks\": " + std::to_string(g.saturated_ticks) + ", \"theta_T\": [";
    for (int l = 0; l < kRules; ++l) o += (l ? ", " : "") + format_double(g.theta_T[std::size_t(l)]);
    o += "]}";
  }
  return o + "]}";
}

std::string arm_table_header(int joints) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%4s  %-14s", "k", "violated");
  std::string h = buf;
  for (int j = 1; j <= joints; ++j) {
    std::snprintf(buf, sizeof buf, "  %12s%d  %9s%d  %5s%d", "J_", j, "delta_T_", j, "sat_", j);
    h += buf;
  }
  return h;
}

std::string arm_table_row(const ArmFigures& f) {
  char viol[48];
  if (f.abort_tick >= 0)
    std::snprintf(viol, sizeof viol, "abort@%d j%d", f.abort_tick, f.abort_joint + 1);
  else
    std::snprintf(viol, sizeof viol, "%s", f.violated ? "yes" : "no");
  char buf[96];
  std::snprintf(buf, sizeof buf, "%4d  %-14s", f.iteration, viol);
  std::string row = buf;
  for (const JointFigures& g : f.joints) {
    std::snprintf(buf, sizeof buf, "  %13.6e  %10.6f  %6d", g.J, g.delta_T, g.saturated_ticks);
    row += buf;
  }
  return row;
}

}  // namespace fjm

// fjm-sweep's cases: scenario keys by path, --vary / --spread, the plans, the parallel runner.
#include "fjm/sweep/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/core/simulator.hpp"

namespace fjm::sweep {

namespace {

// One segment of a key path: a name and the indices after it ("terms[0]": terms, {0}).
struct Segment {
  std::string name;
  std::vector<std::size_t> index;
};

std::vector<Segment> parse_path(const std::string& key) {
  auto bad = [&] {
    return SweepError(key + ": malformed key (expected a dotted path such as plant.M, "
                            "controller.lambda[1] or reference.terms[0].amplitude)");
  };
  std::vector<Segment> out;
  std::size_t i = 0;
  const std::size_t n = key.size();
  while (true) {
    Segment s;
    while (i < n && (std::isalnum(static_cast<unsigned char>(key[i])) || key[i] == '_'))
      s.name += key[i++];
    if (s.name.empty() || std::isdigit(static_cast<unsigned char>(s.name[0]))) throw bad();
    while (i < n && key[i] == '[') {
      const std::size_t close = key.find(']', i);
      if (close == std::string::npos || close == i + 1) throw bad();
      std::size_t v = 0;
      const auto r = std::from_chars(key.data() + i + 1, key.data() + close, v);
      if (r.ec != std::errc() || r.ptr != key.data() + close) throw bad();
      s.index.push_back(v);
      i = close + 1;
    }
    out.push_back(std::move(s));
    if (i == n) break;
    if (key[i] != '.') throw bad();
    ++i;
  }
  return out;
}

bool parse_number(const std::string& text, double& v) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return false;
  const auto r = std::from_chars(first, last, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == last;
}

bool integer_text(const std::string& text) {
  if (text.empty()) return false;
  std::size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (i == text.size()) return false;
  for (; i < text.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
  return true;
}

std::string section_keys(const YAML::Node& map) {
  std::string s;
  int shown = 0;
  for (const auto& kv : map) {
    if (shown++ == 6) {
      s += ", ...";
      break;
    }
    s += (s.empty() ? "" : ", ") + kv.first.Scalar();
  }
  return s;
}

// Collects every number of `n` (path `path`) into out.
void collect(const YAML::Node& n, const std::string& path, std::vector<KeyInfo>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n)
      collect(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar(), out);
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      collect(n[i], path + "[" + std::to_string(i) + "]", out);
  } else if (n.IsScalar()) {
    double v = 0;
    if (path != "name" && parse_number(n.Scalar(), v))
      out.push_back(KeyInfo{path, v, integer_text(n.Scalar())});
  }
}

// Sets the scalar at `segs` to text, creating missing mapping entries (not list elements).
void set_path(YAML::Node node, const std::vector<Segment>& segs, std::size_t at,
              const std::string& text) {
  const Segment& s = segs[at];
  YAML::Node child = node[s.name];
  for (std::size_t idx : s.index) {
    YAML::Node next = child[idx];
    child.reset(next);
  }
  if (at + 1 == segs.size())
    child = text;
  else
    set_path(child, segs, at + 1, text);
}

double round15(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return std::strtod(buf, nullptr);
}

// A number of --vary / --spread: "2.05", "+10%", "-10%" (relative: the percentage).
struct Value {
  double v = 0;
  bool relative = false;
};

Value parse_value(const std::string& text, const std::string& arg, const char* what) {
  Value out;
  std::string t = text;
  if (!t.empty() && t.back() == '%') {
    out.relative = true;
    t.pop_back();
  }
  if (!parse_number(t, out.v) || !std::isfinite(out.v))
    throw SweepError(arg + ": " + what + " '" + text + "' is not a number");
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

std::string case_label(const std::vector<KeyInfo>& keys, const std::vector<double>& values) {
  std::string s;
  for (std::size_t j = 0; j < keys.size(); ++j)
    s += (j ? ", " : "") + keys[j].key + "=" + value_text(values[j], keys[j].integer);
  return s;
}

Case make_case(const ScenarioTemplate& t, const std::vector<KeyInfo>& keys, int id,
               std::vector<double> values) {
  std::vector<std::pair<KeyInfo, double>> kv;
  for (std::size_t j = 0; j < keys.size(); ++j) kv.emplace_back(keys[j], values[j]);
  Case c;
  c.id = id;
  try {
    c.scenario = t.with(kv);
  } catch (const std::exception& e) {
    throw SweepError("case " + std::to_string(id) + " (" + case_label(keys, values) +
                     "): " + e.what());
  }
  c.values = std::move(values);
  return c;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

struct ScenarioTemplate::Impl {
  YAML::Node root;
};

ScenarioTemplate::ScenarioTemplate(const Scenario& base) : base_(base), impl_(new Impl) {
  impl_->root = YAML::Load(scenario_to_yaml(base));
}

ScenarioTemplate::~ScenarioTemplate() = default;

std::vector<KeyInfo> ScenarioTemplate::numeric_keys() const {
  std::vector<KeyInfo> out;
  collect(impl_->root, "", out);
  return out;
}

KeyInfo ScenarioTemplate::resolve(const std::string& key) const {
  const std::vector<Segment> segs = parse_path(key);
  const YAML::Node& root = impl_->root;
  YAML::Node cur;
  cur.reset(root);
  std::string path;
  for (std::size_t at = 0; at < segs.size(); ++at) {
    const Segment& s = segs[at];
    if (!cur.IsMap())
      throw SweepError(key + ": " + path + " is " + (cur.IsSequence() ? "a list" : "a number") +
                       ", not a section");
    const std::string here = path.empty() ? s.name : path + "." + s.name;
    const YAML::Node child = static_cast<const YAML::Node&>(cur)[s.name];
    if (!child) {
      // Not in the base's dump: a key the schema does not know, one the method does not use,
      // an optional one the base leaves out (settable on its own), or one that needs more keys
      // of its section. parse_scenario tells which: the base with the key set to a probe value.
      std::string reason = "not in the base scenario (write it in the base file to vary it)";
      auto probe = [&](const char* value) -> std::optional<ScenarioError> {
        YAML::Node tree = YAML::Clone(root);
        set_path(tree, segs, 0, value);
        try {
          parse_scenario(YAML::Dump(tree), "<probe>");
        } catch (const ScenarioError& e) {
          return e;
        }
        return std::nullopt;
      };
      // A list element that is not there cannot be made (only mapping entries are).
      const bool indexed = std::any_of(segs.begin() + std::ptrdiff_t(at), segs.end(),
                                       [](const Segment& g) { return !g.index.empty(); });
      // A value that is no number: a number key says "expected a number" (or an integer), any
      // other key something else; unknown and unused keys are refused whatever the value.
      std::optional<ScenarioError> e;
      try {
        e = probe("x");
      } catch (const std::exception&) {
        throw SweepError(here + ": " + reason);
      }
      const std::string w = e ? std::string(e->what()) : std::string();
      const bool prefix = e && key.compare(0, e->key().size(), e->key()) == 0;
      if (prefix && w.size() >= 11 && w.compare(w.size() - 11, 11, "unknown key") == 0)
        reason = "unknown scenario key (fjm-sweep BASE --list-keys lists them)";
      else if (prefix && w.find("not used by method") != std::string::npos)
        reason = w.substr(e->key().size() + 2);
      else if (e && e->key() == key && !indexed) {
        const std::string why = w.substr(key.size() + 2);
        if (why.rfind("expected a number", 0) == 0)
          return KeyInfo{key, std::numeric_limits<double>::quiet_NaN(), false, false};
        if (why.rfind("expected an integer", 0) == 0 || why.rfind("expected an unsigned", 0) == 0)
          return KeyInfo{key, std::numeric_limits<double>::quiet_NaN(), true, false};
        throw SweepError(key + ": not a number (" + why + ")");
      }
      throw SweepError(here + ": " + reason);
    }
    cur.reset(child);
    path = here;
    for (std::size_t idx : s.index) {
      if (!cur.IsSequence())
        throw SweepError(key + ": " + path + " is not a list");
      if (idx >= cur.size())
        throw SweepError(key + ": index out of range (" + path + " has " +
                         std::to_string(cur.size()) + " elements)");
      const YAML::Node el = static_cast<const YAML::Node&>(cur)[idx];
      cur.reset(el);
      path += "[" + std::to_string(idx) + "]";
    }
  }
  if (cur.IsMap())
    throw SweepError(key + ": a section, not a number (its keys: " + section_keys(cur) + ")");
  if (cur.IsSequence()) {
    const bool maps = cur.size() > 0 && cur[0].IsMap();
    throw SweepError(key + ": a list of " + std::to_string(cur.size()) +
                     (maps ? " sections: name a key of one, e.g. " + key + "[0]." +
                                 cur[0].begin()->first.Scalar()
                           : " numbers: name one, e.g. " + key + "[0]"));
  }
  double v = 0;
  const std::string& text = cur.Scalar();
  if (key == "name" || !parse_number(text, v))
    throw SweepError(key + ": not a number (the base has '" + text + "')");
  return KeyInfo{key, v, integer_text(text)};
}

Scenario ScenarioTemplate::with(const std::vector<std::pair<KeyInfo, double>>& values) const {
  YAML::Node root = YAML::Clone(impl_->root);
  for (const auto& [k, v] : values) {
    if (!std::isfinite(v)) throw SweepError(k.key + ": not a finite number");
    if (k.integer && (v != std::floor(v) || std::fabs(v) > 9.007199254740992e15))
      throw SweepError(k.key + ": an integer key, got " + value_text(v));
    set_path(root, parse_path(k.key), 0, value_text(v, k.integer));
  }
  Scenario s = parse_scenario(YAML::Dump(root), "<sweep case>");
  s.name = base_.name;
  return s;
}

std::string value_text(double v, bool integer) {
  char buf[64];
  if (integer && std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.3e18) {
    const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(v));
    return std::string(buf, r.ptr);
  }
  return format_double(v);
}

Axis parse_vary(const std::string& arg, const ScenarioTemplate& t) {
  const std::string where = "--vary " + arg;
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    throw SweepError(where + ": expected KEY=START:STOP:COUNT, KEY=-10%:+10%:COUNT or "
                             "KEY=V1,V2,...");
  Axis a;
  a.spec = arg;
  std::set<std::string> seen;
  for (const std::string& k : split(arg.substr(0, eq), ',')) {
    try {
      a.keys.push_back(t.resolve(k));
    } catch (const SweepError& e) {
      throw SweepError(where + ": " + e.what());
    }
    if (!seen.insert(k).second) throw SweepError(where + ": " + k + " is given twice");
  }
  const std::string spec = arg.substr(eq + 1);
  std::vector<Value> vals;
  if (spec.find(':') != std::string::npos) {
    const std::vector<std::string> p = split(spec, ':');
    if (p.size() != 3)
      throw SweepError(where + ": expected START:STOP:COUNT (got " + std::to_string(p.size()) +
                       " fields)");
    const Value a0 = parse_value(p[0], where, "START"), a1 = parse_value(p[1], where, "STOP");
    if (a0.relative != a1.relative)
      throw SweepError(where + ": START and STOP must both be absolute or both relative (%)");
    int count = 0;
    const auto r = std::from_chars(p[2].data(), p[2].data() + p[2].size(), count);
    if (r.ec != std::errc() || r.ptr != p[2].data() + p[2].size() || count < 1 || count > 10000)
      throw SweepError(where + ": COUNT '" + p[2] + "' must be an integer in 1..10000");
    if (a0.v > a1.v) throw SweepError(where + ": START must be <= STOP");
    if (count == 1 && a0.v != a1.v)
      throw SweepError(where + ": COUNT 1 needs START == STOP (or give COUNT >= 2)");
    if (count >= 2 && a0.v == a1.v)
      throw SweepError(where + ": START == STOP gives " + p[2] + " equal values (use COUNT 1)");
    for (int i = 0; i < count; ++i) {
      Value v{a0.v, a0.relative};
      if (i == count - 1 && count > 1)
        v.v = a1.v;
      else if (i > 0)
        v.v = round15(a0.v + (a1.v - a0.v) * double(i) / double(count - 1));
      vals.push_back(v);
    }
  } else {
    for (const std::string& item : split(spec, ',')) vals.push_back(parse_value(item, where, "value"));
    for (const Value& v : vals)
      if (v.relative != vals.front().relative)
        throw SweepError(where + ": the values must all be absolute or all relative (%)");
  }
  const bool relative = vals.front().relative;
  for (const KeyInfo& k : a.keys)
    if (relative && (!k.in_base || k.base == 0))
      throw SweepError(where + ": a relative range needs a nonzero base value (" + k.key + " is " +
                       (k.in_base ? value_text(k.base, k.integer) : std::string("not in the base")) +
                       "): give absolute values");
  for (const Value& v : vals) {
    std::vector<double> step;
    for (const KeyInfo& k : a.keys) {
      const double x = relative ? k.base * (1.0 + v.v / 100.0) : v.v;
      if (!std::isfinite(x)) throw SweepError(where + ": a value is not finite");
      if (k.integer && x != std::floor(x))
        throw SweepError(where + ": " + k.key + " is an integer key, the range gives " +
                         value_text(x));
      step.push_back(x);
    }
    a.values.push_back(std::move(step));
  }
  std::set<double> distinct;
  for (const auto& step : a.values) distinct.insert(step.front());
  if (distinct.size() != a.values.size()) throw SweepError(where + ": the values are not distinct");
  return a;
}

std::vector<Spread> parse_spread(const std::string& arg, const ScenarioTemplate& t) {
  const std::string where = "--spread " + arg;
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    throw SweepError(where + ": expected KEY[,KEY...]=W% (relative) or KEY[,KEY...]=W (absolute)");
  const Value w = parse_value(arg.substr(eq + 1), where, "width");
  if (!(w.v > 0)) throw SweepError(where + ": the width must be > 0");
  std::vector<Spread> out;
  for (const std::string& k : split(arg.substr(0, eq), ',')) {
    Spread s;
    try {
      s.key = t.resolve(k);
    } catch (const SweepError& e) {
      throw SweepError(where + ": " + e.what());
    }
    if (s.key.integer)
      throw SweepError(where + ": " + k + " is an integer key: a uniform spread draws real numbers");
    if (!s.key.in_base)
      throw SweepError(where + ": " + k + " is not in the base scenario: a spread needs its base value");
    if (w.relative && s.key.base == 0)
      throw SweepError(where + ": " + k + " is 0 in the base: a relative spread gives 0; give an "
                               "absolute width");
    s.width = w.v;
    s.relative = w.relative;
    out.push_back(s);
  }
  return out;
}

double uniform01(std::uint64_t seed, int case_id, int key_index) {
  std::uint64_t st = seed;
  std::uint64_t a = splitmix64(st);
  st = a ^ (std::uint64_t(std::uint32_t(case_id)) * 0xD1B54A32D192ED03ull);
  std::uint64_t b = splitmix64(st);
  st = b ^ (std::uint64_t(std::uint32_t(key_index)) * 0x8CB92BA72F3D8DD7ull);
  return double(splitmix64(st) >> 11) * 0x1.0p-53;
}

namespace {

// The grid's keys into p (keys, axis, shape) and its points' values (last axis fastest).
std::vector<std::vector<double>> grid_points(Plan& p, const std::vector<Axis>& axes,
                                             std::set<std::string>& seen) {
  long total = 1;
  for (std::size_t ai = 0; ai < axes.size(); ++ai) {
    const Axis& a = axes[ai];
    for (const KeyInfo& k : a.keys) {
      if (!seen.insert(k.key).second)
        throw SweepError("--vary " + k.key + ": the key is given twice");
      p.keys.push_back(k);
      p.axis.push_back(int(ai));
    }
    p.shape.push_back(int(a.values.size()));
    total *= long(a.values.size());
    if (total > kMaxCases)
      throw SweepError("the grid has more than " + std::to_string(kMaxCases) + " cases");
  }
  std::vector<std::vector<double>> points;
  for (long id = 0; id < total; ++id) {
    std::vector<std::size_t> step(axes.size());
    long rest = id;
    for (std::size_t j = axes.size(); j-- > 0;) {
      const long n = long(axes[j].values.size());
      step[j] = std::size_t(rest % n);
      rest /= n;
    }
    std::vector<double> v;
    for (std::size_t j = 0; j < axes.size(); ++j)
      for (double x : axes[j].values[step[j]]) v.push_back(x);
    points.push_back(std::move(v));
  }
  return points;
}

}  // namespace

Plan grid_plan(const ScenarioTemplate& t, const std::vector<Axis>& axes) {
  Plan p;
  p.base_name = t.base().name;
  std::set<std::string> seen;
  const std::vector<std::vector<double>> points = grid_points(p, axes, seen);
  for (std::size_t id = 0; id < points.size(); ++id)
    p.cases.push_back(make_case(t, p.keys, int(id), points[id]));
  return p;
}

Plan random_plan(const ScenarioTemplate& t, const std::vector<Spread>& spreads, int n,
                 std::uint64_t seed, const std::vector<Axis>& axes) {
  if (n < 1 || n > kMaxCases)
    throw SweepError("--random " + std::to_string(n) + ": the number of cases must be in 1.." +
                     std::to_string(kMaxCases));
  if (spreads.empty()) throw SweepError("--random needs --spread KEY[,KEY...]=W%");
  Plan p;
  p.base_name = t.base().name;
  p.random = true;
  std::set<std::string> seen;
  const std::vector<std::vector<double>> points = grid_points(p, axes, seen);
  if (long(points.size()) * long(n) > kMaxCases)
    throw SweepError(std::to_string(points.size()) + " grid points x " + std::to_string(n) +
                     " random cases: more than " + std::to_string(kMaxCases) + " cases");
  for (const Spread& s : spreads) {
    if (!seen.insert(s.key.key).second)
      throw SweepError("--spread " + s.key.key + ": the key is given twice" +
                       (p.axis.empty() ? "" : " (or also in --vary)"));
    p.keys.push_back(s.key);
  }
  // Draw r is the same at every grid point (common random numbers).
  std::vector<std::vector<double>> draws;
  for (int r = 0; r < n; ++r) {
    std::vector<double> v;
    for (std::size_t j = 0; j < spreads.size(); ++j) {
      const Spread& s = spreads[j];
      const double u = 2.0 * uniform01(seed, r, int(j)) - 1.0;  // [-1, 1)
      v.push_back(s.relative ? s.key.base * (1.0 + s.width / 100.0 * u) : s.key.base + s.width * u);
    }
    draws.push_back(std::move(v));
  }
  for (std::size_t g = 0; g < points.size(); ++g)
    for (int r = 0; r < n; ++r) {
      std::vector<double> v = points[g];
      v.insert(v.end(), draws[std::size_t(r)].begin(), draws[std::size_t(r)].end());
      p.cases.push_back(make_case(t, p.keys, int(g) * n + r, std::move(v)));
    }
  return p;
}

CaseResult run_case(const Scenario& s, int iterations, const std::function<void()>& on_iteration,
                    const std::atomic<bool>* stop) {
  CaseResult r;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    Simulator sim(s);
    const int last = iterations > 0 ? iterations : s.timing.iterations;
    for (int k = 0; k < last; ++k) {
      if (stop && stop->load()) {
        r.interrupted = true;
        break;
      }
      const IterationFigures f = sim.run_iteration(k);
      r.figures.push_back(f);
      r.json.push_back(figures_to_json(f));
      if (on_iteration) on_iteration();
      if (f.invalid()) {
        r.invalid = true;
        r.error = nonfinite_message(f);
        break;
      }
    }
  } catch (const std::exception& e) {
    r.invalid = true;
    r.error = e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<CaseResult> run_cases(const Plan& plan, int jobs, int iterations, Progress& progress,
                                  const std::function<void(const Progress&)>& report,
                                  double report_every_s) {
  const int n = int(plan.cases.size());
  std::vector<CaseResult> results(static_cast<std::size_t>(n));
  progress.cases_total = n;
  progress.iterations_total = 0;
  for (const Case& c : plan.cases)
    progress.iterations_total += iterations > 0 ? iterations : c.scenario.timing.iterations;
  std::atomic<int> next{0};
  std::mutex mu;
  std::condition_variable cv;
  int finished_workers = 0;
  const int workers = std::max(1, std::min(jobs, n));
  auto work = [&] {
    for (int i; (i = next.fetch_add(1)) < n;) {
      if (progress.stop.load()) {
        results[std::size_t(i)].interrupted = true;
        continue;
      }
      const Scenario& s = plan.cases[std::size_t(i)].scenario;
      const long planned = iterations > 0 ? iterations : s.timing.iterations;
      long counted = 0;
      results[std::size_t(i)] = run_case(s, iterations, [&] {
        ++counted;
        progress.iterations_done.fetch_add(1);
      }, &progress.stop);
      if (results[std::size_t(i)].interrupted) continue;
      progress.iterations_done.fetch_add(planned - counted);  // an invalid case ends early
      progress.cases_done.fetch_add(1);
      cv.notify_all();
    }
    std::lock_guard<std::mutex> lk(mu);
    ++finished_workers;
    cv.notify_all();
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back(work);
  {
    std::unique_lock<std::mutex> lk(mu);
    const auto every = std::chrono::duration<double>(report_every_s);
    while (finished_workers < workers) {
      cv.wait_for(lk, every);
      if (report && finished_workers < workers) {
        lk.unlock();
        report(progress);
        lk.lock();
      }
    }
  }
  for (auto& th : threads) th.join();
  if (report) report(progress);
  return results;
}

}  // namespace fjm::sweep

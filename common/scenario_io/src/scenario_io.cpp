// YAML scenario files <-> fjm::Scenario (see fjm/scenario_io.hpp for the schema).
#include "fjm/scenario_io.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace fjm {
namespace {

// ---------------------------------------------------------------------------------------------
// Parsing helpers

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string idx(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

// A short, one-line rendering of a node for "got ..." in messages.
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return "an empty value";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar: break;
  }
  std::string out = "'";
  const std::string& text = n.Scalar();
  std::size_t shown = 0;
  for (char ch : text) {
    if (++shown > 40) {
      out += "...";
      break;
    }
    if (ch == '\n')
      out += "\\n";
    else if (ch == '\t')
      out += "\\t";
    else if (static_cast<unsigned char>(ch) < 0x20)
      out += '?';
    else
      out += ch;
  }
  return out + "'";
}

[[noreturn]] void type_error(const std::string& key, const std::string& expected,
                             const YAML::Node& n, const std::string& extra = "") {
  throw ScenarioError(key, "expected " + expected + ", got " + describe(n) + extra);
}

double to_double(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) type_error(key, "a number", n);
  std::string text = n.Scalar();
  // YAML 1.2 core schema spellings of the non-finite values.
  static const char* const kNan[] = {".nan", ".NaN", ".NAN"};
  static const char* const kInf[] = {".inf", ".Inf", ".INF"};
  for (const char* s : kNan)
    if (text == s) return std::numeric_limits<double>::quiet_NaN();
  for (const char* s : kInf) {
    if (text == s || text == std::string("+") + s) return std::numeric_limits<double>::infinity();
    if (text == std::string("-") + s) return -std::numeric_limits<double>::infinity();
  }
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') {
    ++first;
    if (first != last && (*first == '+' || *first == '-')) type_error(key, "a number", n);
  }
  double v = 0;
  const auto r = std::from_chars(first, last, v, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) type_error(key, "a number", n, " (out of range)");
  if (r.ec != std::errc() || r.ptr != last || first == last) type_error(key, "a number", n);
  return v;
}

int to_int(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) type_error(key, "an integer", n);
  const std::string& text = n.Scalar();
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  long long v = 0;
  const auto r = std::from_chars(first, last, v, 10);
  if (r.ec == std::errc::result_out_of_range ||
      (r.ec == std::errc() && (v < std::numeric_limits<int>::min() ||
                               v > std::numeric_limits<int>::max())))
    type_error(key, "an integer", n, " (out of range)");
  if (r.ec != std::errc() || r.ptr != last || first == last) type_error(key, "an integer", n);
  return static_cast<int>(v);
}

std::uint64_t to_uint64(const YAML::Node& n, const std::string& key) {
  const char* what = "an unsigned 64-bit integer";
  if (!n.IsScalar()) type_error(key, what, n);
  const std::string& text = n.Scalar();
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  std::uint64_t v = 0;
  const auto r = std::from_chars(first, last, v, 10);
  if (r.ec == std::errc::result_out_of_range) type_error(key, what, n, " (out of range)");
  if (r.ec != std::errc() || r.ptr != last || first == last) type_error(key, what, n);
  return v;
}

std::string to_string_value(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) type_error(key, "a string", n);
  return n.Scalar();
}

template <std::size_t N>
std::array<double, N> to_array(const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != N)
    throw ScenarioError(key, "expected a sequence of " + std::to_string(N) + " numbers, got " +
                                 (n.IsSequence() ? "a sequence of " + std::to_string(n.size())
                                                 : describe(n)));
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = to_double(n[i], idx(key, i));
  return out;
}

// A mapping node at `path`, checked on construction: only `allowed` keys, no duplicates.
class Map {
 public:
  Map(const YAML::Node& node, std::string path, std::initializer_list<const char*> allowed,
      const std::string& what_if_root = "")
      : node_(node), path_(std::move(path)) {
    if (!node.IsMap()) {
      if (path_.empty()) type_error(what_if_root, "a mapping of scenario keys", node);
      type_error(path_, "a mapping", node);
    }
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        throw ScenarioError(path_.empty() ? what_if_root : path_,
                            "keys must be plain strings, got " + describe(kv.first));
      const std::string& k = kv.first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) throw ScenarioError(join(path_, k), "unknown key");
      if (!seen.insert(k).second) throw ScenarioError(join(path_, k), "duplicate key");
    }
  }

  bool has(const char* k) const { return static_cast<bool>(node_[k]); }
  std::string key(const char* k) const { return join(path_, k); }

  YAML::Node required(const char* k) const {
    YAML::Node n = node_[k];
    if (!n) throw ScenarioError(key(k), "missing required key");
    return n;
  }

  double num(const char* k) const { return to_double(required(k), key(k)); }
  double num_or(const char* k, double def) const { return has(k) ? num(k) : def; }

 private:
  YAML::Node node_;
  std::string path_;
};

Method parse_method(const YAML::Node& n, const std::string& key) {
  const std::string v = to_string_value(n, key);
  if (v == "M1") return Method::M1;
  if (v == "M2") return Method::M2;
  if (v == "M3") return Method::M3;
  throw ScenarioError(key, "unknown method " + describe(n) + " (expected M1, M2 or M3)");
}

Switching parse_switching(const YAML::Node& n, const std::string& key) {
  const std::string v = to_string_value(n, key);
  if (v == "tanh") return Switching::Tanh;
  if (v == "sign") return Switching::Sign;
  throw ScenarioError(key, "unknown switching " + describe(n) + " (expected tanh or sign)");
}

DeltaLaw parse_delta_law(const YAML::Node& n, const std::string& key) {
  const std::string v = to_string_value(n, key);
  if (v == "abs") return DeltaLaw::Abs;
  if (v == "smooth") return DeltaLaw::Smooth;
  throw ScenarioError(key, "unknown delta_law " + describe(n) + " (expected abs or smooth)");
}

ViolationPolicy parse_policy(const YAML::Node& n, const std::string& key) {
  const std::string v = to_string_value(n, key);
  if (v == "abort") return ViolationPolicy::Abort;
  if (v == "monitor") return ViolationPolicy::Monitor;
  throw ScenarioError(key, "unknown on_violation " + describe(n) + " (expected abort or monitor)");
}

PlantParams parse_plant(const YAML::Node& node) {
  const Map m(node, "plant",
              {"M", "L", "K", "I", "J", "g", "u_min", "u_max", "initial_state", "initial_drift"});
  PlantParams p;
  p.M = m.num("M");
  p.L = m.num("L");
  p.K = m.num("K");
  p.I = m.num("I");
  p.J = m.num("J");
  p.g = m.num("g");
  p.u_min = m.num("u_min");
  p.u_max = m.num("u_max");
  p.initial_state = to_array<4>(m.required("initial_state"), m.key("initial_state"));
  if (m.has("initial_drift")) {
    const Map d(m.required("initial_drift"), m.key("initial_drift"), {"std", "seed"});
    InitialDrift drift;
    drift.std = to_array<4>(d.required("std"), d.key("std"));
    drift.seed = to_uint64(d.required("seed"), d.key("seed"));
    p.initial_drift = drift;
  }
  return p;
}

// `node` is null when the scenario has no model section: every value is the plant's.
ModelParams parse_model(const YAML::Node* node, const PlantParams& p) {
  ModelParams md{p.M, p.L, p.K, p.I, p.J, p.g};
  if (node == nullptr) return md;
  const Map m(*node, "model", {"M", "L", "K", "I", "J", "g"});
  md.M = m.num_or("M", p.M);
  md.L = m.num_or("L", p.L);
  md.K = m.num_or("K", p.K);
  md.I = m.num_or("I", p.I);
  md.J = m.num_or("J", p.J);
  md.g = m.num_or("g", p.g);
  return md;
}

ReferenceSpec parse_reference(const YAML::Node& node) {
  const Map m(node, "reference", {"offset", "terms"});
  ReferenceSpec r;
  r.offset = m.num_or("offset", 0.0);
  const YAML::Node terms = m.required("terms");
  if (!terms.IsSequence()) type_error(m.key("terms"), "a sequence of terms", terms);
  for (std::size_t j = 0; j < terms.size(); ++j) {
    const Map t(terms[j], idx(m.key("terms"), j),
                {"amplitude", "amplitude_per_iteration", "frequency", "frequency_per_iteration",
                 "phase"});
    ReferenceTerm term;
    term.amplitude = t.num("amplitude");
    term.amplitude_per_iteration = t.num_or("amplitude_per_iteration", 0.0);
    term.frequency = t.num("frequency");
    term.frequency_per_iteration = t.num_or("frequency_per_iteration", 0.0);
    term.phase = t.num_or("phase", 0.0);
    r.terms.push_back(term);
  }
  return r;
}

Timing parse_timing(const YAML::Node& node) {
  const Map m(node, "timing", {"T", "dt", "Ts", "iterations"});
  Timing t;
  t.T = m.num("T");
  t.dt = m.num("dt");
  t.Ts = m.num("Ts");
  t.iterations = to_int(m.required("iterations"), m.key("iterations"));
  return t;
}

ControllerParams parse_controller(const YAML::Node& node) {
  const Map m(node, "controller",
              {"method", "c1", "lambda", "iota", "zeta", "eta", "alpha", "beta", "kc", "switching",
               "delta_law", "on_violation", "fuzzy_width"});
  ControllerParams c;
  c.method = parse_method(m.required("method"), m.key("method"));
  const bool m3 = c.method == Method::M3;
  const std::string mname = to_string(c.method);

  c.c1 = m.num("c1");
  c.lambda = to_array<3>(m.required("lambda"), m.key("lambda"));
  c.iota = m.num("iota");
  c.zeta = m.num("zeta");
  c.eta = m.num("eta");
  if (m3) {
    for (const char* k : {"alpha", "beta"})
      if (m.has(k)) throw ScenarioError(m.key(k), "not used by method M3");
  } else {
    c.alpha = m.num("alpha");
    c.beta = m.num("beta");
  }
  if (c.method == Method::M1 || m.has("kc")) c.kc = m.num("kc");
  if (m.has("switching")) c.switching = parse_switching(m.required("switching"), m.key("switching"));
  if (m.has("delta_law")) c.delta_law = parse_delta_law(m.required("delta_law"), m.key("delta_law"));
  if (c.method == Method::M1) {
    if (m.has("on_violation"))
      c.on_violation = parse_policy(m.required("on_violation"), m.key("on_violation"));
  } else {
    c.on_violation = ViolationPolicy::Monitor;
    if (m.has("on_violation") &&
        parse_policy(m.required("on_violation"), m.key("on_violation")) ==
            ViolationPolicy::Abort)
      throw ScenarioError(m.key("on_violation"),
                          "only M1 aborts on violation (got 'abort' for method " + mname + ")");
  }
  c.fuzzy_width = m.num_or("fuzzy_width", 0.01);
  return c;
}

std::string default_name(const std::string& source_name) {
  if (source_name.empty() || source_name.front() == '<') return "scenario";
  const std::string stem = std::filesystem::path(source_name).stem().string();
  return stem.empty() ? "scenario" : stem;
}

// ---------------------------------------------------------------------------------------------
// Dump helpers

// 17 significant digits (exact round trip), always recognisable as a float ("2.0", not "2").
std::string fmt(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

template <std::size_t N>
std::string fmt(const std::array<double, N>& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + fmt(a[i]);
  return s + "]";
}

std::string quote(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

// Everything but the name line; the hash is computed over this.
std::string dump_body(const Scenario& s) {
  std::ostringstream o;
  const PlantParams& p = s.plant;
  o << "plant:\n"
    << "  M: " << fmt(p.M) << "\n"
    << "  L: " << fmt(p.L) << "\n"
    << "  K: " << fmt(p.K) << "\n"
    << "  I: " << fmt(p.I) << "\n"
    << "  J: " << fmt(p.J) << "\n"
    << "  g: " << fmt(p.g) << "\n"
    << "  u_min: " << fmt(p.u_min) << "\n"
    << "  u_max: " << fmt(p.u_max) << "\n"
    << "  initial_state: " << fmt(p.initial_state) << "\n";
  if (p.initial_drift)
    o << "  initial_drift:\n"
      << "    std: " << fmt(p.initial_drift->std) << "\n"
      << "    seed: " << std::to_string(p.initial_drift->seed) << "\n";
  const ModelParams& m = s.model;
  o << "model:\n"
    << "  M: " << fmt(m.M) << "\n"
    << "  L: " << fmt(m.L) << "\n"
    << "  K: " << fmt(m.K) << "\n"
    << "  I: " << fmt(m.I) << "\n"
    << "  J: " << fmt(m.J) << "\n"
    << "  g: " << fmt(m.g) << "\n";
  o << "reference:\n"
    << "  offset: " << fmt(s.reference.offset) << "\n";
  if (s.reference.terms.empty()) {
    o << "  terms: []\n";
  } else {
    o << "  terms:\n";
    for (const ReferenceTerm& t : s.reference.terms)
      o << "    - amplitude: " << fmt(t.amplitude) << "\n"
        << "      amplitude_per_iteration: " << fmt(t.amplitude_per_iteration) << "\n"
        << "      frequency: " << fmt(t.frequency) << "\n"
        << "      frequency_per_iteration: " << fmt(t.frequency_per_iteration) << "\n"
        << "      phase: " << fmt(t.phase) << "\n";
  }
  const Timing& t = s.timing;
  o << "timing:\n"
    << "  T: " << fmt(t.T) << "\n"
    << "  dt: " << fmt(t.dt) << "\n"
    << "  Ts: " << fmt(t.Ts) << "\n"
    << "  iterations: " << std::to_string(t.iterations) << "\n";
  const ControllerParams& c = s.controller;
  const bool m1 = c.method == Method::M1;
  o << "controller:\n"
    << "  method: " << to_string(c.method) << "\n"
    << "  c1: " << fmt(c.c1) << "\n"
    << "  lambda: " << fmt(c.lambda) << "\n"
    << "  iota: " << fmt(c.iota) << "\n"
    << "  zeta: " << fmt(c.zeta) << "\n"
    << "  eta: " << fmt(c.eta) << "\n";
  if (c.method != Method::M3)
    o << "  alpha: " << fmt(c.alpha) << "\n"
      << "  beta: " << fmt(c.beta) << "\n";
  if (c.kc) o << "  kc: " << fmt(*c.kc) << "\n";
  o << "  switching: " << (c.switching == Switching::Sign ? "sign" : "tanh") << "\n"
    << "  delta_law: " << (c.delta_law == DeltaLaw::Smooth ? "smooth" : "abs") << "\n"
    << "  on_violation: "
    << (m1 && c.on_violation == ViolationPolicy::Abort ? "abort" : "monitor") << "\n"
    << "  fuzzy_width: " << fmt(c.fuzzy_width) << "\n";
  return o.str();
}

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char ch : text) {
    h ^= static_cast<unsigned char>(ch);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name) {
  const std::string& src = source_name.empty() ? std::string("<string>") : source_name;
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(yaml_text);
  } catch (const YAML::Exception& e) {
    const std::string where = e.mark.is_null() ? std::string()
                                               : " at line " + std::to_string(e.mark.line + 1) +
                                                     ", column " + std::to_string(e.mark.column + 1);
    throw ScenarioError(src, "YAML syntax error" + where + ": " + e.msg);
  }
  if (docs.empty()) throw ScenarioError(src, "expected a mapping of scenario keys, got an empty document");
  if (docs.size() > 1)
    throw ScenarioError(src, "expected a single YAML document, got " + std::to_string(docs.size()));

  Scenario s;
  try {
    const YAML::Node& root = docs.front();
    if (root.IsNull()) throw ScenarioError(src, "expected a mapping of scenario keys, got an empty document");
    const Map top(root, "", {"name", "plant", "model", "reference", "timing", "controller"}, src);
    s.name = top.has("name") ? to_string_value(top.required("name"), "name") : default_name(src);
    s.plant = parse_plant(top.required("plant"));
    const YAML::Node model = top.has("model") ? top.required("model") : YAML::Node();
    s.model = parse_model(top.has("model") ? &model : nullptr, s.plant);
    s.reference = parse_reference(top.required("reference"));
    s.timing = parse_timing(top.required("timing"));
    s.controller = parse_controller(top.required("controller"));
  } catch (const YAML::Exception& e) {
    // Not expected (all access is checked); keep the one-line ScenarioError contract anyway.
    throw ScenarioError(src, std::string("YAML error: ") + e.msg);
  }
  validate(s);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(path, "cannot open file (is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, "cannot open file");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, "cannot read file");
  return parse_scenario(buf.str(), path);
}

std::string scenario_to_yaml(const Scenario& s) {
  return "name: " + quote(s.name) + "\n" + dump_body(s);
}

std::uint64_t scenario_hash(const Scenario& s) { return fnv1a64(dump_body(s)); }

std::string scenario_hash_hex(const Scenario& s) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(scenario_hash(s)));
  return buf;
}

}  // namespace fjm

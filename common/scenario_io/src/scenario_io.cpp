// YAML scenario files <-> fjm::Scenario (see fjm/scenario_io/scenario_io.hpp for the schema).
#include "fjm/scenario_io/scenario_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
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
#include <variant>
#include <vector>

#include "fjm/core/arm_controller.hpp"
#include "fjm/core/laws.hpp"
#include "fjm/core/scenario_keys.hpp"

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
  Map(const YAML::Node& node, std::string path, const std::vector<std::string>& allowed,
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
      for (const std::string& a : allowed) ok = ok || k == a;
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

// The keys of `fields`, then `more`: the allowed keys of a section.
template <class... Fs>
std::vector<std::string> keys_of(std::initializer_list<const char*> more, const Fs&... fields) {
  std::vector<std::string> out;
  (
      [&] {
        for (const auto& f : fields) out.push_back(f.key);
      }(),
      ...);
  for (const char* k : more) out.push_back(k);
  return out;
}

// Reads the declared fields of one section into `out`. With `defaults`, every field is optional
// and defaults to the value in *defaults (model: the plant's).
template <class T>
void read_fields(const Map& m, const std::vector<Field<T>>& fields, T& out,
                 const T* defaults = nullptr) {
  for (const Field<T>& f : fields) {
    if (defaults && !m.has(f.key)) {
      std::visit([&](auto ref) { out.*ref = defaults->*ref; }, f.ref);
      continue;
    }
    if (!f.required && !m.has(f.key)) {
      if (const auto* d = std::get_if<double T::*>(&f.ref)) out.*(*d) = f.def;
      continue;
    }
    const YAML::Node n = m.required(f.key);
    const std::string key = m.key(f.key);
    if (const auto* d = std::get_if<double T::*>(&f.ref))
      out.*(*d) = to_double(n, key);
    else if (const auto* i = std::get_if<int T::*>(&f.ref))
      out.*(*i) = to_int(n, key);
    else if (const auto* u = std::get_if<std::uint64_t T::*>(&f.ref))
      out.*(*u) = to_uint64(n, key);
    else if (const auto* a = std::get_if<std::array<double, 4> T::*>(&f.ref))
      out.*(*a) = to_array<4>(n, key);
  }
}

int parse_choice(const YAML::Node& n, const std::string& key, const char* what,
                 const std::vector<const char*>& names);

PlantParams parse_plant(const YAML::Node& node) {
  const Map m(node, "plant",
              keys_of({"initial_drift", "measurement"}, flexible_joint_fields(), plant_fields()));
  PlantParams p;
  read_fields(m, flexible_joint_fields(), static_cast<FlexibleJointParams&>(p));
  read_fields(m, plant_fields(), p);
  if (m.has("initial_drift")) {
    const Map d(m.required("initial_drift"), m.key("initial_drift"), keys_of({}, drift_fields()));
    InitialDrift drift;
    read_fields(d, drift_fields(), drift);
    p.initial_drift = drift;
  }
  // --- plant.measurement (every key optional; an empty block {} means exact measurement) ---
  if (m.has("measurement")) {
    const YAML::Node node_m = m.required("measurement");
    Measurement meas;
    if (!node_m.IsNull()) {
      const Map d(node_m, m.key("measurement"),
                  keys_of({kMeasurementVelocityKey}, measurement_fields()));
      read_fields(d, measurement_fields(), meas);
      if (d.has(kMeasurementVelocityKey))
        meas.velocity = static_cast<VelocitySource>(
            parse_choice(d.required(kMeasurementVelocityKey), d.key(kMeasurementVelocityKey),
                         kMeasurementVelocityKey, measurement_velocity_choices()));
    }
    p.measurement = meas;
  }
  return p;
}

// `node` is null when the scenario has no model section: every value is the plant's.
ModelParams parse_model(const YAML::Node* node, const PlantParams& p) {
  const FlexibleJointParams& plant = p;
  if (node == nullptr) return plant;
  const Map m(*node, "model", keys_of({}, flexible_joint_fields()));
  ModelParams md;
  read_fields(m, flexible_joint_fields(), md, &plant);
  return md;
}

ReferenceSpec parse_reference(const YAML::Node& node, const std::string& path = "reference") {
  const Map m(node, path, keys_of({"terms"}, reference_fields()));
  ReferenceSpec r;
  read_fields(m, reference_fields(), r);
  const YAML::Node terms = m.required("terms");
  if (!terms.IsSequence()) type_error(m.key("terms"), "a sequence of terms", terms);
  for (std::size_t j = 0; j < terms.size(); ++j) {
    const Map t(terms[j], idx(m.key("terms"), j), keys_of({}, term_fields()));
    ReferenceTerm term;
    read_fields(t, term_fields(), term);
    r.terms.push_back(term);
  }
  return r;
}

Timing parse_timing(const YAML::Node& node) {
  const Map m(node, "timing", keys_of({}, timing_fields()));
  Timing t;
  read_fields(m, timing_fields(), t);
  return t;
}

// "'sat' (expected tanh or sign)"-style choice of `names`; returns the index.
int parse_choice(const YAML::Node& n, const std::string& key, const char* what,
                 const std::vector<const char*>& names) {
  const std::string v = to_string_value(n, key);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (v == names[i]) return static_cast<int>(i);
  std::string expected;
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ")) + std::string(names[i]);
  throw ScenarioError(key, std::string("unknown ") + what + " " + describe(n) + " (expected " +
                               expected + ")");
}

// Every key any registered law (or the controller itself) declares: anything else is unknown.
std::vector<std::string> every_controller_key() {
  std::vector<std::string> out;
  for (const ControllerKey& k : controller_level_keys()) out.push_back(k.key);
  for (const LawSpec* law : registered_laws())
    for (const ControllerKey& k : law->keys)
      if (std::find(out.begin(), out.end(), k.key) == out.end()) out.push_back(k.key);
  return out;
}

ControllerParams parse_controller(const YAML::Node& node) {
  const std::vector<std::string> every = every_controller_key();
  std::vector<std::string> allowed = every;
  allowed.push_back("model_adaptation");  // optional block (any method)
  const Map m(node, "controller", allowed);
  ControllerParams c;
  const YAML::Node method = m.required("method");
  const LawSpec* law = find_law(to_string_value(method, m.key("method")));
  if (!law)
    throw ScenarioError(m.key("method"),
                        "unknown method " + describe(method) + " (expected " + law_names() + ")");
  c.method = Method(law->name);
  const bool enforced = law->constraint == LawSpec::Constraint::Enforced;
  const std::vector<const ControllerKey*> keys = controller_keys(*law);
  for (const std::string& k : every) {
    const bool used = std::any_of(keys.begin(), keys.end(),
                                  [&](const ControllerKey* d) { return k == d->key; });
    if (!used && m.has(k.c_str()))
      throw ScenarioError(m.key(k.c_str()), std::string("not used by method ") + law->name);
  }
  for (const ControllerKey* k : keys) {
    const char* name = k->key;
    switch (k->kind) {
      case KeyKind::Method:
        break;
      case KeyKind::Number:
        set_number(*k, c, k->required ? m.num(name) : m.num_or(name, k->def));
        break;
      case KeyKind::Lambda:
        c.lambda = to_array<3>(m.required(name), m.key(name));
        break;
      case KeyKind::Kc:
        if (enforced || m.has(name)) c.kc = m.num(name);
        break;
      case KeyKind::Choice:
        if (m.has(name)) k->set(c, parse_choice(m.required(name), m.key(name), name, k->choices));
        break;
      case KeyKind::Violation: {
        const bool has = m.has(name);
        const auto policy = [&] {
          return parse_choice(m.required(name), m.key(name), name, k->choices) == 0
                     ? ViolationPolicy::Abort
                     : ViolationPolicy::Monitor;
        };
        if (enforced) {
          if (has) c.on_violation = policy();
        } else {
          c.on_violation = ViolationPolicy::Monitor;
          if (has && policy() == ViolationPolicy::Abort)
            throw ScenarioError(m.key(name), "only " + law_names(true) +
                                                 " aborts on violation (got 'abort' for method " +
                                                 law->name + ")");
        }
        break;
      }
    }
  }
  // --- model adaptation: controller.model_adaptation (absent: the nominal model) ---
  if (m.has("model_adaptation")) {
    const Map a(m.required("model_adaptation"), m.key("model_adaptation"),
                keys_of({}, model_adaptation_fields()));
    ModelAdaptation ma;
    read_fields(a, model_adaptation_fields(), ma);
    c.model_adaptation = ma;
  }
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

// Writes the declared fields: "<indent>key: value\n" (the first line with `first` instead).
template <class T>
void write_fields(std::ostream& o, const std::vector<Field<T>>& fields, const T& v,
                  const std::string& indent, const std::string& first) {
  bool at_first = true;
  for (const Field<T>& f : fields) {
    o << (at_first ? first : indent) << f.key << ": ";
    at_first = false;
    if (const auto* d = std::get_if<double T::*>(&f.ref))
      o << fmt(v.*(*d));
    else if (const auto* i = std::get_if<int T::*>(&f.ref))
      o << std::to_string(v.*(*i));
    else if (const auto* u = std::get_if<std::uint64_t T::*>(&f.ref))
      o << std::to_string(v.*(*u));
    else if (const auto* a = std::get_if<std::array<double, 4> T::*>(&f.ref))
      o << fmt(v.*(*a));
    o << "\n";
  }
}

template <class T>
void write_fields(std::ostream& o, const std::vector<Field<T>>& fields, const T& v,
                  const std::string& indent) {
  write_fields(o, fields, v, indent, indent);
}

// Everything but the name line; the hash is computed over this.
std::string dump_body(const Scenario& s) {
  std::ostringstream o;
  const PlantParams& p = s.plant;
  o << "plant:\n";
  write_fields(o, flexible_joint_fields(), static_cast<const FlexibleJointParams&>(p), "  ");
  write_fields(o, plant_fields(), p, "  ");
  if (p.initial_drift) {
    o << "  initial_drift:\n";
    write_fields(o, drift_fields(), *p.initial_drift, "    ");
  }
  if (p.measurement) {  // absent: nothing written (the dump and hash of older scenarios stay)
    o << "  measurement:\n";
    write_fields(o, measurement_fields(), *p.measurement, "    ");
    o << "    " << kMeasurementVelocityKey << ": "
      << measurement_velocity_choices().at(static_cast<std::size_t>(p.measurement->velocity))
      << "\n";
  }
  o << "model:\n";
  write_fields(o, flexible_joint_fields(), s.model, "  ");
  o << "reference:\n";
  {
    std::vector<Field<ReferenceSpec>> f;  // (ramp_iterations only when set)
    for (const Field<ReferenceSpec>& x : reference_fields())
      if (f.size() < kReferenceDumpedAlways ||
          double(s.reference.*std::get<int ReferenceSpec::*>(x.ref)) != x.def)
        f.push_back(x);
    write_fields(o, f, s.reference, "  ");
  }
  if (s.reference.terms.empty()) {
    o << "  terms: []\n";
  } else {
    o << "  terms:\n";
    for (const ReferenceTerm& t : s.reference.terms)
      write_fields(o, term_fields(), t, "      ", "    - ");
  }
  o << "timing:\n";
  write_fields(o, timing_fields(), s.timing, "  ");
  const ControllerParams& c = s.controller;
  const LawSpec* law = find_law(c.method.name());
  if (!law)
    throw ScenarioError("controller.method", std::string("unknown method '") + c.method.name() +
                                                 "' (expected " + law_names() + ")");
  const bool enforced = law->constraint == LawSpec::Constraint::Enforced;
  o << "controller:\n";
  for (const ControllerKey* k : controller_keys(*law)) {
    switch (k->kind) {
      case KeyKind::Method:
        o << "  " << k->key << ": " << law->name << "\n";
        break;
      case KeyKind::Number:
        // (an option added after the paper is written only when not at its default)
        if (!k->dump_default && number_value(*k, c) == k->def) break;
        o << "  " << k->key << ": " << fmt(number_value(*k, c)) << "\n";
        break;
      case KeyKind::Lambda:
        o << "  " << k->key << ": " << fmt(c.lambda) << "\n";
        break;
      case KeyKind::Kc:
        if (c.kc) o << "  " << k->key << ": " << fmt(*c.kc) << "\n";
        break;
      case KeyKind::Choice:
        if (!k->dump_default && k->get(c) == 0) break;
        o << "  " << k->key << ": " << k->choices.at(static_cast<std::size_t>(k->get(c))) << "\n";
        break;
      case KeyKind::Violation:
        o << "  " << k->key << ": "
          << (enforced && c.on_violation == ViolationPolicy::Abort ? "abort" : "monitor") << "\n";
        break;
    }
  }
  if (c.model_adaptation) {  // omitted when absent (existing scenarios byte for byte)
    o << "  model_adaptation:\n";
    std::vector<Field<ModelAdaptation>> f;
    for (const Field<ModelAdaptation>& x : model_adaptation_fields())
      if (f.size() < kModelAdaptationDumpedAlways ||
          (*c.model_adaptation).*std::get<double ModelAdaptation::*>(x.ref) != x.def)
        f.push_back(x);
    write_fields(o, f, *c.model_adaptation, "    ");
  }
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

// How many YAML documents the text holds, from its document markers: a line starting with "---"
// or "..." followed by a blank or the end of the line (a marker at column 0 is never inside a
// scalar). Only whether it is more than one matters.
int count_documents(const std::string& text) {
  int docs = 0;
  bool in_doc = false;  // content seen since the last marker that opened or closed a document
  bool ended = true;    // before the first document, or after "..."
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    auto marker = [&](const char* m) {
      return line.compare(0, 3, m) == 0 &&
             (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    };
    if (marker("---")) {
      if (in_doc || !ended) ++docs;  // the document before it ends here
      in_doc = false;
      ended = false;
      const std::size_t rest = line.find_first_not_of(" \t\r", 3);
      if (rest != std::string::npos && line[rest] != '#') in_doc = true;
      continue;
    }
    if (marker("...")) {
      if (in_doc || !ended) ++docs;
      in_doc = false;
      ended = true;
      continue;
    }
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' || line[first] == '%') continue;
    in_doc = true;
  }
  if (in_doc) ++docs;
  return docs;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name) {
  const std::string& src = source_name.empty() ? std::string("<string>") : source_name;
  std::vector<YAML::Node> docs;
  try {
    // Not YAML::LoadAll: in yaml-cpp 0.7 it can loop forever, growing without bound, on a few
    // malformed bytes ("\n,i\n,i": jbeder/yaml-cpp#1040, found by tests/fuzz), and this text
    // may come from the wire (a resume request). Load reads the first document; the markers say
    // whether there are more.
    const int n = count_documents(yaml_text);
    if (n > 1)
      throw ScenarioError(src, "expected a single YAML document, got " + std::to_string(n));
    docs.push_back(YAML::Load(yaml_text));
  } catch (const YAML::Exception& e) {
    const std::string where = e.mark.is_null() ? std::string()
                                               : " at line " + std::to_string(e.mark.line + 1) +
                                                     ", column " + std::to_string(e.mark.column + 1);
    throw ScenarioError(src, "YAML syntax error" + where + ": " + e.msg);
  }
  if (docs.empty()) throw ScenarioError(src, "expected a mapping of scenario keys, got an empty document");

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

// ---------------------------------------------------------------------------------------------
// Arm scenarios (plant.links)

namespace {

constexpr const char* kLinkKeys[] = {"m", "l", "lc", "I", "K", "J", "u_min", "u_max"};

std::vector<double> to_list(const YAML::Node& n, const std::string& key, int count) {
  if (!n.IsSequence() || int(n.size()) != count)
    throw ScenarioError(key, "expected a sequence of " + std::to_string(count) +
                                 " numbers (one per link), got " +
                                 (n.IsSequence() ? "a sequence of " + std::to_string(n.size()) : describe(n)));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(to_double(n[i], idx(key, i)));
  return out;
}

// One link: every key required in the plant; in the model each defaults to the plant's.
Link parse_link(const YAML::Node& node, const std::string& path, const Link* defaults) {
  std::vector<std::string> allowed(std::begin(kLinkKeys), std::end(kLinkKeys) - (defaults ? 2 : 0));
  const Map m(node, path, allowed);
  Link L = defaults ? *defaults : Link{};
  double* fields[] = {&L.m, &L.l, &L.lc, &L.I, &L.K, &L.J, &L.u_min, &L.u_max};
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    const char* k = kLinkKeys[i];
    if (defaults && !m.has(k)) continue;
    *fields[i] = m.num(k);
  }
  return L;
}

ArmParams parse_links(const YAML::Node& node, const std::string& path, const ArmParams* plant) {
  ArmParams a;
  const Map m(node, path, plant ? std::vector<std::string>{"g", "links"}
                                : std::vector<std::string>{"g", "links", "initial_state"});
  a.g = plant ? m.num_or("g", plant->g) : m.num("g");
  const YAML::Node links = plant && !m.has("links") ? YAML::Node() : m.required("links");
  if (!links) return ArmParams{plant->links, a.g};
  if (!links.IsSequence() || links.size() == 0) type_error(m.key("links"), "a sequence of links", links);
  if (plant && links.size() != plant->links.size())
    throw ScenarioError(m.key("links"), std::to_string(links.size()) + " links, the plant has " +
                                            std::to_string(plant->links.size()));
  for (std::size_t i = 0; i < links.size(); ++i)
    a.links.push_back(parse_link(links[i], idx(m.key("links"), i), plant ? &plant->links[i] : nullptr));
  return a;
}

// plant.initial_state: {q, q_dot, theta, theta_dot}, one number per joint each; theta may be
// 'balance' (theta = q + K^-1 g(q): at rest against gravity).
ArmState parse_arm_initial_state(const YAML::Node& node, const ArmParams& p, bool& balance) {
  const Map m(node, "plant.initial_state", {"q", "q_dot", "theta", "theta_dot"});
  const int n = p.n();
  ArmState x;
  const auto fill = [&](const char* k, JointVec<double>& out) {
    const std::vector<double> v = to_list(m.required(k), m.key(k), n);
    for (int j = 0; j < n; ++j) out[std::size_t(j)] = v[std::size_t(j)];
  };
  fill("q", x.q);
  fill("q_dot", x.qd);
  fill("theta_dot", x.thd);
  const YAML::Node th = m.required("theta");
  balance = th.IsScalar() && th.Scalar() == "balance";
  if (balance) {
    x.th = gravity_balance(p, x.q);
  } else {
    fill("theta", x.th);
  }
  return x;
}

std::string fmt_list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(v[i]);
  return out + "]";
}

}  // namespace

bool is_arm_scenario(const std::string& yaml_text) {
  // Most files are single-joint ones: no YAML parse for a text without the key.
  if (yaml_text.find("links") == std::string::npos) return false;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    return root.IsMap() && root["plant"] && root["plant"].IsMap() && root["plant"]["links"];
  } catch (const YAML::Exception&) {
    return false;
  }
}

ArmScenario parse_arm_scenario(const std::string& yaml_text, const std::string& source_name) {
  const std::string& src = source_name.empty() ? std::string("<string>") : source_name;
  YAML::Node root;
  try {
    if (count_documents(yaml_text) > 1) throw ScenarioError(src, "expected a single YAML document");
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(src, "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  ArmScenario s;
  try {
    const Map top(root, "", {"name", "plant", "model", "reference", "timing", "controller"}, src);
    s.name = top.has("name") ? to_string_value(top.required("name"), "name") : default_name(src);
    const YAML::Node plant = top.required("plant");
    s.plant = parse_links(plant, "plant", nullptr);
    if (s.plant.n() > kMaxJoints)
      throw ScenarioError("plant.links", "at most " + std::to_string(kMaxJoints) + " links (got " +
                                             std::to_string(s.plant.n()) + ")");
    const int n = s.plant.n();
    s.initial_state = parse_arm_initial_state(
        Map(plant, "plant", {"g", "links", "initial_state"}).required("initial_state"), s.plant,
        s.theta_balance);
    s.model = top.has("model") ? parse_links(top.required("model"), "model", &s.plant) : s.plant;
    const Map ref(top.required("reference"), "reference", {"joints"});
    const YAML::Node joints = ref.required("joints");
    if (!joints.IsSequence()) type_error(ref.key("joints"), "a sequence of joint references", joints);
    for (std::size_t j = 0; j < joints.size(); ++j)
      s.reference.push_back(parse_reference(joints[j], idx(ref.key("joints"), j)));
    s.timing = parse_timing(top.required("timing"));
    // The controller section of one joint, but kc is a list and channel_gain is the arm's.
    YAML::Node c = YAML::Clone(top.required("controller"));
    if (!c.IsMap()) type_error("controller", "a mapping", c);
    if (c["channel_gain"]) {
      s.channel_gain = to_double(c["channel_gain"], "controller.channel_gain");
      c.remove("channel_gain");
    }
    if (c["kc"]) {
      const std::vector<double> kc = to_list(c["kc"], "controller.kc", n);
      s.kc = kc;
      c["kc"] = kc[0];
    }
    s.controller = parse_controller(c);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(src, std::string("YAML error: ") + e.msg);
  }
  validate(s);
  return s;
}

ArmScenario load_arm_scenario_file(const std::string& path) {
  std::optional<ArmScenario> s = load_if_arm_scenario_file(path);
  if (!s) throw ScenarioError(path, "not an arm scenario (no plant.links), or cannot open file");
  return *s;
}

std::optional<ArmScenario> load_if_arm_scenario_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buf;
  buf << in.rdbuf();
  if (!is_arm_scenario(buf.str())) return std::nullopt;
  return parse_arm_scenario(buf.str(), path);
}

std::string arm_scenario_to_yaml(const ArmScenario& s) {
  std::ostringstream o;
  o << "name: " << quote(s.name) << "\n";
  const auto links = [&](const ArmParams& a, bool bounds) {
    o << "  g: " << fmt(a.g) << "\n  links:\n";
    for (const Link& L : a.links) {
      o << "    - {m: " << fmt(L.m) << ", l: " << fmt(L.l) << ", lc: " << fmt(L.lc) << ", I: " << fmt(L.I)
        << ", K: " << fmt(L.K) << ", J: " << fmt(L.J);
      if (bounds) o << ", u_min: " << fmt(L.u_min) << ", u_max: " << fmt(L.u_max);
      o << "}\n";
    }
  };
  const int n = s.n();
  const auto col = [&](const JointVec<double>& v) {
    return fmt_list(std::vector<double>(v.begin(), v.begin() + n));
  };
  o << "plant:\n";
  links(s.plant, true);
  o << "  initial_state:\n    q: " << col(s.initial_state.q) << "\n    q_dot: " << col(s.initial_state.qd)
    << "\n    theta: " << (s.theta_balance ? std::string("balance") : col(s.initial_state.th))
    << "\n    theta_dot: " << col(s.initial_state.thd) << "\n";
  o << "model:\n";
  links(s.model, false);
  o << "reference:\n  joints:\n";
  for (const ReferenceSpec& r : s.reference) {
    o << "    - offset: " << fmt(r.offset) << "\n";
    if (r.ramp_iterations != 0) o << "      ramp_iterations: " << r.ramp_iterations << "\n";  // only when set
    o << "      terms:\n";
    for (const ReferenceTerm& t : r.terms)
      o << "        - {amplitude: " << fmt(t.amplitude) << ", amplitude_per_iteration: "
        << fmt(t.amplitude_per_iteration) << ", frequency: " << fmt(t.frequency)
        << ", frequency_per_iteration: " << fmt(t.frequency_per_iteration) << ", phase: " << fmt(t.phase) << "}\n";
  }
  // The timing and controller sections as the single-joint dump writes them (kc: the list).
  Scenario one;
  one.timing = s.timing;
  one.controller = s.controller;
  one.controller.kc.reset();
  one.plant.M = one.plant.L = one.plant.K = one.plant.I = one.plant.J = one.plant.g = 1;
  one.model = one.plant;
  const std::string body = dump_body(one);
  const std::size_t t = body.find("timing:");
  o << body.substr(t);
  if (!s.kc.empty()) o << "  kc: " << fmt_list(s.kc) << "\n";
  if (s.channel_gain > 0) o << "  channel_gain: " << fmt(s.channel_gain) << "\n";
  return o.str();
}

std::uint64_t arm_scenario_hash(const ArmScenario& s) {
  const std::string y = arm_scenario_to_yaml(s);
  return fnv1a64(y.substr(y.find('\n') + 1));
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

// The scenario keys, declared once: the YAML parser and the canonical dump (fjm_scenario_io) and
// validate() (here, in the core) all walk these declarations, so that a key is named in one place.
//
// - Field<T>: one scalar or array key of a plain section (plant, model, reference, a reference
//   term, timing, plant.initial_drift), with its storage in T, whether it is required (or its
//   default), and its rule. The sections' structure (which sections exist, the terms sequence,
//   the optional drift block, model defaulting to the plant) stays in the parser and the dump.
// - ControllerKey: one key of the controller section. The section is method + the
//   controller-level keys (lambda, kc, on_violation, fuzzy_width) + the keys the scenario's law
//   declares (fjm/core/laws.hpp: LawSpec::keys), written in `rank` order.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "fjm/core/scenario.hpp"

namespace fjm {

// The value rules; each throws ScenarioError(key, "must be > 0 (got -1)") and the like.
enum class Check {
  None,         // any value (unsigned integers: the parser already checked the type)
  Finite,       // a finite number
  Positive,     // > 0
  NonNegative,  // >= 0
  OpenUnit,     // in (0, 1)
  AtLeastOne,   // an integer >= 1
};

// Applies `c` to `v` (finite first, for every floating-point rule).
void check_value(Check c, const std::string& key, double v);

// "key[i]".
std::string indexed_key(const std::string& key, std::size_t i);

template <class T>
struct Field {
  // The storage: a number, an int, an unsigned 64-bit integer or four numbers.
  using Ref = std::variant<double T::*, int T::*, std::uint64_t T::*, std::array<double, 4> T::*>;
  const char* key;
  Ref ref;
  bool required;
  double def;  // the value of an absent optional number
  Check check;
};

// Checks every field of `value` (keys `prefix.key`, array elements `prefix.key[i]`).
template <class T>
void check_fields(const std::vector<Field<T>>& fields, const std::string& prefix, const T& value) {
  for (const Field<T>& f : fields) {
    const std::string key = prefix + "." + f.key;
    if (const auto* d = std::get_if<double T::*>(&f.ref)) {
      check_value(f.check, key, value.*(*d));
    } else if (const auto* i = std::get_if<int T::*>(&f.ref)) {
      check_value(f.check, key, double(value.*(*i)));
    } else if (const auto* a = std::get_if<std::array<double, 4> T::*>(&f.ref)) {
      const auto& arr = value.*(*a);
      for (std::size_t j = 0; j < arr.size(); ++j) check_value(f.check, indexed_key(key, j), arr[j]);
    }
  }
}

// plant.M .. plant.g and model.M .. model.g: required in plant, model's default to the plant's.
const std::vector<Field<FlexibleJointParams>>& flexible_joint_fields();
// plant's other keys (u_min, u_max, initial_state), after M..g.
const std::vector<Field<PlantParams>>& plant_fields();
// plant.initial_drift block (std, seed).
const std::vector<Field<InitialDrift>>& drift_fields();
// --- plant.measurement block (angle_resolution, noise_std, seed: all optional, defaults 0) and
// its choice key velocity (measured | difference, default measured). -------------------------
const std::vector<Field<Measurement>>& measurement_fields();
inline constexpr const char* kMeasurementVelocityKey = "velocity";
// VelocitySource's names in order (the first is the default).
const std::vector<const char*>& measurement_velocity_choices();
// --- end of measurement ------------------------------------------------------------------------
// controller.model_adaptation block (model adaptation; fjm/core/identifier.hpp).
const std::vector<Field<ModelAdaptation>>& model_adaptation_fields();
// The block's first keys (filter_bandwidth .. reanchor_time) are always dumped; the later ones
// only when they differ from their default, so that the canonical dump and the hash of a
// scenario written before them stay byte for byte.
inline constexpr std::size_t kModelAdaptationDumpedAlways = 5;
// reference's keys before the terms sequence (offset, ramp_iterations).
const std::vector<Field<ReferenceSpec>>& reference_fields();
// The first (offset) is always dumped; the later ones (options beyond the paper) only when they
// differ from their default, so that existing scenarios keep their dump and hash.
inline constexpr std::size_t kReferenceDumpedAlways = 1;
// the keys of one reference.terms[j].
const std::vector<Field<ReferenceTerm>>& term_fields();
// timing.
const std::vector<Field<Timing>>& timing_fields();

// How a controller key is read, checked and written.
enum class KeyKind {
  Method,     // controller.method: a registered law's name
  Number,     // a number (`field`, or a law's own value in ControllerParams::law_values)
  Lambda,     // three numbers that make s^3 + l3 s^2 + l2 s + l1 Hurwitz
  Kc,         // optional number; required by a law that enforces the constraint (M1)
  Choice,     // one of `choices` (an enum stored in ControllerParams through get/set)
  Violation,  // on_violation: abort | monitor; only an enforcing law may abort
};

struct ControllerKey {
  const char* key;
  KeyKind kind;
  // Place in the controller section of the canonical dump (ascending; the built-in keys use
  // 0..120 in steps of 10, a law's own keys go after them: 200 and up).
  int rank;
  // Number: the ControllerParams field, or nullptr for a law's own key (law_values[key]).
  double ControllerParams::*field = nullptr;
  bool required = true;  // Number: required, or optional with `def`
  double def = 0;
  Check check = Check::Finite;
  // Choice: the names of the enum's values in order (default: the first one).
  std::vector<const char*> choices = {};
  int (*get)(const ControllerParams&) = nullptr;
  void (*set)(ControllerParams&, int) = nullptr;
  // False for an option added after the paper: the canonical dump writes it only when its value
  // differs from the default (so that existing scenarios keep their dump and hash).
  bool dump_default = true;
};

// A law's own numeric key (stored in ControllerParams::law_values): e.g.
//   own_number("gamma", Check::Positive)            required
//   own_number("gamma", Check::Positive, 0.5)       optional, default 0.5
ControllerKey own_number(const char* key, Check check);
ControllerKey own_number(const char* key, Check check, double def);

// The controller-level keys (method, lambda, kc, on_violation, fuzzy_width, on_abort).
const std::vector<ControllerKey>& controller_level_keys();

// The shared law keys (stored in ControllerParams' fields), for the laws' declarations.
namespace keys {
const ControllerKey& c1();         // required, > 0
const ControllerKey& iota();       // required, > 0
const ControllerKey& zeta();       // required, (0, 1)
const ControllerKey& eta();        // required, > 0
const ControllerKey& alpha();      // required, (0, 1)
const ControllerKey& beta();       // required, > 0
const ControllerKey& switching();  // tanh | sign, default tanh
const ControllerKey& delta_law();  // abs | smooth, default abs
// Options beyond the paper (lasting learning), dumped only when not at their default:
const ControllerKey& delta_max();      // >= 0, default 0 (no bound)
const ControllerKey& theta_max();      // >= 0, default 0 (no bound)
const ControllerKey& theta_leakage();  // >= 0, default 0
const ControllerKey& theta_leakage_perp();  // >= 0, default 0
const ControllerKey& learning_form();  // mixed | direct, default mixed
const ControllerKey& q_filter_tau();   // > 0, default 0.01
}  // namespace keys

// A number key's value in c: its field, or law_values[key] (absent: the default of an optional
// key, NaN for a required one).
double number_value(const ControllerKey& k, const ControllerParams& c);
void set_number(const ControllerKey& k, ControllerParams& c, double v);

}  // namespace fjm

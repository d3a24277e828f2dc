// YAML scenario files <-> fjm::Scenario, the canonical dump and the scenario hash.
//
// Schema (every key below is the only one accepted at its level; any other key is an error):
//
//   name: string                      optional; default: the file stem, or "scenario"
//   plant:                            required
//     M, L, K, I, J, g: number        required
//     u_min, u_max: number            required
//     initial_state: [4 numbers]      required
//     initial_drift:                  optional (default: no drift)
//       std: [4 numbers]              required in the block
//       seed: unsigned 64-bit integer required in the block
//     measurement:                    optional (default: the controller sees the true state)
//       angle_resolution: number      optional, default 0 (no quantisation), >= 0
//       noise_std: [4 numbers]        optional, default [0, 0, 0, 0], each >= 0
//       seed: unsigned 64-bit integer optional, default 0
//       velocity: measured | difference   optional, default measured
//   model:                            optional; M, L, K, I, J, g each optional (default: plant's)
//   reference:                        required
//     offset: number                  optional, default 0
//     ramp_iterations: integer >= 0   optional, default 0 (N > 0: the motion of iteration k
//                                     about y_d(0) scaled by min(1, (k + 1) / N); beyond the paper)
//     terms:                          required, a sequence of mappings:
//       - amplitude: number           required
//         amplitude_per_iteration     optional, default 0
//         frequency: number           required
//         frequency_per_iteration     optional, default 0
//         phase: number               optional, default 0
//   timing:                           required
//     T, dt, Ts: number; iterations: integer     all required
//   controller:                       required; the keys come from the law registry
//                                     (fjm/core/laws.hpp): method, the controller-level keys and the
//                                     keys the method's law declares (LawSpec::keys)
//     method: M1 | M2 | M3 | ...      required: a registered law's name
//     lambda: [3 numbers]             required for every method
//     kc: number                      required by a law that enforces the constraint (M1);
//                                     optional for the others (monitor only)
//     on_violation: abort | monitor   optional; enforcing law (M1) default abort; the others
//                                     only 'monitor' (their default, ViolationPolicy::Monitor)
//     fuzzy_width: number             optional, default 0.01
//     the built-in laws' keys (fjm/core/scenario_keys.hpp, keys::):
//     c1, iota, zeta, eta: number     required by M1, M2 and M3
//     alpha, beta: number             required by M1 and M2; an error for M3 ("not used by
//                                     method M3": so is any key only other laws declare)
//     switching: tanh | sign          optional, default tanh (accepted for M2, which ignores it)
//     delta_law: abs | smooth         optional, default abs (only M1 uses it)
//     options beyond the paper (deploy/docs/learning.md; written by the dump only when
//     not at their default, so that scenarios without them keep their dump and hash):
//     on_abort: hold | last_completed optional, default hold (every method)
//     learning_mode: learn | freeze | learn_until   optional, default learn (every method;
//                                     fjm/core/learning_mode.hpp)
//     learn_until_improvement: number >= 0   optional, default 1 [%]
//     learn_until_iterations: whole number >= 1   optional, default 3
//     learn_until_resume: number >= 0 optional, default 0 (J threshold; 0: only an abort)
//     delta_max: number >= 0          optional, default 0 = no bound (M1, M2, M3)
//     theta_max, theta_leakage, theta_leakage_perp: number >= 0   optional, default 0 (M1, M2)
//     learning_form: mixed | direct   optional, default mixed (M1, M2)
//     q_filter_tau: number > 0        optional, default 0.01 (M1, M2; used by direct)
//     model_adaptation:               optional block (default: none = the nominal
//                                     model, the contract); fjm/core/identifier.hpp
//       filter_bandwidth: number      optional, default 100 [rad/s]
//       prior_std: number             optional, default 0.3 (relative)
//       accel_noise: number           optional, default 0.05 [rad/s^2]
//       forgetting: number            optional, default 1 (in (0, 1])
//       reanchor_time: number         optional, default 0 [s] (0: never; else < Ts)
//       reanchor_threshold: number    optional, default 0 (>= 0; > 0: re-anchor only if the
//                                     estimates moved by more than this relative amount)
//
// Every key is declared once (fjm/core/scenario_keys.hpp for the sections, each law's file for its
// keys); the parser, validate() and the canonical dump below all walk those declarations.
// Numbers accept YAML's .nan / .inf / -.inf so that validate() reports them as non-finite.
// Flow and block styles are both accepted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "fjm/core/arm_controller.hpp"
#include "fjm/core/scenario.hpp"

namespace fjm {

// Parses a scenario from YAML text and then calls validate(). Throws ScenarioError (one line,
// naming the key) for YAML syntax errors (key = source_name, with line/column), missing required
// keys, unknown keys, wrong types, unknown enum values and every validate() failure.
// When `name` is absent it defaults to the stem of source_name ("dir/foo.yaml" -> "foo"), or to
// "scenario" when source_name is empty or starts with '<' (e.g. the default "<string>").
Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name = "<string>");

// Reads and parses a file; the name defaults to the file stem. An unreadable file throws
// ScenarioError(path, "cannot open file").
Scenario load_scenario_file(const std::string& path);

// Canonical dump: block style, fixed key order (the declarations' order; in the controller
// section the keys' rank), every key explicit (defaults included), doubles
// with 17 significant digits, so that parse_scenario(scenario_to_yaml(s)) == s field by field for
// any scenario that parse_scenario produced. Omitted only when they carry no value: kc when
// absent, plant.initial_drift and plant.measurement when absent, the keys the law does not declare (alpha/beta for
// M3). For a law that does not enforce the constraint (M2/M3) on_violation is always written as
// 'monitor' (they never abort).
std::string scenario_to_yaml(const Scenario& s);

// FNV-1a 64 of scenario_to_yaml(s) WITHOUT its first line (the `name:` line): renaming a
// scenario does not change its hash; changing any other dumped value does. Two scenarios that
// differ only in a value the dump omits or normalizes (see scenario_to_yaml) hash the same.
std::uint64_t scenario_hash(const Scenario& s);

// scenario_hash(s) as 16 lowercase hex digits.
std::string scenario_hash_hex(const Scenario& s);

// --- Arm scenarios (an n-link arm, fjm/core/arm_controller.hpp) ----------------------------
// A scenario whose plant has `links` is an arm:
//
//   plant:
//     g: number                       required
//     links:                          required, 1 to 7 mappings, joint 1 first:
//       - {m, l, lc, I, K, J, u_min, u_max}   numbers, all required (I about the joint)
//     initial_state:                  required, one number per joint in each list:
//       q, q_dot, theta_dot: [n numbers]
//       theta: [n numbers] | balance  (balance: theta = q + K^-1 g(q))
//   model:                            optional: g and links (m, l, lc, I, K, J each optional,
//                                     default the plant's; the same number of links)
//   reference:
//     joints: [n references]          each {offset, terms} as the single-joint reference
//   timing:                           as for one joint
//   controller:                       as for one joint, but kc: [n numbers] (one band per
//                                     joint) and channel_gain: number > 0 (optional; default:
//                                     torque units, fjm/core/arm_controller.hpp)
//
// True if the text's plant section has `links` (whatever else is wrong with it).
bool is_arm_scenario(const std::string& yaml_text);
// Parses and validates an arm scenario; ScenarioError (one line, naming the key) otherwise.
ArmScenario parse_arm_scenario(const std::string& yaml_text, const std::string& source_name = "<string>");
ArmScenario load_arm_scenario_file(const std::string& path);
// The file's arm scenario, or nullopt for a single-joint file (not parsed further here). An
// unreadable file is nullopt too: the single-joint loader reports it.
std::optional<ArmScenario> load_if_arm_scenario_file(const std::string& path);
// Canonical dump (every key explicit, 17 significant digits) and its hash without the name line.
std::string arm_scenario_to_yaml(const ArmScenario& s);
std::uint64_t arm_scenario_hash(const ArmScenario& s);

}  // namespace fjm

// Text forms of the per-iteration figures: the JSON line of the golden files and a table row.
// String formatting only (no I/O).
#pragma once

#include <string>

#include "fjm/core/arm_controller.hpp"
#include "fjm/core/controller.hpp"

namespace fjm {

// Shortest round-trip decimal form of x, written the way Python's repr() writes a float
// ("0.0", "1e-05", "0.015187093569690668"), so that the JSON lines compare with the golden files
// character for character. NaN and infinities are written NaN / Infinity / -Infinity.
std::string format_double(double x);

// {"iteration": k, "J": ..., "max_abs_e1_after_Ts": ..., "violated": ..., "delta_T": ...,
//  "theta_T": [...]} plus "abort_tick": i at the end when the iteration aborted, then, with
// f.truth (plant.measurement only), "J_true", "max_abs_e1_true_after_Ts", "max_abs_x1_error",
// then, with f.learning (controller.learning_mode other than learn), "learning": "learn" | "freeze".
std::string figures_to_json(const IterationFigures& f);

// truth: the two columns of the true-state figures (J_true, max |x1 - x1_true|) that table_row
// appends for an iteration with f.truth (scenarios with plant.measurement); learning: the last
// column, the mode the iteration ran in (f.learning).
std::string table_header(bool truth = false, bool learning = false);
std::string table_row(const IterationFigures& f);

// An arm's iteration: {"iteration": k, "violated": ..., ["abort_tick": i, "abort_joint": j,]
// "joints": [{"J", "max_abs_e1_after_Ts", "delta_T", "saturated_ticks", "theta_T"}, ...]}.
std::string arm_figures_to_json(const ArmFigures& f);
// One row per iteration: k, violated, then J_j and delta_hat_j(T) of every joint.
std::string arm_table_header(int joints);
std::string arm_table_row(const ArmFigures& f);

}  // namespace fjm

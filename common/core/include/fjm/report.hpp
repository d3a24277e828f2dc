// Text forms of the per-iteration figures: the JSON line of the golden files and a table row.
// String formatting only (no I/O).
#pragma once

#include <string>

#include "fjm/controller.hpp"

namespace fjm {

// Shortest round-trip decimal form of x, written the way Python's repr() writes a float
// ("0.0", "1e-05", "0.015187093569690668"), so that the JSON lines compare with the golden files
// character for character. NaN and infinities are written NaN / Infinity / -Infinity.
std::string format_double(double x);

// {"iteration": k, "J": ..., "max_abs_e1_after_Ts": ..., "violated": ..., "delta_T": ...,
//  "theta_T": [...]} plus "abort_tick": i at the end when the iteration aborted.
std::string figures_to_json(const IterationFigures& f);

std::string table_header();
std::string table_row(const IterationFigures& f);

}  // namespace fjm

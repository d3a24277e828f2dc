// Running gnuplot from an fjm-ailc program (fjm-history plot, fjm-sweep --plot), with the
// table's exit code kExitGnuplot for "missing" and "failed".
#pragma once

#include <string>
#include <vector>

namespace fjm {

// $FJM_GNUPLOT, else gnuplot on $PATH. Throws ExitError(kExitGnuplot, "gnuplot not found:
// apt-get install gnuplot-nox ...") when there is none.
std::string find_gnuplot();

// Runs `gnuplot script` in `dir` (its output in dir/STEM.gnuplot.log, STEM = script
// without its extension, removed on success),
// then checks that every file of `outputs` (relative to dir) exists and is not empty. Throws
// ExitError(kExitGnuplot, "gnuplot failed on DIR/SCRIPT (exit N): FIRST ERROR LINE; see LOG") or
// "gnuplot wrote no FILE".
void run_gnuplot(const std::string& gnuplot, const std::string& dir, const std::string& script,
                 const std::vector<std::string>& outputs);

// s in single quotes for /bin/sh.
std::string shell_quote(const std::string& s);

}  // namespace fjm

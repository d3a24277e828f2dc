// The top of every fjm-ailc program: command-line parsing with the shared exit codes, and one
// catch-all so that no exception ends a program without a one-line message.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "fjm/cli/exit_codes.hpp"

namespace fjm {

// Parses; on --help / --version returns 0 after printing, on a bad command line prints CLI11's
// message and returns kExitUsage; returns -1 when the program should go on.
int parse_command_line(CLI::App& app, int argc, char** argv);

// Adds the exit-code table to the app's --help footer.
void add_exit_code_footer(CLI::App& app);

// Runs body() and returns its exit code. An ExitError becomes its code, any other std::exception
// kExitError (std::bad_alloc: "out of memory"), anything else kExitError; each reported as one
// line through report (default: "PROGRAM: error: MESSAGE" on stderr).
int guarded_main(const std::string& program, const std::function<int()>& body,
                 const std::function<void(const std::string&)>& report = {});

}  // namespace fjm

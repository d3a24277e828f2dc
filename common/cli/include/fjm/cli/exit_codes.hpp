// One table of exit codes for every fjm-ailc program (fjm-sim, fjm-plant, fjm-controller,
// fjm-memory, fjm-history, fjm-monitor). A code means the same thing in every program; the
// deploy/docs/services.md lists the table. Programs throw fjm::ExitError(code, message) and fjm::guarded_main
// turns it (and any other exception) into one line on stderr and the code.
#pragma once

#include <stdexcept>
#include <string>

namespace fjm {

enum Exit : int {
  kExitOk = 0,
  kExitError = 1,            // any other failure: I/O, SQLite, an internal error
  kExitUsage = 2,            // bad command line or invalid scenario file
  kExitRefused = 3,          // the learning memory refused the run (scenario mismatch, archived run)
  kExitNoMemory = 4,         // no learning memory answered
  kExitMemoryError = 5,      // the memory failed to commit, or the stored history differs
  kExitNoFile = 6,           // the database file does not exist
  kExitNotDatabase = 7,      // not an SQLite file, not an fjm-ailc database, damaged, or cannot be opened
  kExitNewerSchema = 8,      // an fjm-ailc database of a newer schema version than this program
  kExitUnknownRun = 9,       // no such run in the database
  kExitUnknownIteration = 10,  // no such committed iteration
  kExitGnuplot = 11,         // gnuplot missing or failed
  kExitSecurity = 12,        // DDS-Security files missing, unreadable, expired or not matching
  kExitInterrupted = 130,    // SIGINT / SIGTERM before the work was done
};

// The exit codes with their meaning, one per line ("  0  ok"), for --help footers and the README.
const char* exit_code_table();

// A failure with its exit code; what() is one line.
class ExitError : public std::runtime_error {
 public:
  ExitError(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

}  // namespace fjm

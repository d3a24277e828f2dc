#include "fjm/cli/gnuplot.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fjm/cli/exit_codes.hpp"

namespace fjm {

namespace fs = std::filesystem;

namespace {

bool executable(const std::string& p) {
  struct stat sb {};
  return ::stat(p.c_str(), &sb) == 0 && S_ISREG(sb.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

std::string find_gnuplot() {
  if (const char* env = std::getenv("FJM_GNUPLOT"); env && *env) {
    if (executable(env)) return env;
    throw ExitError(kExitGnuplot, std::string("gnuplot not found: apt-get install gnuplot-nox (FJM_GNUPLOT=") +
                              env + " is not an executable)");
  }
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string p = dir + "/gnuplot";
    if (executable(p)) return p;
  }
  throw ExitError(kExitGnuplot, "gnuplot not found: apt-get install gnuplot-nox");
}

void run_gnuplot(const std::string& gnuplot, const std::string& dir, const std::string& script,
                 const std::vector<std::string>& outputs) {
  const std::string log = fs::path(script).stem().string() + ".gnuplot.log";
  const std::string cmd = "cd " + shell_quote(dir) + " && " + shell_quote(gnuplot) + " " +
                          shell_quote(script) + " >" + shell_quote(log) + " 2>&1";
  const int st = std::system(cmd.c_str());
  const fs::path logp = fs::path(dir) / log;
  if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::string first_err, last;
    std::ifstream in(logp);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      last = line;
      if (first_err.empty() && line.find("rror") != std::string::npos) first_err = line;
    }
    const std::string what = first_err.empty() ? last : first_err;
    throw ExitError(kExitGnuplot, "gnuplot failed on " + (fs::path(dir) / script).string() +
                              " (" + (WIFEXITED(st) ? "exit " + std::to_string(WEXITSTATUS(st))
                                                    : std::string("killed")) +
                              ")" + (what.empty() ? "" : ": " + what) + "; see " + logp.string());
  }
  std::error_code ec;
  fs::remove(logp, ec);
  for (const std::string& name : outputs) {
    const fs::path out = fs::path(dir) / name;
    if (!fs::exists(out, ec) || fs::file_size(out, ec) == 0)
      throw ExitError(kExitGnuplot, "gnuplot wrote no " + out.string());
  }
}

}  // namespace fjm

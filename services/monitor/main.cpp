// fjm-monitor: watch a running fjm-ailc cell with another vendor's DDS (Eclipse Cyclone DDS).
//
// The plant, controller and memory use Fast DDS; this program uses only the Cyclone DDS C API
// and the C types idlc generates from idl/fjm.idl. It is both the interoperability proof and an
// example for users who write their own monitor; everything it does is in this directory:
//
//   main.cpp      the command line,
//   monitor.cpp   1. a participant on the domain (Cyclone reads its network settings from
//                    $CYCLONEDDS_URI, e.g. deploy/cyclonedds_loopback.xml),
//                 2. the two topics with the names and types of fjm.idl,
//                 3. one reader each, with QoS compatible with the controller's writers
//                    (monitor.hpp),
//                 4. a waitset loop that takes what arrived and prints it.
//
// Exit status: 0 after --iterations K summaries or on SIGINT / SIGTERM, 1 after --timeout
// without data, 2 on a DDS error, 130 on a signal before the K summaries of --iterations.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "fjm/cli/cli.hpp"
#include "monitor.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

void add_options(CLI::App& app, fjm::monitor::Options& o) {
  app.add_option("--domain", o.domain, "DDS domain id (default: $FJM_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--run-id", o.run_id, "Only this run (default: all runs)");
  app.add_option("--every", o.every,
                 "Print the tracking error of ticks with tick % N == 0 (default 100)")
      ->check(CLI::Range(1, 1000000000));
  app.add_flag("--csv", o.csv,
               "CSV instead of the aligned table (rows start with the record kind)");
  app.add_option("--iterations", o.iterations,
                 "Exit 0 after the summaries of K distinct iterations (default: until a signal)")
      ->check(CLI::Range(1, 1000000000));
  app.add_option("--timeout", o.timeout,
                 "Exit 1 if no sample (of the selected run) arrives for S seconds (default: none)")
      ->check(CLI::PositiveNumber);
  app.add_option("--security", o.security,
                 "DDS-Security with Cyclone's plugins: the directory made by "
                 "deploy/security/make-pki.sh (identity DIR/viewer) or one viewer identity's "
                 "directory (default: $FJM_SECURITY; 'none' or unset: unauthenticated)")
      ->envname("FJM_SECURITY");
  fjm::add_exit_code_footer(app);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-monitor: prints the tracking error and the iteration summaries of a running fjm-ailc\n"
      "cell, read with Eclipse Cyclone DDS. Network settings: $CYCLONEDDS_URI (e.g.\n"
      "file://.../deploy/cyclonedds_loopback.xml); without it Cyclone's defaults (multicast)."};
  fjm::monitor::Options o;
  add_options(app, o);
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;

  if (o.domain < 0) {
    const char* env = std::getenv("FJM_DOMAIN");
    const std::optional<int> domain = fjm::monitor::domain_from_env(env);
    if (!domain) {
      std::fprintf(stderr, "fjm-monitor: FJM_DOMAIN='%s' is not a domain id 0..232\n", env);
      return fjm::kExitUsage;
    }
    o.domain = *domain;
  }
  if (o.security == "none") o.security.clear();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return fjm::monitor::run(o, g_stop);
}

#include "fjm/cli/cli.hpp"

#include <cstdio>
#include <new>

namespace fjm {

const char* exit_code_table() {
  return "Exit codes (the same in every fjm-ailc program):\n"
         "    0  ok\n"
         "    1  error (I/O, SQLite, internal)\n"
         "    2  bad command line or invalid scenario file\n"
         "    3  the learning memory refused the run\n"
         "    4  no learning memory answered\n"
         "    5  the memory failed to commit, or the stored history differs\n"
         "    6  the database file does not exist\n"
         "    7  not an fjm-ailc database (or damaged, or cannot be opened)\n"
         "    8  database of a newer schema version\n"
         "    9  unknown run\n"
         "   10  unknown iteration\n"
         "   11  gnuplot missing or failed\n"
         "   12  DDS-Security setup (a file missing, unreadable, expired or not matching)\n"
         "  130  interrupted (SIGINT / SIGTERM)\n";
}

void add_exit_code_footer(CLI::App& app) { app.footer(exit_code_table()); }

int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help / version / the error
    return rc == 0 ? kExitOk : kExitUsage;
  }
  return -1;
}

int guarded_main(const std::string& program, const std::function<int()>& body,
                 const std::function<void(const std::string&)>& report) {
  auto say = [&](const std::string& m) {
    if (report)
      report(m);
    else
      std::fprintf(stderr, "%s: error: %s\n", program.c_str(), m.c_str());
  };
  try {
    return body();
  } catch (const ExitError& e) {
    say(e.what());
    return e.code();
  } catch (const std::bad_alloc&) {
    say("out of memory");
    return kExitError;
  } catch (const std::exception& e) {
    say(e.what());
    return kExitError;
  } catch (...) {
    say("unknown exception");
    return kExitError;
  }
}

}  // namespace fjm

// fjm_cli: the exit-code table, command-line parsing with those codes, the catch-all of every
// program's main and the shell quoting of the gnuplot runner. No process, no DDS.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjm/cli/cli.hpp"
#include "fjm/cli/exit_codes.hpp"
#include "fjm/cli/gnuplot.hpp"

namespace {

// argv for CLI11 from a list of words (the program name first).
struct Argv {
  explicit Argv(std::vector<std::string> words) : words_(std::move(words)) {
    for (auto& w : words_) ptrs_.push_back(w.data());
  }
  int argc() const { return static_cast<int>(ptrs_.size()); }
  char** argv() { return ptrs_.data(); }

 private:
  std::vector<std::string> words_;
  std::vector<char*> ptrs_;
};

TEST(ExitCodes, TableListsEveryCode) {
  const std::string table = fjm::exit_code_table();
  for (int code : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 130}) {
    const std::string cell = " " + std::to_string(code) + "  ";
    EXPECT_NE(table.find(cell), std::string::npos) << "code " << code << " missing:\n" << table;
  }
}

TEST(ParseCommandLine, GoesOnAfterAGoodCommandLine) {
  CLI::App app{"test"};
  int n = 0;
  app.add_option("--n", n);
  Argv a({"prog", "--n", "7"});
  EXPECT_EQ(fjm::parse_command_line(app, a.argc(), a.argv()), -1);
  EXPECT_EQ(n, 7);
}

TEST(ParseCommandLine, HelpIsOk) {
  CLI::App app{"test"};
  fjm::add_exit_code_footer(app);
  EXPECT_NE(app.help().find("Exit codes"), std::string::npos);
  Argv a({"prog", "--help"});
  testing::internal::CaptureStdout();
  const int rc = fjm::parse_command_line(app, a.argc(), a.argv());
  testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, fjm::kExitOk);
}

TEST(ParseCommandLine, BadFlagIsUsage) {
  int n = 0;
  for (std::vector<std::string> words :
       {std::vector<std::string>{"prog", "--no-such-flag"}, {"prog", "--n", "seven"}}) {
    CLI::App fresh{"test"};
    fresh.add_option("--n", n);
    Argv a(words);
    testing::internal::CaptureStderr();
    const int rc = fjm::parse_command_line(fresh, a.argc(), a.argv());
    testing::internal::GetCapturedStderr();
    EXPECT_EQ(rc, fjm::kExitUsage) << words[1];
  }
}

TEST(GuardedMain, ReturnsTheBodysCode) {
  std::vector<std::string> said;
  auto report = [&](const std::string& m) { said.push_back(m); };
  EXPECT_EQ(fjm::guarded_main("p", [] { return 0; }, report), 0);
  EXPECT_EQ(fjm::guarded_main("p", [] { return 4; }, report), 4);
  EXPECT_TRUE(said.empty());
}

TEST(GuardedMain, EachExceptionBecomesOneLineAndItsCode) {
  std::vector<std::string> said;
  auto report = [&](const std::string& m) { said.push_back(m); };
  EXPECT_EQ(fjm::guarded_main(
                "p", []() -> int { throw fjm::ExitError(fjm::kExitUnknownRun, "no run x"); }, report),
            fjm::kExitUnknownRun);
  EXPECT_EQ(fjm::guarded_main("p", []() -> int { throw std::runtime_error("disk full"); }, report),
            fjm::kExitError);
  EXPECT_EQ(fjm::guarded_main("p", []() -> int { throw std::bad_alloc(); }, report),
            fjm::kExitError);
  EXPECT_EQ(fjm::guarded_main("p", []() -> int { throw 42; }, report), fjm::kExitError);
  ASSERT_EQ(said.size(), 4u);
  EXPECT_EQ(said[0], "no run x");
  EXPECT_EQ(said[1], "disk full");
  EXPECT_EQ(said[2], "out of memory");
  EXPECT_EQ(said[3], "unknown exception");
}

TEST(GuardedMain, DefaultReportIsProgramErrorMessageOnStderr) {
  testing::internal::CaptureStderr();
  const int rc = fjm::guarded_main(
      "fjm-x", []() -> int { throw fjm::ExitError(fjm::kExitNoFile, "no such file"); });
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, fjm::kExitNoFile);
  EXPECT_EQ(err, "fjm-x: error: no such file\n");
}

TEST(ShellQuote, QuotesForSh) {
  EXPECT_EQ(fjm::shell_quote("plain"), "'plain'");
  EXPECT_EQ(fjm::shell_quote("a b"), "'a b'");
  EXPECT_EQ(fjm::shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(fjm::shell_quote(""), "''");
}

TEST(FindGnuplot, EnvironmentOverridesAndIsChecked) {
  const char* old = std::getenv("FJM_GNUPLOT");
  const std::string saved = old ? old : "";
  setenv("FJM_GNUPLOT", "/bin/sh", 1);
  EXPECT_EQ(fjm::find_gnuplot(), "/bin/sh");
  setenv("FJM_GNUPLOT", "/nonexistent/gnuplot", 1);
  try {
    fjm::find_gnuplot();
    ADD_FAILURE() << "a missing FJM_GNUPLOT was accepted";
  } catch (const fjm::ExitError& e) {
    EXPECT_EQ(e.code(), fjm::kExitGnuplot);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/gnuplot"), std::string::npos) << e.what();
  }
  if (old)
    setenv("FJM_GNUPLOT", saved.c_str(), 1);
  else
    unsetenv("FJM_GNUPLOT");
}

}  // namespace

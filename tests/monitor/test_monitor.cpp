// fjm-monitor's printing and its $FJM_DOMAIN rule (services/monitor/monitor.hpp), without DDS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "monitor.hpp"

namespace {

using fjm::monitor::Printer;

// What `print` writes through a Printer (csv or table), as text.
template <class F>
std::string printed(bool csv, F&& print) {
  char* buf = nullptr;
  std::size_t size = 0;
  std::FILE* f = open_memstream(&buf, &size);
  {
    Printer p(csv, f);
    print(p);
  }
  std::fclose(f);
  std::string out(buf, size);
  std::free(buf);
  return out;
}

fjm_TrackingError tracking(int tick) {
  fjm_TrackingError e{};
  std::strcpy(e.run_id, "r1");
  e.iteration = 2;
  e.tick = tick;
  e.t = 0.001 * tick;
  e.y_d = 0.1;
  e.x1 = 0.30000000000000004;
  e.e1 = -0.0;
  e.e_r = 0.5;
  e.eps1 = 2.0;
  e.s = 3.5;
  e.lower = std::numeric_limits<double>::quiet_NaN();
  e.upper = std::numeric_limits<double>::infinity();
  e.u = -1.25;
  e.u_sat = -1.25;
  return e;
}

fjm_IterationSummary summary() {
  fjm_IterationSummary s{};
  std::strcpy(s.run_id, "r1");
  s.iteration = 2;
  s.J = 0.125;
  s.max_abs_e1_after_Ts = 1e-3;
  s.violated = true;
  s.abort_tick = -1;
  s.delta_T = 1.5;
  s.wall_time_s = 0.25;
  s.ticks = 1000;
  return s;
}

TEST(MonitorDomain, FromTheEnvironment) {
  EXPECT_EQ(fjm::monitor::domain_from_env(nullptr), 0);
  EXPECT_EQ(fjm::monitor::domain_from_env(""), 0);
  EXPECT_EQ(fjm::monitor::domain_from_env("7"), 7);
  EXPECT_EQ(fjm::monitor::domain_from_env("232"), 232);
  EXPECT_FALSE(fjm::monitor::domain_from_env("233"));
  EXPECT_FALSE(fjm::monitor::domain_from_env("-1"));
  EXPECT_FALSE(fjm::monitor::domain_from_env("1x"));
}

TEST(MonitorNumbers, RoundTripOrNan) {
  EXPECT_EQ(fjm::monitor::num(0.1), "0.10000000000000001");
  EXPECT_EQ(fjm::monitor::num(-0.0), "-0");
  EXPECT_EQ(fjm::monitor::num(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(fjm::monitor::num(-std::numeric_limits<double>::infinity()), "nan");
  EXPECT_EQ(fjm::monitor::num(2.0, "%.3f"), "2.000");
}

// The headers and the rows tests/monitor/check_monitor_csv.py reads.
TEST(MonitorPrinter, CsvHeadersAndRows) {
  const std::string out = printed(true, [](Printer& p) {
    p.tracking(tracking(100));
    p.summary(summary());
  });
  EXPECT_EQ(out,
            "tracking,run_id,iteration,tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat\n"
            "summary,run_id,iteration,J,max_abs_e1_after_Ts,violated,abort_tick,delta_T,"
            "wall_time_s,ticks\n"
            "tracking,r1,2,100,0.10000000000000001,0.10000000000000001,0.30000000000000004,-0,"
            "0.5,2,3.5,nan,nan,-1.25,-1.25\n"
            "summary,r1,2,0.125,0.001,1,-1,1.5,0.25,1000\n");
}

// The table: its header before the first tracking row and again after each summary.
TEST(MonitorPrinter, TableHeaderAgainAfterASummary) {
  const std::string out = printed(false, [](Printer& p) {
    p.tracking(tracking(0));
    p.tracking(tracking(100));
    p.summary(summary());
    p.tracking(tracking(0));
  });
  std::size_t headers = 0;
  for (std::size_t at = out.find("run "); at != std::string::npos; at = out.find("run ", at + 1))
    ++headers;
  EXPECT_EQ(headers, 2u) << out;
  EXPECT_NE(out.find("== summary"), std::string::npos) << out;
  EXPECT_NE(out.find("1.250000e-01"), std::string::npos) << out;  // J, %.6e
  EXPECT_NE(out.find(" yes "), std::string::npos) << out;
  // run, k, tick, t, then the 10 signals.
  const std::size_t first_row = out.find('\n') + 1;
  const std::string row = out.substr(first_row, out.find('\n', first_row) - first_row);
  int columns = 0;
  bool in_word = false;
  for (char c : row) {
    if (c != ' ' && !in_word) ++columns;
    in_word = c != ' ';
  }
  EXPECT_EQ(columns, 4 + 10) << row;
}

}  // namespace

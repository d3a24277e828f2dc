// Captures spdlog's default logger in a test: the log lines while the capture lives (the default
// logger is restored afterwards), to check what a node says.
#pragma once

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <sstream>
#include <string>

namespace fjm::testing {

class LogCapture {
 public:
  LogCapture() : prev_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>(
        "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(out_));
    logger->set_pattern("%v");
    logger->set_level(spdlog::level::info);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(prev_); }
  std::string text() const { return out_.str(); }
  int count(const std::string& what) const {
    int c = 0;
    const std::string t = text();
    for (auto p = t.find(what); p != std::string::npos; p = t.find(what, p + 1)) ++c;
    return c;
  }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> prev_;
};

}  // namespace fjm::testing

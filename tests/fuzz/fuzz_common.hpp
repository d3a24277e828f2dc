// Shared by the node fuzz targets and the seed generator (tests/fuzz).
//
// Input format of a node target (structure-aware: a sequence of samples, each decoded by fastcdr
// the way Fast DDS decodes a received payload, then handed to the node's handler):
//
//   byte 0            setup flags of the target (e.g. memory: bit 0 = create the run first)
//   then records:     kind (1 byte, taken modulo the target's number of kinds)
//                     fix  (1 byte: bits asking the harness to overwrite some fields with the
//                           values the node expects: run id, iteration, attempt, request id;
//                           so that mutated samples reach the deep paths)
//                     advance (1 byte: ms the manual clock moves before the event)
//                     length (2 bytes, little endian), then `length` bytes of payload:
//                     the CDR encapsulation (4 bytes) and the serialised sample
//
// A payload that fastcdr cannot decode is dropped: NotEnoughMemoryException as Fast DDS's
// generated PubSubType::deserialize drops it; BadParamException (e.g. a bad encapsulation
// byte) escapes take_next_sample and is caught and logged by fjm_transport's reader callback
// (common/transport/src/reader.cpp), so the node never sees that sample either.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>

#include "fjm/core/scenario.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

namespace fjm::fuzz {

// Fix bits of a record.
constexpr std::uint8_t kFixRun = 1;        // run_id := the node's run id
constexpr std::uint8_t kFixProgress = 2;   // iteration / attempt / tick / request id := expected
constexpr std::uint8_t kFixShape = 4;      // target specific (e.g. a trial START of the right shape)

constexpr const char* kRunId = "fuzz";

struct Record {
  std::uint8_t kind = 0;
  std::uint8_t fix = 0;
  std::uint8_t advance_ms = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

class RecordReader {
 public:
  RecordReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  bool next(Record& r) {
    if (end_ - p_ < 5) return false;
    r.kind = p_[0];
    r.fix = p_[1];
    r.advance_ms = p_[2];
    std::size_t len = std::size_t(p_[3]) | (std::size_t(p_[4]) << 8);
    p_ += 5;
    if (len > std::size_t(end_ - p_)) len = std::size_t(end_ - p_);
    r.data = p_;
    r.size = len;
    p_ += len;
    return true;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

// As fjmPubSubTypes.cxx: FastBuffer over the payload, DDS_CDR, encapsulation, then the type.
template <class T>
bool decode(const std::uint8_t* data, std::size_t size, T& out) {
  std::vector<char> copy(data, data + size);  // Fast DDS hands a mutable buffer
  eprosima::fastcdr::FastBuffer buffer(copy.data(), copy.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.read_encapsulation();
    out.deserialize(cdr);
  } catch (eprosima::fastcdr::exception::NotEnoughMemoryException&) {
    return false;
  } catch (eprosima::fastcdr::exception::Exception&) {
    return false;  // BadParamException: see above
  }
  return true;
}

// As fjmPubSubTypes.cxx's serialize (little endian).
template <class T>
std::vector<std::uint8_t> encode(const T& sample) {
  std::vector<char> buf(T::getCdrSerializedSize(sample) + 4 + 64);
  eprosima::fastcdr::FastBuffer buffer(buf.data(), buf.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  sample.serialize(cdr);
  return std::vector<std::uint8_t>(buf.begin(), buf.begin() + long(cdr.getSerializedDataLength()));
}

inline void append_record(std::vector<std::uint8_t>& out, std::uint8_t kind, std::uint8_t fix,
                          std::uint8_t advance_ms, const std::vector<std::uint8_t>& payload) {
  if (payload.size() > 0xffff) std::abort();
  out.push_back(kind);
  out.push_back(fix);
  out.push_back(advance_ms);
  out.push_back(std::uint8_t(payload.size() & 0xff));
  out.push_back(std::uint8_t(payload.size() >> 8));
  out.insert(out.end(), payload.begin(), payload.end());
}

// The scenario every node target runs: the short M1 of the node tests, 50 ticks per iteration
// (one learning chunk), 3 iterations: small enough for thousands of executions per second.
inline const char* scenario_text() {
  return "name: fuzz\n"
         "plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,\n"
         "        initial_state: [0.5, -0.02, 1.45, -0.05]}\n"
         "reference:\n"
         "  terms:\n"
         "    - {amplitude: 0.5, frequency: 1.0}\n"
         "timing: {T: 0.05, dt: 0.001, Ts: 0.045, iterations: 3}\n"
         "controller: {method: M1, c1: 2.0, lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9,\n"
         "             eta: 10.0, alpha: 0.9, beta: 2.0, kc: 0.6}\n";
}

inline const Scenario& scenario() {
  static const Scenario sc = parse_scenario(scenario_text());
  return sc;
}

// FJM_FUZZ_STRICT=1: also abort on a non-finite number a node publishes
// (any non-finite number in a run is a failure).
inline bool strict() {
  static const bool on = [] {
    const char* v = std::getenv("FJM_FUZZ_STRICT");
    return v && *v && std::strcmp(v, "0") != 0;
  }();
  return on;
}

// A fresh directory for the SQLite files of one fuzz process: in /dev/shm when there is one
// (no disk syncs: the store's commits would otherwise dominate), else in $TMPDIR or /tmp.
inline std::string temp_dir(const char* prefix) {
  struct stat st {};
  std::string base = (stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode)) ? "/dev/shm" : "";
  if (base.empty()) base = std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp";
  std::string tmpl = base + "/" + prefix + "-XXXXXX";
  if (!mkdtemp(tmpl.data())) std::abort();
  return tmpl;
}

inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz oracle failed: %s\n", what);
    std::abort();
  }
}

}  // namespace fjm::fuzz

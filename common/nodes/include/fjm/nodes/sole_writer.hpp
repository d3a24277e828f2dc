// One participant per trial. DDS-Security authenticates identities, not how many participants
// hold one: a second plant or controller with a valid identity of the cell can join a run. Every
// sample of a trial must come from one participant: the states from the plant whose state of the
// trial came first, the commands and ABORT / STOP from the controller that sent the START.
// SoleWriter keeps that participant and refuses the samples of any other: counted, and the first
// of each other participant logged at warn, naming both.
//
// The participant of a sample is sample_source(): the DDS wiring (fjm/app, Fast DDS) sets it
// around each sample callback from the sample's info (the writer's GUID prefix); it is unknown
// for Cyclone DDS services and test ports that do not set it: such samples are never refused.
#pragma once

#include <array>
#include <cstdint>
#include <set>
#include <string>

namespace fjm::nodes {

// A participant: the 12-byte GUID prefix of its writers (no allocation on the per-sample path).
struct Source {
  std::array<unsigned char, 12> prefix{};
  bool known = false;
  bool operator==(const Source& o) const { return known == o.known && prefix == o.prefix; }
  bool operator!=(const Source& o) const { return !(*this == o); }
  bool operator<(const Source& o) const { return prefix < o.prefix; }
};
std::string to_string(const Source& s);  // "01.0f.8a.c3.5e.2b.00.00.01.00.00.00", "unknown"

// The participant that wrote the sample being delivered on this thread (unknown if not set).
const Source& sample_source();
// Sets sample_source() for its lifetime (this thread).
class SampleSourceScope {
 public:
  explicit SampleSourceScope(const Source& s);
  ~SampleSourceScope();
  SampleSourceScope(const SampleSourceScope&) = delete;
  SampleSourceScope& operator=(const SampleSourceScope&) = delete;

 private:
  Source previous_;
};

class SoleWriter {
 public:
  // role: "plant" or "controller", the role of the writers watched (for the log lines).
  explicit SoleWriter(std::string role) : role_(std::move(role)) {}
  // The trial's owner from now on: the sender of the sample being handled (a START).
  void own() { owner_ = sample_source(); }
  // For the samples of trial `trial` (its iteration and attempt): the first participant with one
  // owns the trial; true if the sample is that participant's (or of no known participant).
  // `what` and `n` name a refused sample in the log ("state of tick", 17).
  bool first_of_trial(std::uint64_t trial, const std::string& run_id, const char* what, long n);
  // True if the sample is the owner's (or no owner or no participant is known).
  bool from_owner(const std::string& run_id, const char* what, long n);
  long refused() const { return refused_; }
  const Source& owner() const { return owner_; }
  // "N samples of another participant than the trial's <role> (K participant(s))" ("" when
  // none); K counts each participant refused at least once (an owner of one trial may be refused
  // in another).
  std::string summary() const;

 private:
  bool refuse(const std::string& run_id, const char* what, long n);
  static constexpr std::size_t kMaxNamed = 16;
  std::string role_;
  Source owner_;
  std::uint64_t trial_ = ~std::uint64_t(0);
  long refused_ = 0;
  std::set<Source> warned_;
};

}  // namespace fjm::nodes

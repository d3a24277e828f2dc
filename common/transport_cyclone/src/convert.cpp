#include "fjm/cyclone/convert.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <string>
#include <vector>

namespace fjm::cyclone {

namespace {

// One overload pair per kind of field: put (C++ -> C), get (C -> C++).
template <class S>
void put(S v, S& c) { c = v; }
template <class S>
void get(S c, S& v) { v = c; }

// Bounded string: fixed_string<N> <-> char[N + 1].
template <size_t N, size_t M>
void put(const eprosima::fastrtps::fixed_string<N>& s, char (&c)[M]) {
  static_assert(M == N + 1, "bounded string: the C array holds the bound and a NUL");
  const size_t n = std::min(s.size(), N);
  std::memcpy(c, s.c_str(), n);
  c[n] = '\0';
}
template <size_t N, size_t M>
void get(const char (&c)[M], eprosima::fastrtps::fixed_string<N>& s) {
  static_assert(M == N + 1, "bounded string: the C array holds the bound and a NUL");
  s = std::string(c, strnlen(c, N)).c_str();
}

// Array: std::array<double, N> <-> double[N].
template <class S, size_t N>
void put(const std::array<S, N>& a, S (&c)[N]) { std::copy(a.begin(), a.end(), c); }
template <class S, size_t N>
void get(const S (&c)[N], std::array<S, N>& a) { std::copy(c, c + N, a.begin()); }

// Sequence: std::vector<double> <-> dds_sequence_double (to C: a view of the vector's buffer).
void put(const std::vector<double>& v, dds_sequence_double& c) {
  c._maximum = c._length = static_cast<uint32_t>(v.size());
  c._buffer = const_cast<double*>(v.data());
  c._release = false;
}
void get(const dds_sequence_double& c, std::vector<double>& v) {
  v.assign(c._buffer, c._buffer + c._length);
}

// Unbounded string: std::string <-> char* (to C: a view of the string's buffer).
void put(const std::string& s, char*& c) { c = const_cast<char*>(s.c_str()); }
void get(const char* c, std::string& s) { s = c ? c : ""; }

}  // namespace

// The fields of each struct, in the order of idl/fjm.idl (the names are the same on both sides).
#define FJM_FIELDS_TrialCommand(F) F(run_id) F(iteration) F(attempt) F(command) F(initial_state) F(n_ticks) F(dt)
#define FJM_FIELDS_PlantState(F) F(run_id) F(iteration) F(attempt) F(tick) F(t) F(x) F(applied_torque) F(x_true)
#define FJM_FIELDS_ControlCommand(F) F(run_id) F(iteration) F(attempt) F(tick) F(u)
#define FJM_FIELDS_TrackingError(F) \
  F(run_id) F(iteration) F(tick) F(t) F(y_d) F(x1) F(e1) F(e_r) F(eps1) F(s) F(lower) F(upper) F(u) F(u_sat)
#define FJM_FIELDS_IterationSummary(F) \
  F(run_id) F(iteration) F(J) F(max_abs_e1_after_Ts) F(violated) F(abort_tick) F(delta_T) F(theta_T) \
  F(wall_time_s) F(ticks)
#define FJM_FIELDS_LearningChunk(F) \
  F(run_id) F(iteration) F(first_tick) F(count) F(total_ticks) F(theta) F(delta) F(model)
#define FJM_FIELDS_LearningCommitted(F) F(run_id) F(iteration) F(samples) F(checksum) F(ok) F(message)
#define FJM_FIELDS_ResumeRequest(F) F(run_id) F(scenario_hash) F(new_run) F(request_id) F(scenario_yaml)
#define FJM_FIELDS_ResumeReply(F) \
  F(run_id) F(request_id) F(status) F(next_iteration) F(last_iteration) F(message) F(n_ticks)

#define FJM_PUT(f) put(cpp.f(), c.f);
#define FJM_GET(f) get(c.f, cpp.f());
#define FJM_DEFINE(T)                                                                 \
  void to_c(const fjm::T& cpp, fjm_##T& c) { FJM_FIELDS_##T(FJM_PUT) }               \
  void from_c(const fjm_##T& c, fjm::T& cpp) { FJM_FIELDS_##T(FJM_GET) }
FJM_DEFINE(TrialCommand)
FJM_DEFINE(PlantState)
FJM_DEFINE(ControlCommand)
FJM_DEFINE(TrackingError)
FJM_DEFINE(IterationSummary)
FJM_DEFINE(LearningChunk)
FJM_DEFINE(LearningCommitted)
FJM_DEFINE(ResumeRequest)
FJM_DEFINE(ResumeReply)

}  // namespace fjm::cyclone

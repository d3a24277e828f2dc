#include "fjm/protocol/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fjm::protocol {

namespace {
bool finite_all(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
}  // namespace

IterationSummary to_summary(const std::string& run_id, const IterationFigures& f, int ticks,
                            double wall_time_s) {
  IterationSummary s;
  s.run_id(run_id);
  s.iteration(f.iteration);
  s.J(f.J);
  s.max_abs_e1_after_Ts(f.max_abs_e1_after_Ts);
  s.violated(f.violated);
  s.abort_tick(f.abort_tick);
  s.delta_T(f.delta_T);
  std::array<double, 11> th;
  std::copy(f.theta_T.begin(), f.theta_T.end(), th.begin());
  s.theta_T(th);
  s.wall_time_s(wall_time_s);
  s.ticks(ticks);
  return s;
}

IterationFigures from_summary(const IterationSummary& s) {
  IterationFigures f;
  f.iteration = s.iteration();
  f.J = s.J();
  f.max_abs_e1_after_Ts = s.max_abs_e1_after_Ts();
  f.violated = s.violated();
  f.abort_tick = s.abort_tick();
  f.delta_T = s.delta_T();
  std::copy(s.theta_T().begin(), s.theta_T().end(), f.theta_T.begin());
  return f;
}

TrackingError to_tracking_error(const std::string& run_id, int iteration, const TrackingSample& s) {
  TrackingError e;
  e.run_id(run_id);
  e.iteration(iteration);
#define FJM_TO_WIRE(type, name, doc) e.name(s.name);
  FJM_TRACKING_FIELDS(FJM_TO_WIRE)
#undef FJM_TO_WIRE
  return e;
}

TrackingSample from_tracking_error(const TrackingError& e) {
  TrackingSample s;
#define FJM_FROM_WIRE(type, name, doc) s.name = e.name();
  FJM_TRACKING_FIELDS(FJM_FROM_WIRE)
#undef FJM_FROM_WIRE
  return s;
}

std::vector<LearningChunk> to_chunks(const std::string& run_id, const LearningTrajectory& lt,
                                     int chunk_ticks) {
  std::vector<LearningChunk> out;
  const int total = lt.n + 1;
  for (int first = 0; first < total; first += chunk_ticks) {
    const int count = std::min(chunk_ticks, total - first);
    LearningChunk c;
    c.run_id(run_id);
    c.iteration(lt.iteration);
    c.first_tick(first);
    c.count(count);
    c.total_ticks(total);
    c.theta().assign(lt.theta_at(first), lt.theta_at(first) + std::size_t(count) * kRules);
    c.delta().assign(lt.delta.begin() + first, lt.delta.begin() + first + count);
    c.model(lt.model);  // every chunk carries the iteration's model state
    out.push_back(std::move(c));
  }
  return out;
}

ChunkAssembler::ChunkAssembler(std::string run_id, int iteration, int n) : run_id_(std::move(run_id)) {
  lt_.resize(n);
  lt_.iteration = iteration;
  have_.assign(std::size_t(n) + 1, false);
}

std::string check_chunk(const LearningChunk& c, int total) {
  const auto num = [](long long v) { return std::to_string(v); };
  // Every comparison in 64 bits or rearranged so that no sum of two wire values is formed.
  if (total <= 0 || c.total_ticks() != total)
    return "total_ticks " + num(c.total_ticks()) + ", expected " + num(total);
  if (c.count() <= 0) return "count " + num(c.count()) + " not positive";
  if (c.count() > kChunkTicks)
    return "count " + num(c.count()) + " above the chunk bound " + num(kChunkTicks);
  if (c.first_tick() < 0 || c.first_tick() >= total || c.count() > total - c.first_tick())
    return "chunk [" + num(c.first_tick()) + ", +" + num(c.count()) + ") outside 0.." +
           num(total - 1);
  const std::size_t count = std::size_t(c.count());
  if (c.theta().size() != count * std::size_t(kRules))
    return "chunk sizes do not match its count: theta has " + num((long long)c.theta().size()) +
           " values, count " + num(c.count()) + " needs " + num((long long)(count * kRules));
  if (c.delta().size() != count)
    return "chunk sizes do not match its count: delta has " + num((long long)c.delta().size()) +
           " values, count " + num(c.count());
  if (!c.model().empty() && c.model().size() != std::size_t(kModelStateDim))
    return "model state has " + num((long long)c.model().size()) + " values, expected 0 or " +
           num(kModelStateDim);
  if (!all_finite(c)) return "non-finite number in learning chunk";
  return {};
}

ChunkAssembler::Added ChunkAssembler::add(const LearningChunk& c, std::string* why) {
  if (str(c.run_id()) != run_id_ || c.iteration() != lt_.iteration) return Added::Foreign;
  if (std::string m = check_chunk(c, lt_.n + 1); !m.empty()) {
    if (why) *why = std::move(m);
    return Added::Invalid;
  }
  const std::size_t first = std::size_t(c.first_tick());
  const std::size_t count = std::size_t(c.count());
  if (have_[first]) return Added::Duplicate;
  // Every chunk of an iteration carries the same model state.
  if (received_ == 0) {
    lt_.model = c.model();
  } else if (c.model() != lt_.model) {
    if (why) *why = "model state differs from the iteration's other chunks";
    return Added::Invalid;
  }
  std::copy(c.theta().begin(), c.theta().end(), lt_.theta_at(c.first_tick()));
  std::copy(c.delta().begin(), c.delta().end(), lt_.delta.begin() + std::ptrdiff_t(first));
  for (std::size_t i = first; i < first + count; ++i) {
    if (!have_[i]) ++received_;
    have_[i] = true;
  }
  return Added::Ok;
}

bool all_finite(const PlantState& s) {
  return std::isfinite(s.t()) && finite_all(s.x().data(), 4) && std::isfinite(s.applied_torque());
}
bool all_finite(const ControlCommand& c) { return std::isfinite(c.u()); }
bool all_finite(const LearningChunk& c) {
  return finite_all(c.theta().data(), c.theta().size()) && finite_all(c.delta().data(), c.delta().size()) &&
         finite_all(c.model().data(), c.model().size());
}
bool all_finite(const IterationSummary& s) {
  return std::isfinite(s.J()) && std::isfinite(s.max_abs_e1_after_Ts()) && std::isfinite(s.delta_T()) &&
         finite_all(s.theta_T().data(), 11);
}

}  // namespace fjm::protocol

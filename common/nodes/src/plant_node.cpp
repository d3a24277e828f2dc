#include "fjm/nodes/plant_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "fjm/protocol/protocol.hpp"
#include "internal.hpp"

namespace fjm::nodes {

using std::chrono::duration;
namespace proto = fjm::protocol;
using detail::shown;

PlantNode::PlantNode(const Scenario& sc, PlantConfig cfg, Outbox<PlantState>& state)
    : sc_(sc),
      cfg_(std::move(cfg)),
      out_(state),
      n_(sc.timing.ticks()),
      dt_(sc.timing.dt),
      plant_(sc.plant, sc.timing.dt),
      sensor_(sc.plant.measurement, sc.timing.dt) {}

void PlantNode::start(TimePoint) {
  spdlog::info("plant ready: run '{}', {} ticks of {} s per trial, {} mode, command timeout {} ms",
               cfg_.run_id, n_, dt_, cfg_.realtime ? "realtime" : "lockstep",
               cfg_.command_timeout.count());
}

void PlantNode::foreign_start(const TrialCommand& c) {
  if (c.command() != TRIAL_START) return;
  const std::string other = proto::str(c.run_id());
  if (foreign_starts_.count(other)) return;
  if (foreign_starts_.size() >= kMaxForeignRuns) {
    if (!foreign_overflow_)
      spdlog::warn("starts of more than {} other runs ignored (this plant serves run '{}'): "
                   "further ones are counted only",
                   kMaxForeignRuns, shown(cfg_.run_id));
    foreign_overflow_ = true;
    return;
  }
  foreign_starts_.insert(other);
  spdlog::warn("start of iteration {} of run '{}' ignored: this plant serves run '{}' (a controller "
               "of run '{}' needs a plant started with --run-id {})",
               c.iteration(), shown(other), shown(cfg_.run_id), shown(other), shown(other));
}

void PlantNode::on_trial(const TrialCommand& c, TimePoint now) {
  if (!filter_.same_run(proto::str(c.run_id()), cfg_.run_id)) return foreign_start(c);
  if (c.command() == TRIAL_START) {
    if (active_)
      spdlog::warn("start of iteration {} while iteration {} was at tick {}: previous trial dropped",
                   c.iteration(), k_, tick_);
    if (c.n_ticks() != n_ || std::fabs(c.dt() - dt_) > 1e-15) {
      spdlog::error("start of iteration {} asks for {} ticks of {} s; this plant's scenario has {} of {} s: ignored",
                    c.iteration(), c.n_ticks(), c.dt(), n_, dt_);
      return;
    }
    controller_.own();  // its sender is the trial's controller
    k_ = c.iteration();
    attempt_ = c.attempt();
    tick_ = 0;
    late_ = late_starts_ = 0;
    late_bursts_.clear();
    held_u_ = 0.0;
    cmd_tick_ = -1;
    plant_.reset(initial_state_for_iteration(sc_.plant, k_));
    latency_.clear();
    active_ = true;
    t_start_ = last_cmd_time_ = now;
    spdlog::info("iteration {} started (attempt {:08x})", k_, attempt_);
    publish(0.0, now);
  } else {
    if (!controller_.from_owner(cfg_.run_id, c.command() == TRIAL_ABORT ? "ABORT of iteration" : "STOP of iteration",
                                c.iteration()))
      return;
    if (active_) {
      spdlog::info("iteration {} {} by the controller at tick {}", k_,
                   c.command() == TRIAL_ABORT ? "aborted" : "stopped", tick_);
      realtime_summary();
    } else if (c.command() == TRIAL_STOP)
      spdlog::info("run '{}' finished (stop from the controller)", cfg_.run_id);
    active_ = false;
  }
}

void PlantNode::on_command(const ControlCommand& c, TimePoint now) {
  if (!proto::same_id(c.run_id(), cfg_.run_id) && !filter_.same_run(proto::str(c.run_id()), cfg_.run_id))
    return;
  if (!controller_.from_owner(cfg_.run_id, "command of tick", c.tick())) return;
  if (!proto::all_finite(c)) {  // (the message only then: this is the per-tick path)
    filter_.finite(false, cfg_.run_id,
                   "command for tick " + std::to_string(c.tick()) + " of iteration " +
                       std::to_string(c.iteration()));
    return;
  }
  if (!filter_.active_trial(active_, c.iteration(), c.attempt(), k_, attempt_, cfg_.run_id)) return;
  if (cfg_.realtime) {
    if (c.tick() > cmd_tick_) {
      cmd_tick_ = c.tick();
      held_u_ = c.u();
      last_cmd_time_ = now;
      if (c.tick() <= tick_ && tick_ - c.tick() < kPeriodRing)
        latency_.add(std::chrono::nanoseconds(now - period_at_[std::size_t(c.tick() % kPeriodRing)]).count());
    } else {
      filter_.reject(Reject::OutOfOrder, cfg_.run_id);
    }
    return;
  }
  if (!filter_.in_order(c.tick(), tick_, cfg_.run_id)) return;
  if (tick_ == 0)  // one line per trial: the recovery after a controller restart ends here
    spdlog::info("iteration {} (attempt {:08x}): first command applied, {:.1f} ms after the start",
                 k_, attempt_, duration<double, std::milli>(now - t_start_).count());
  const double applied = plant_.step(c.u());
  ++tick_;
  publish(applied, now);
  if (tick_ == n_) finish(now);
}

void PlantNode::on_controller_lost(TimePoint now) {
  if (!active_) return;
  const TimePoint heard = cfg_.realtime ? last_cmd_time_ : last_publish_;
  const auto window = !cfg_.realtime && tick_ == 0
                          ? std::max(cfg_.liveliness_lease, cfg_.first_command_timeout)
                          : cfg_.liveliness_lease;
  if (now - heard < window) {
    spdlog::info("a command writer lost liveliness; iteration {} goes on (its controller was heard "
                 "{:.0f} ms ago: the lost writer is another one)",
                 k_, duration<double, std::milli>(now - heard).count());
    return;
  }
  ++liveliness_aborts_;
  spdlog::warn("controller's command writer lost liveliness: iteration {} aborted at tick {}", k_,
               tick_);
  realtime_summary();
  active_ = false;
}

void PlantNode::on_timer(TimePoint now) {
  if (cfg_.realtime) return;  // on_period watches the commands
  const auto limit =
      tick_ == 0 ? std::max(cfg_.command_timeout, cfg_.first_command_timeout) : cfg_.command_timeout;
  if (active_ && now - last_publish_ > limit) {
    ++timeouts_;
    spdlog::warn("no command for tick {} of iteration {} within {} ms: trial aborted, waiting for a new start",
                 tick_, k_, limit.count());
    active_ = false;
  }
}

bool PlantNode::on_period(TimePoint now, TimePoint due) {
  if (!active_) return false;
  // The command of this tick has not arrived (the last one is held) or came after the period
  // was due.
  if (cmd_tick_ != tick_ || last_cmd_time_ > due) {
    ++late_;
    late_bursts_.add(tick_);
  }
  if (now - due > duration<double>(dt_ / 2)) ++late_starts_;
  if (now - last_cmd_time_ > cfg_.command_timeout) {
    ++timeouts_;
    spdlog::warn("no command within {} ms (realtime, tick {} of iteration {}): trial aborted",
                 cfg_.command_timeout.count(), tick_, k_);
    realtime_summary();
    active_ = false;
    return true;
  }
  const double applied = plant_.step(held_u_);
  ++tick_;
  publish(applied, now);
  if (tick_ == n_) finish(now);
  return true;
}

void PlantNode::publish(double applied, TimePoint now) {
  PlantState s;
  s.run_id(cfg_.run_id);
  s.iteration(k_);
  s.attempt(attempt_);
  s.tick(tick_);
  s.t(tick_ * dt_);
  const auto& x = plant_.state();  // the true state
  // plant.measurement: the controller receives the measured state (fjm/core/sensor.hpp); the true one
  // goes only into x_true (simulation only: for the true-state figures).
  if (sensor_.active()) {
    const State y = sensor_.measure(k_, tick_, x);
    s.x({y[0], y[1], y[2], y[3]});
  } else {
    s.x({x[0], x[1], x[2], x[3]});
  }
  s.x_true({x[0], x[1], x[2], x[3]});
  s.applied_torque(applied);
  last_publish_ = now;
  period_at_[std::size_t(tick_ % kPeriodRing)] = now;
  if (!out_.publish(s)) spdlog::error("state of tick {} could not be written", tick_);
}

void PlantNode::finish(TimePoint now) {
  active_ = false;
  ++done_;
  const double wall = duration<double>(now - t_start_).count();
  if (cfg_.realtime) {
    spdlog::info("iteration {} done: {} ticks in {:.3f} s, {} late commands ({:.2f}%)", k_, n_ + 1,
                 wall, late_, 100.0 * double(late_) / double(n_));
    realtime_summary();
  } else
    spdlog::info("iteration {} done: {} ticks in {:.3f} s", k_, n_ + 1, wall);
}

// Realtime, when a trial ends (done or aborted; no period is due after its last state): the late
// commands and the latency of its periods, and the histogram into latency_total.
void PlantNode::realtime_summary() {
  if (!cfg_.realtime) return;
  latency_total_.merge(latency_);
  spdlog::info("iteration {} realtime: {} periods, {} late commands ({:.2f}%); command latency "
               "p50 {:.0f} us, p99 {:.0f} us, p99.9 {:.0f} us, max {:.0f} us; {} periods started "
               "over dt/2 late{}",
               k_, tick_, late_, tick_ ? 100.0 * double(late_) / double(tick_) : 0.0,
               latency_.quantile_us(0.5), latency_.quantile_us(0.99), latency_.quantile_us(0.999),
               latency_.max_us(), late_starts_, late_bursts_text(late_bursts_));
}

// "; late in B bursts (longest L periods): ticks 812-815, 2561, ..." ("" when none was late).
std::string late_bursts_text(const LateBursts& b) {
  if (b.bursts() == 0) return {};
  return "; late in " + std::to_string(b.bursts()) + (b.bursts() == 1 ? " burst" : " bursts") +
         " (longest " + std::to_string(b.longest()) + (b.longest() == 1 ? " period" : " periods") +
         "): ticks " + b.ticks_text();
}

std::string PlantNode::counters() const {
  const std::string others = controller_.summary();
  return "ignored samples: " + filter_.summary() + "; " + std::to_string(timeouts_) +
         " trials aborted by timeout, " + std::to_string(liveliness_aborts_) + " by lost liveliness" +
         (others.empty() ? "" : "; " + others);
}

void PlantNode::stop() { spdlog::info("plant stops; {}", counters()); }

}  // namespace fjm::nodes

// When a planner must stop, in the spirit of OMPL's PlannerTerminationCondition: a callable,
// a deadline and a cancel flag that another thread may set, any of which ends the run. The
// planner checks it once per iteration (SOO) or through OMPL's own condition (RRT-Connect, the
// escape), so a cancel takes effect within one iteration.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>

namespace manikin {

struct StopCondition {
  using Clock = std::chrono::steady_clock;

  std::function<bool()> condition;                 // stop when it returns true (may be empty)
  std::optional<Clock::time_point> deadline;       // stop at this time (none: no deadline)
  const std::atomic<bool>* cancel = nullptr;       // stop when another thread sets it

  // A condition that never stops on its own.
  StopCondition() = default;
  static StopCondition after(double seconds) {
    StopCondition s;
    s.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    return s;
  }
  static StopCondition on_flag(const std::atomic<bool>& flag) {
    StopCondition s;
    s.cancel = &flag;
    return s;
  }

  bool cancelled() const { return cancel && cancel->load(std::memory_order_relaxed); }
  bool expired() const { return deadline && Clock::now() >= *deadline; }
  bool operator()() const { return cancelled() || expired() || (condition && condition()); }
  // True when nothing can ever stop it (no clock read needed in the hot loop).
  bool never() const { return !condition && !deadline && !cancel; }
};

}  // namespace manikin

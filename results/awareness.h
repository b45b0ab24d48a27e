// Outcome bookkeeping of the ego's knowledge (chapter 4, §4.4.1): when it first knew of the collider,
// from its own sensors or from a shared object, and its reaction time = the last moment it could
// still have braked for the conflict point minus that first awareness. The run loop reports what the
// ego's planner was handed each decision interval; this turns it into the result's figures.
#pragma once

#include <optional>

#include "results/outcome.h"
#include "sim/core/time.h"

namespace autocast::results {

class Awareness {
 public:
  // The latest moment a stop at the braking limit before the conflict point was still possible.
  void set_last_brake_time(Time t) { last_brake_time_ = t; }
  // One planning tick: did the planner's input hold the collider from its own sensor / a shared object.
  void observe(Time now, bool collider_own, bool collider_shared);

  std::optional<Time> first_aware_own() const { return first_own_; }
  std::optional<Time> first_aware_shared() const { return first_shared_; }
  std::optional<Time> first_aware() const;
  // last_brake_time - first_aware, clamped at 0 (aware too late); empty if either is unknown.
  std::optional<double> reaction_time_s() const;
  // reaction_time_s, aware_own_s, aware_shared_s and awareness_source of the result.
  void fill(RunResult& result) const;

  bool operator==(const Awareness&) const = default;

 private:
  std::optional<Time> first_own_, first_shared_, last_brake_time_;
};

}  // namespace autocast::results

#include "results/awareness.h"

#include <algorithm>

namespace autocast::results {

void Awareness::observe(Time now, bool collider_own, bool collider_shared) {
  if (collider_own && !first_own_) first_own_ = now;
  if (collider_shared && !first_shared_) first_shared_ = now;
}

std::optional<Time> Awareness::first_aware() const {
  if (first_own_ && first_shared_) return std::min(*first_own_, *first_shared_);
  return first_own_ ? first_own_ : first_shared_;
}

std::optional<double> Awareness::reaction_time_s() const {
  const auto a = first_aware();
  if (!a || !last_brake_time_) return std::nullopt;
  return std::max(0.0, (*last_brake_time_ - *a).seconds());
}

void Awareness::fill(RunResult& r) const {
  r.reaction_time_s = reaction_time_s();
  if (first_own_) r.aware_own_s = first_own_->seconds();
  if (first_shared_) r.aware_shared_s = first_shared_->seconds();
  if (first_own_ || first_shared_)
    r.awareness_source = first_own_ && (!first_shared_ || *first_own_ <= *first_shared_) ? AwarenessSource::kOwn
                                                                                       : AwarenessSource::kShared;
}

}  // namespace autocast::results

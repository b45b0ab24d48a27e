#include "results/outcome.h"

namespace autocast::results {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kSafe: return "safe";
    case Outcome::kNearMiss: return "near_miss";
    case Outcome::kDeadlock: return "deadlock";
    case Outcome::kCrash: return "crash";
  }
  return "?";
}

Expected<Outcome> parse_outcome(std::string_view name) {
  for (Outcome o : {Outcome::kSafe, Outcome::kNearMiss, Outcome::kDeadlock, Outcome::kCrash})
    if (name == outcome_name(o)) return o;
  return Error{"unknown outcome '" + std::string(name) + "': expected safe, near_miss, deadlock or crash"};
}

const char* awareness_source_name(AwarenessSource s) {
  switch (s) {
    case AwarenessSource::kOwn: return "own";
    case AwarenessSource::kShared: return "shared";
  }
  return "?";
}

Expected<AwarenessSource> parse_awareness_source(std::string_view name) {
  if (name == "own") return AwarenessSource::kOwn;
  if (name == "shared") return AwarenessSource::kShared;
  return Error{"unknown awareness source '" + std::string(name) + "': expected own or shared"};
}

Outcome classify(bool crashed, bool deadlocked, double closest_distance_m, const ClassifyParams& params) {
  if (crashed) return Outcome::kCrash;
  if (deadlocked) return Outcome::kDeadlock;
  if (closest_distance_m < params.near_miss_m) return Outcome::kNearMiss;
  return Outcome::kSafe;
}

}  // namespace autocast::results

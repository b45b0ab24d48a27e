#include "results/outcome.h"

namespace autocast::results {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kSafe: return "safe";
    case Outcome::kIncomplete: return "incomplete";
    case Outcome::kNearMiss: return "near_miss";
    case Outcome::kDeadlock: return "deadlock";
    case Outcome::kCrash: return "crash";
  }
  return "?";
}

Expected<Outcome> parse_outcome(std::string_view name) {
  for (Outcome o : kAllOutcomes)
    if (name == outcome_name(o)) return o;
  return Error{"unknown outcome '" + std::string(name) + "': expected safe, incomplete, near_miss, deadlock or crash"};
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

Outcome classify(const ClassifyInput& in, const ClassifyParams& params) {
  if (in.crashed) return Outcome::kCrash;
  if (in.deadlocked && !in.ego_cleared) return Outcome::kDeadlock;
  const SsmSummary& s = in.ssm;
  if (s.min_ttc_s <= params.ttc_s || s.pet_s <= params.pet_s || s.closest_in_conflict_m < params.near_miss_m)
    return Outcome::kNearMiss;
  return in.ego_cleared ? Outcome::kSafe : Outcome::kIncomplete;
}

}  // namespace autocast::results

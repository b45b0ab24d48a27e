// Sweep files: scenarios x parameter axes, expanded into a deterministic list of runs.
//
//   name = "nhtsa"
//   scenarios = ["overtaking", "left_turn", "red_light"]
//   [axes]                      # every key is a parameter of `autocast scenarios`
//   mode = ["single", "autocast"]
//   collider_speed_kmh = [20, 30, 40]
//   delta_s = { from = -2.0, to = 2.0, step = 0.25 }
//   [fixed]                     # optional: parameters set for every run
//   timeout_s = 40
//   repeat = 5                  # optional, top level: seeds 1..5 of every configuration
//
// Expansion order: repetitions (seed-sets) outermost, then scenarios in file order, then axes in file
// order, the last axis varying fastest. Repetition outermost: an interrupted sweep holds whole
// seed-sets, and raising `repeat` later keeps the positions of the runs already made.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "scenarios/params.h"
#include "sim/core/status.h"

namespace autocast::scenarios {

struct SweepAxis {
  std::string key;
  std::vector<std::string> values;  // as text, parsed and checked against the schema on load
  bool operator==(const SweepAxis&) const = default;
};

struct SweepSpec {
  std::string name;
  std::string file;
  std::vector<std::string> scenarios;
  std::vector<SweepAxis> axes;
  std::vector<std::string> fixed;   // key=value
  // Repetitions, as OMNeT++'s repeat with seed-set: every configuration runs with seeds
  // seed_offset + 1 .. seed_offset + repeat. repeat = 1 and seed_offset = 0 set no seed (the
  // configurations run as written, seed 1 by default). `sweep --repeat/--seed-offset` override.
  int repeat = 1;
  long long seed_offset = 0;
};

// One run of a sweep: a scenario and its --set assignments (fixed, then axes, then the CLI's).
struct SweepRun {
  std::size_t index = 0;            // position in the full expansion (stable across shards)
  std::string scenario;
  std::vector<std::string> assignments;
};

// Limits that keep a mistyped range from exhausting memory: values of one { from, to, step } axis,
// runs of a whole expansion.
inline constexpr std::size_t kMaxAxisValues = 100000;
inline constexpr std::size_t kMaxSweepRuns = 1000000;

Expected<SweepSpec> load_sweep(const std::string& path);
// Checks a repetition count and seed offset (the sweep file's `repeat`, `sweep --repeat/--seed-offset`):
// repeat >= 1, offset >= 0, and offset + repeat within the seed's range (the message names
// --repeat / --seed-offset and the value).
Status check_repetitions(int repeat, long long seed_offset);

// Expands and validates every run (each is loaded once, so a bad value fails before anything runs).
// With repetitions, a seed set in [fixed], an axis or extra_sets is an error (the seed is the
// repetition).
Expected<std::vector<SweepRun>> expand_sweep(const SweepSpec& spec, const std::vector<std::string>& extra_sets = {});
// The share of shard i (0-based) of n: runs whose index % n == i.
std::vector<SweepRun> shard(const std::vector<SweepRun>& runs, int i, int n);
Status parse_shard(const std::string& text, int& i, int& n);

}  // namespace autocast::scenarios

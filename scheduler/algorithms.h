// The AutoCast schedulers of §4.2.2.3 / §4.4.4 and the baselines they are compared with (§4.4.1), each
// a pure function of a SchedulingProblem (the baselines also of a random stream).
//
// Objective. Every scheduler here maximises the expected reward of Eq. 4.1 summed over the frames,
// E[sum_n R^n] = sum over sent objects o of w_o, w_o = sum_j y_o,j * p_owner(o),j, because the
// transitions of Eq. 4.2 deliver o to j with probability p_ij independently and an object is sent at
// most once per interval (h becomes its expected delivery). With p = 1 this is exactly the chapter's
// scheduled reward.
//
//   greedy   Algorithm 1: per frame, weight H^n_o = sum_j y_o,j * p_ij * (1 - h^{n-1}_o,j) (Eq. 4.4
//            taken in expectation: h is the expected delivery, so p enters the weight), order by
//            H^n/s_o, fill the frame in that order skipping what no longer fits, then set
//            h^n = h + (1 - h) p for the sent objects. Ties: sender index, then object index.
//            O(N K log K).
//   fptas    per frame, the 0/1 knapsack over the remaining objects with values H^n, solved by the
//            FPTAS of knapsack.h: each frame's value >= (1 - eps) x that frame's knapsack optimum.
//   optimal  exact, in one of three ways (Schedule::method says which):
//            "single_frame_knapsack" — N = 1: the exact knapsack IS the MDP optimum;
//            "mdp_exact" — N > 1 and at most OptimalOptions::max_mdp_items useful objects (w > 0 and
//                fitting a frame): backward induction over the MDP of §4.2.2.2 (Eq. 4.3) in its
//                expected-value form; the state is the set of objects sent so far, the action the
//                subset sent in frame n. Globally optimal. O(N 3^K).
//            "per_frame_knapsack" — larger N > 1 instances: the exact knapsack (Eq. 4.5) frame by
//                frame. Optimal within each frame given earlier frames, NOT guaranteed optimal across
//                frames; optimal_upper_bound() below gives a certified bound for those.
//   agnostic    §4.4.1 baseline as the reference implementation runs it: every object gets interest 1
//               (no visibility or relevance reasoning), the list of ALL objects (every car's) is
//               shuffled with the caller's stream, and the frames are filled walking that order.
//               An object that does not fit the room left in frame n ends frame n and opens frame
//               n+1; after the last frame the walk stops. Nothing later in the order is pulled
//               forward into a gap: the reference's sender "walks the schedule and stops once
//               cumulative airtime reaches 100 ms" (autocast-facts.md) and never skips. Ours cannot
//               overshoot a frame, so the object that crosses the line (which the reference still
//               sends) waits for the next frame. Objects that fit no frame are dropped from the walk;
//               with fewer than two vehicles nothing is sent (no receiver; the reference returns
//               no schedule). O(K).
//   round_robin the chapter's wording of the baseline (§4.4.1: "cars within range will deliver
//               objects in a round-robin fashion"): cars take turns from a random start car, each
//               sending its own objects in a random order; a frame is filled in that sequence,
//               skipping what no longer fits. Ignores visibility and relevance too. O(K).
// The rewards of every schedule (greedy's, agnostic's, ...) are the problem's true y = (1 - v) r:
// the baselines do not use them to choose, they are measured with them (fill_rewards, evaluate).
// Within a frame, greedy, fptas and optimal transmit their chosen objects in decreasing H/s order,
// which is what makes high-reward objects arrive first (Fig. 4.16).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "scheduler/problem.h"
#include "sim/core/rng.h"

namespace autocast::scheduler {

enum class Algorithm { kOptimal, kFptas, kGreedy, kAgnostic, kRoundRobin };
inline constexpr std::array<Algorithm, 5> kAllAlgorithms{Algorithm::kOptimal, Algorithm::kFptas, Algorithm::kGreedy,
                                                         Algorithm::kAgnostic, Algorithm::kRoundRobin};
std::string_view algorithm_name(Algorithm a);
Expected<Algorithm> parse_algorithm(std::string_view name);

Expected<Schedule> schedule_greedy(const SchedulingProblem& problem);

struct FptasOptions {
  double epsilon = 0.1;                         // approximation parameter eps in (0, 1)
  std::int64_t max_cells = 2'000'000'000;       // per-frame DP table bound; beyond it -> Error
  bool operator==(const FptasOptions&) const = default;
};
Expected<Schedule> schedule_fptas(const SchedulingProblem& problem, const FptasOptions& options = {});
// DP cells the FPTAS needs in its first (largest) frame: n x (2n/eps + 1), n = useful objects.
std::int64_t fptas_cells_estimate(const SchedulingProblem& problem, double epsilon);

struct OptimalOptions {
  int max_mdp_items = 14;                          // MDP backward induction up to this many useful objects
  std::int64_t max_knapsack_cells = 2'000'000'000;  // per-frame exact knapsack bound; beyond it -> Error
  bool operator==(const OptimalOptions&) const = default;
};
Expected<Schedule> schedule_optimal(const SchedulingProblem& problem, const OptimalOptions& options = {});
// The two exact methods, callable directly (tests). mdp errors above max_items useful objects.
Expected<Schedule> schedule_optimal_mdp(const SchedulingProblem& problem, int max_items = 20);
Expected<Schedule> schedule_per_frame_knapsack(const SchedulingProblem& problem, std::int64_t max_cells = 2'000'000'000);
// Which method schedule_optimal() will use, without running it.
std::string_view optimal_method(const SchedulingProblem& problem, const OptimalOptions& options = {});

// An upper bound on the optimal expected reward over all schedules: the exact knapsack of all useful
// objects into one bin of capacity sum_n S_f^n (relaxes the frame boundaries). Errors when too large.
Expected<double> optimal_upper_bound(const SchedulingProblem& problem, std::int64_t max_cells = 2'000'000'000);

Expected<Schedule> schedule_agnostic(const SchedulingProblem& problem, RngStream& rng);
Expected<Schedule> schedule_round_robin(const SchedulingProblem& problem, RngStream& rng);

// Dispatch by name; agnostic draws from RngStream(seed, "scheduler.agnostic"), round_robin from
// RngStream(seed, "scheduler.round_robin").
struct SchedulerOptions {
  FptasOptions fptas{};
  OptimalOptions optimal{};
  std::uint64_t seed = 1;  // for the agnostic and round_robin shuffles
  bool operator==(const SchedulerOptions&) const = default;
};
Expected<Schedule> run_scheduler(Algorithm algorithm, const SchedulingProblem& problem,
                                 const SchedulerOptions& options = {});

}  // namespace autocast::scheduler

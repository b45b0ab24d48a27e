#include "scheduler/algorithms.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <numeric>
#include <string>

#include "scheduler/knapsack.h"

namespace autocast::scheduler {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Schedule empty_schedule(const SchedulingProblem& problem, std::string algorithm, std::string method) {
  Schedule s;
  s.algorithm = std::move(algorithm);
  s.method = std::move(method);
  s.frames.resize(problem.frames.size());
  return s;
}

// h^n_(o),j of §4.2.2.2 in expectation, one entry per (object, interest), plus the sent flags.
class DeliveryState {
 public:
  explicit DeliveryState(const SchedulingProblem& problem) : problem_(problem), offset_(problem.objects.size() + 1, 0) {
    for (std::size_t o = 0; o < problem.objects.size(); ++o) offset_[o + 1] = offset_[o] + problem.objects[o].interests.size();
    h_.assign(offset_.back(), 0.0);
    sent_.assign(problem.objects.size(), 0);
  }
  // Eq. 4.4 in expectation: H^n_o = sum_j y_o,j * p_ij * (1 - h_o,j).
  double weight(int o) const {
    const SchedObject& obj = problem_.objects[o];
    double sum = 0.0;
    for (std::size_t r = 0; r < obj.interests.size(); ++r) {
      const Interest& in = obj.interests[r];
      sum += in.reward * problem_.p_ij(obj.owner, in.receiver) * (1.0 - h_[offset_[o] + r]);
    }
    return sum;
  }
  // Algorithm 1 line 7: after the frame, h <- h + (1 - h) p for what was sent.
  void mark_sent(int o) {
    const SchedObject& obj = problem_.objects[o];
    for (std::size_t r = 0; r < obj.interests.size(); ++r) {
      double& h = h_[offset_[o] + r];
      h += (1.0 - h) * problem_.p_ij(obj.owner, obj.interests[r].receiver);
    }
    sent_[o] = 1;
  }
  bool sent(int o) const { return sent_[o] != 0; }

 private:
  const SchedulingProblem& problem_;
  std::vector<std::size_t> offset_;
  std::vector<double> h_;
  std::vector<char> sent_;
};

struct Candidate {
  int object = 0;
  double weight = 0.0;  // H^n
  std::int64_t size = 0;
};

// Decreasing H/s; ties by sender index, then object index (deterministic, as the reference code).
void sort_by_density(const SchedulingProblem& problem, std::vector<Candidate>& c) {
  std::sort(c.begin(), c.end(), [&](const Candidate& a, const Candidate& b) {
    const double da = a.weight * static_cast<double>(b.size), db = b.weight * static_cast<double>(a.size);
    if (da != db) return da > db;
    const int oa = problem.objects[a.object].owner, ob = problem.objects[b.object].owner;
    if (oa != ob) return oa < ob;
    return a.object < b.object;
  });
}

// The frame-by-frame skeleton shared by greedy, FPTAS and the exact per-frame knapsack: build the
// candidates (unsent, H > 0, fitting the frame), let `choose` pick a subset, send it in H/s order.
template <class Choose>
Expected<Schedule> per_frame(const SchedulingProblem& problem, Schedule s, Choose&& choose) {
  DeliveryState state(problem);
  std::vector<Candidate> cand;
  for (std::size_t n = 0; n < problem.frames.size(); ++n) {
    const std::int64_t cap = problem.frames[n].capacity_bytes;
    cand.clear();
    for (int o = 0; o < problem.num_objects(); ++o) {
      if (state.sent(o) || problem.objects[o].size_bytes > cap) continue;
      const double w = state.weight(o);
      if (w > 0.0) cand.push_back(Candidate{o, w, problem.objects[o].size_bytes});
    }
    if (cand.empty()) break;
    AC_ASSIGN_OR_RETURN(std::vector<Candidate> picked, choose(cand, cap));
    sort_by_density(problem, picked);
    for (const Candidate& c : picked) {
      s.frames[n].push_back(ScheduledTx{problem.objects[c.object].owner, c.object});
      state.mark_sent(c.object);
    }
  }
  fill_rewards(problem, s);
  return s;
}

std::vector<KnapsackItem> to_items(const std::vector<Candidate>& cand) {
  std::vector<KnapsackItem> items;
  items.reserve(cand.size());
  for (const Candidate& c : cand) items.push_back(KnapsackItem{c.size, c.weight});
  return items;
}

std::vector<Candidate> select(const std::vector<Candidate>& cand, const std::vector<int>& idx) {
  std::vector<Candidate> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(cand[i]);
  return out;
}

std::int64_t max_frame_capacity(const SchedulingProblem& problem) {
  std::int64_t max_cap = 0;
  for (const Frame& f : problem.frames) max_cap = std::max(max_cap, f.capacity_bytes);
  return max_cap;
}

// Objects that can contribute anything: positive expected value and fitting at least one frame.
std::vector<int> useful_objects(const SchedulingProblem& problem) {
  const std::int64_t max_cap = max_frame_capacity(problem);
  std::vector<int> out;
  for (int o = 0; o < problem.num_objects(); ++o) {
    if (problem.objects[o].size_bytes <= max_cap && problem.expected_value(o) > 0.0) out.push_back(o);
  }
  return out;
}

// Fisher-Yates with our own stream (std::shuffle's draws differ between standard libraries).
void shuffle(std::vector<int>& list, RngStream& rng) {
  for (std::size_t i = list.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(i) - 1));
    std::swap(list[i - 1], list[j]);
  }
}

// What the baselines do with the next object in their order when it does not fit the room left.
enum class Misfit {
  kSkipped,    // try the following objects in this frame; the misfit is tried again in the next frame
  kEndsFrame,  // the frame is closed and the misfit opens the next one (no object is passed over)
};

// Fills the frames of `s` from `order` (object indices) by the misfit rule. Objects larger than
// every frame can never be sent; they are dropped and end nothing.
void fill_in_order(const SchedulingProblem& problem, const std::vector<int>& order, Misfit misfit, Schedule& s) {
  const std::int64_t max_cap = max_frame_capacity(problem);
  auto send = [&](std::size_t n, int o, std::int64_t& room) {
    s.frames[n].push_back(ScheduledTx{problem.objects[o].owner, o});
    room -= problem.objects[o].size_bytes;
  };
  if (misfit == Misfit::kEndsFrame) {
    std::size_t n = 0;
    std::int64_t room = problem.frames[0].capacity_bytes;
    for (int o : order) {
      const std::int64_t size = problem.objects[o].size_bytes;
      if (size > max_cap) continue;
      while (size > room && ++n < problem.frames.size()) room = problem.frames[n].capacity_bytes;
      if (n == problem.frames.size()) break;
      send(n, o, room);
    }
    return;
  }
  std::vector<char> sent(problem.objects.size(), 0);
  for (std::size_t n = 0; n < problem.frames.size(); ++n) {
    std::int64_t room = problem.frames[n].capacity_bytes;
    for (int o : order) {
      if (sent[o] || problem.objects[o].size_bytes > room) continue;
      send(n, o, room);
      sent[o] = 1;
      if (room == 0) break;
    }
  }
}

}  // namespace

std::string_view algorithm_name(Algorithm a) {
  switch (a) {
    case Algorithm::kOptimal: return "optimal";
    case Algorithm::kFptas: return "fptas";
    case Algorithm::kGreedy: return "greedy";
    case Algorithm::kAgnostic: return "agnostic";
    case Algorithm::kRoundRobin: return "round_robin";
  }
  return "?";
}

Expected<Algorithm> parse_algorithm(std::string_view name) {
  std::string expected;
  for (std::size_t i = 0; i < kAllAlgorithms.size(); ++i) {
    if (algorithm_name(kAllAlgorithms[i]) == name) return kAllAlgorithms[i];
    expected += (i == 0 ? "" : i + 1 == kAllAlgorithms.size() ? " or " : ", ") + std::string(algorithm_name(kAllAlgorithms[i]));
  }
  return Error{"unknown scheduler algorithm '" + std::string(name) + "' (expected " + expected + ")"};
}

Expected<Schedule> schedule_greedy(const SchedulingProblem& problem) {
  AC_TRY(problem.validate());
  const auto t0 = Clock::now();
  Expected<Schedule> s = per_frame(problem, empty_schedule(problem, "greedy", "max_weight_H_over_s"),
                                   [&](std::vector<Candidate>& cand, std::int64_t cap) -> Expected<std::vector<Candidate>> {
    // Algorithm 1 lines 3-6: take the largest H/s that still fits until the frame is full.
    sort_by_density(problem, cand);
    std::vector<Candidate> out;
    std::int64_t room = cap;
    for (const Candidate& c : cand) {
      if (c.size <= room) { out.push_back(c); room -= c.size; }
      if (room == 0) break;
    }
    return out;
  });
  if (s.ok()) s->compute_ms = ms_since(t0);
  return s;
}

std::int64_t fptas_cells_estimate(const SchedulingProblem& problem, double epsilon) {
  return knapsack_fptas_cells(useful_objects(problem).size(), epsilon);
}

Expected<Schedule> schedule_fptas(const SchedulingProblem& problem, const FptasOptions& options) {
  AC_TRY(problem.validate());
  if (!(options.epsilon > 0.0 && options.epsilon < 1.0)) {
    return Error{"fptas: epsilon = " + std::to_string(options.epsilon) + " (expected 0 < epsilon < 1)"};
  }
  const auto t0 = Clock::now();
  Expected<Schedule> s = per_frame(problem, empty_schedule(problem, "fptas", "per_frame_knapsack_fptas"),
                                   [&](std::vector<Candidate>& cand, std::int64_t cap) -> Expected<std::vector<Candidate>> {
    const std::vector<KnapsackItem> items = to_items(cand);
    AC_ASSIGN_OR_RETURN(const std::vector<int> idx, knapsack_fptas(items, cap, options.epsilon, options.max_cells));
    return select(cand, idx);
  });
  if (s.ok()) s->compute_ms = ms_since(t0);
  return s;
}

Expected<Schedule> schedule_per_frame_knapsack(const SchedulingProblem& problem, std::int64_t max_cells) {
  AC_TRY(problem.validate());
  const auto t0 = Clock::now();
  const char* method = problem.frames.size() == 1 ? "single_frame_knapsack" : "per_frame_knapsack";
  Expected<Schedule> s = per_frame(problem, empty_schedule(problem, "optimal", method),
                                   [&](std::vector<Candidate>& cand, std::int64_t cap) -> Expected<std::vector<Candidate>> {
    const std::vector<KnapsackItem> items = to_items(cand);
    AC_ASSIGN_OR_RETURN(const std::vector<int> idx, knapsack_exact(items, cap, max_cells));
    return select(cand, idx);
  });
  if (s.ok()) s->compute_ms = ms_since(t0);
  return s;
}

Expected<Schedule> schedule_optimal_mdp(const SchedulingProblem& problem, int max_items) {
  AC_TRY(problem.validate());
  const std::vector<int> items = useful_objects(problem);
  const int k = static_cast<int>(items.size());
  if (k > max_items || k > 24) {
    return Error{"optimal (mdp): " + std::to_string(k) + " useful objects > max_mdp_items " +
                 std::to_string(std::min(max_items, 24)) + " (state space 2^K, time N 3^K)"};
  }
  const auto t0 = Clock::now();
  const std::size_t nstates = std::size_t{1} << k;
  const std::size_t nframes = problem.frames.size();
  // Subset size and expected value (w_o = sum_j y p: with h = 0 before its only send, Eq. 4.1's
  // expected reward for o is exactly w_o, so the value of a state depends only on what was sent).
  std::vector<std::int64_t> size(nstates, 0);
  std::vector<double> value(nstates, 0.0);
  for (std::size_t m = 1; m < nstates; ++m) {
    const int low = std::countr_zero(m);
    size[m] = size[m & (m - 1)] + problem.objects[items[low]].size_bytes;
    value[m] = value[m & (m - 1)] + problem.expected_value(items[low]);
  }
  // U[n][mask]: best expected reward from frame n on, given `mask` already sent (Eq. 4.3, backwards).
  std::vector<std::vector<double>> u(nframes + 1, std::vector<double>(nstates, 0.0));
  std::vector<std::vector<std::uint32_t>> act(nframes, std::vector<std::uint32_t>(nstates, 0));
  const std::size_t full = nstates - 1;
  for (std::size_t n = nframes; n-- > 0;) {
    const std::int64_t cap = problem.frames[n].capacity_bytes;
    for (std::size_t mask = 0; mask < nstates; ++mask) {
      double best = u[n + 1][mask];
      std::uint32_t best_a = 0;
      const std::size_t comp = full & ~mask;
      for (std::size_t a = comp; a != 0; a = (a - 1) & comp) {
        if (size[a] > cap) continue;
        const double v = value[a] + u[n + 1][mask | a];
        if (v > best) { best = v; best_a = static_cast<std::uint32_t>(a); }
      }
      u[n][mask] = best;
      act[n][mask] = best_a;
    }
  }
  Schedule s = empty_schedule(problem, "optimal", "mdp_exact");
  DeliveryState state(problem);
  std::size_t mask = 0;
  for (std::size_t n = 0; n < nframes; ++n) {
    const std::uint32_t a = act[n][mask];
    std::vector<Candidate> picked;
    for (int b = 0; b < k; ++b) {
      if (a & (1u << b)) picked.push_back(Candidate{items[b], state.weight(items[b]), problem.objects[items[b]].size_bytes});
    }
    sort_by_density(problem, picked);
    for (const Candidate& c : picked) {
      s.frames[n].push_back(ScheduledTx{problem.objects[c.object].owner, c.object});
      state.mark_sent(c.object);
    }
    mask |= a;
  }
  fill_rewards(problem, s);
  s.compute_ms = ms_since(t0);
  return s;
}

std::string_view optimal_method(const SchedulingProblem& problem, const OptimalOptions& options) {
  if (problem.frames.size() == 1) return "single_frame_knapsack";
  if (static_cast<int>(useful_objects(problem).size()) <= options.max_mdp_items) return "mdp_exact";
  return "per_frame_knapsack";
}

Expected<Schedule> schedule_optimal(const SchedulingProblem& problem, const OptimalOptions& options) {
  AC_TRY(problem.validate());
  if (optimal_method(problem, options) == "mdp_exact") return schedule_optimal_mdp(problem, options.max_mdp_items);
  return schedule_per_frame_knapsack(problem, options.max_knapsack_cells);
}

Expected<double> optimal_upper_bound(const SchedulingProblem& problem, std::int64_t max_cells) {
  AC_TRY(problem.validate());
  std::int64_t total = 0;
  for (const Frame& f : problem.frames) total += f.capacity_bytes;
  std::vector<KnapsackItem> items;
  for (int o : useful_objects(problem)) items.push_back(KnapsackItem{problem.objects[o].size_bytes, problem.expected_value(o)});
  Expected<std::vector<int>> idx = knapsack_exact(items, total, max_cells);
  if (!idx.ok()) return Error{"optimal upper bound: " + idx.error().message};
  double sum = 0.0;
  for (int i : *idx) sum += items[i].value;
  return sum;
}

Expected<Schedule> schedule_agnostic(const SchedulingProblem& problem, RngStream& rng) {
  AC_TRY(problem.validate());
  const auto t0 = Clock::now();
  Schedule s = empty_schedule(problem, "agnostic", "shuffled_all_objects");
  if (problem.num_vehicles() >= 2) {
    // Every object has interest 1, so the reference's order is the shuffle alone.
    std::vector<int> order(problem.objects.size());
    std::iota(order.begin(), order.end(), 0);
    shuffle(order, rng);
    fill_in_order(problem, order, Misfit::kEndsFrame, s);
  }
  fill_rewards(problem, s);
  s.compute_ms = ms_since(t0);
  return s;
}

Expected<Schedule> schedule_round_robin(const SchedulingProblem& problem, RngStream& rng) {
  AC_TRY(problem.validate());
  const auto t0 = Clock::now();
  const int c = problem.num_vehicles();
  std::vector<std::vector<int>> own(static_cast<std::size_t>(c));
  for (int o = 0; o < problem.num_objects(); ++o) own[problem.objects[o].owner].push_back(o);
  for (auto& list : own) shuffle(list, rng);
  const auto start = static_cast<int>(rng.uniform_int(0, c - 1));
  // Round-robin sequence: each car's first object, then each car's second, ...
  std::vector<int> sequence;
  sequence.reserve(problem.objects.size());
  std::size_t longest = 0;
  for (const auto& list : own) longest = std::max(longest, list.size());
  for (std::size_t r = 0; r < longest; ++r) {
    for (int t = 0; t < c; ++t) {
      const auto& list = own[static_cast<std::size_t>((start + t) % c)];
      if (r < list.size()) sequence.push_back(list[r]);
    }
  }
  Schedule s = empty_schedule(problem, "round_robin", "round_robin_by_car");
  fill_in_order(problem, sequence, Misfit::kSkipped, s);
  fill_rewards(problem, s);
  s.compute_ms = ms_since(t0);
  return s;
}

Expected<Schedule> run_scheduler(Algorithm algorithm, const SchedulingProblem& problem, const SchedulerOptions& options) {
  switch (algorithm) {
    case Algorithm::kOptimal: return schedule_optimal(problem, options.optimal);
    case Algorithm::kFptas: return schedule_fptas(problem, options.fptas);
    case Algorithm::kGreedy: return schedule_greedy(problem);
    case Algorithm::kAgnostic: {
      RngStream rng(options.seed, "scheduler.agnostic");
      return schedule_agnostic(problem, rng);
    }
    case Algorithm::kRoundRobin: {
      RngStream rng(options.seed, "scheduler.round_robin");
      return schedule_round_robin(problem, rng);
    }
  }
  return Error{"unknown algorithm"};
}

}  // namespace autocast::scheduler

#include "scheduler/problem.h"

#include <cmath>
#include <sstream>

namespace autocast::scheduler {
namespace {

Error err(const std::string& what) { return Error{"scheduling problem: " + what}; }

template <class T>
std::string str(const T& v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

double SchedulingProblem::reward(int object, int receiver) const {
  for (const Interest& in : objects[object].interests) {
    if (in.receiver == receiver) return in.reward;
  }
  return 0.0;
}

double SchedulingProblem::expected_value(int object) const {
  const SchedObject& o = objects[object];
  double sum = 0.0;
  for (const Interest& in : o.interests) sum += in.reward * p_ij(o.owner, in.receiver);
  return sum;
}

Status SchedulingProblem::validate() const {
  const int c = num_vehicles();
  if (c == 0) return err("no vehicles (expected at least one)");
  if (frames.empty()) return err("zero frames (expected N >= 1 frames per decision interval)");
  for (std::size_t n = 0; n < frames.size(); ++n) {
    if (frames[n].capacity_bytes <= 0) {
      return err("frames[" + str(n) + "].capacity_bytes = " + str(frames[n].capacity_bytes) + " (expected > 0)");
    }
    if (frames[n].duration.ns <= 0) {
      return err("frames[" + str(n) + "].duration = " + str(frames[n].duration.ns) + " ns (expected > 0)");
    }
  }
  if (p.size() != static_cast<std::size_t>(c) * c) {
    return err("p has " + str(p.size()) + " entries (expected C x C = " + str(c * c) + ")");
  }
  for (int i = 0; i < c; ++i) {
    for (int j = 0; j < c; ++j) {
      const double v = p_ij(i, j);
      // NaN fails both comparisons, so it is caught here too.
      if (!(v >= 0.0 && v <= 1.0)) {
        return err("p[" + str(i) + "][" + str(j) + "] = " + str(v) + " (expected a probability in [0, 1])");
      }
    }
  }
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const SchedObject& obj = objects[o];
    const std::string name = "objects[" + str(o) + "]";
    if (obj.owner < 0 || obj.owner >= c) {
      return err(name + ".owner = " + str(obj.owner) + " (expected a vehicle index in [0, " + str(c) + "))");
    }
    if (obj.size_bytes <= 0) {
      return err(name + ".size_bytes = " + str(obj.size_bytes) + " (expected > 0)");
    }
    int prev = -1;
    for (const Interest& in : obj.interests) {
      if (in.receiver < 0 || in.receiver >= c) {
        return err(name + " interest receiver = " + str(in.receiver) + " (expected a vehicle index in [0, " +
                   str(c) + "))");
      }
      if (in.receiver == obj.owner) {
        return err(name + " interest receiver = " + str(in.receiver) + " is the owner (a sender does not receive its own object)");
      }
      if (in.receiver <= prev) {
        return err(name + " interests not sorted by receiver or duplicated at receiver " + str(in.receiver));
      }
      prev = in.receiver;
      if (!std::isfinite(in.reward) || in.reward < 0.0) {
        return err(name + " reward for receiver " + str(in.receiver) + " = " + str(in.reward) +
                   " (expected a finite value >= 0)");
      }
    }
  }
  return ok_status();
}

Expected<std::vector<Frame>> make_frames(double bandwidth_bps, Time interval, int n_frames) {
  if (!(bandwidth_bps > 0.0) || !std::isfinite(bandwidth_bps)) {
    return Error{"frames: bandwidth_bps = " + str(bandwidth_bps) + " (expected > 0)"};
  }
  if (interval.ns <= 0) return Error{"frames: interval = " + str(interval.ns) + " ns (expected > 0)"};
  if (n_frames <= 0) return Error{"frames: n_frames = " + str(n_frames) + " (expected >= 1)"};
  const Time duration{interval.ns / n_frames};
  // T^n = S_f^n / B (§4.2.2.1), so S_f^n = B * T^n / 8 bytes.
  const auto capacity = static_cast<std::int64_t>(std::floor(bandwidth_bps * duration.seconds() / 8.0));
  if (capacity <= 0) return Error{"frames: capacity rounds to 0 bytes (bandwidth too low or too many frames)"};
  return std::vector<Frame>(static_cast<std::size_t>(n_frames), Frame{capacity, duration});
}

void fill_rewards(const SchedulingProblem& problem, Schedule& schedule) {
  schedule.expected_reward = 0.0;
  schedule.scheduled_reward = 0.0;
  schedule.objects_sent = 0;
  for (const auto& frame : schedule.frames) {
    for (const ScheduledTx& tx : frame) {
      schedule.expected_reward += problem.expected_value(tx.object);
      for (const Interest& in : problem.objects[tx.object].interests) schedule.scheduled_reward += in.reward;
      ++schedule.objects_sent;
    }
  }
}

Status check_schedule(const SchedulingProblem& problem, const Schedule& schedule) {
  if (schedule.frames.size() != problem.frames.size()) {
    return Error{"schedule has " + str(schedule.frames.size()) + " frames, problem has " + str(problem.frames.size())};
  }
  std::vector<char> sent(problem.objects.size(), 0);
  for (std::size_t n = 0; n < schedule.frames.size(); ++n) {
    std::int64_t bytes = 0;
    for (const ScheduledTx& tx : schedule.frames[n]) {
      if (tx.object < 0 || tx.object >= problem.num_objects()) {
        return Error{"frame " + str(n) + ": object index " + str(tx.object) + " out of range"};
      }
      if (tx.sender != problem.objects[tx.object].owner) {
        return Error{"frame " + str(n) + ": object " + str(tx.object) + " sent by " + str(tx.sender) +
                     ", owner is " + str(problem.objects[tx.object].owner)};
      }
      if (sent[tx.object]) return Error{"object " + str(tx.object) + " sent twice in the interval"};
      sent[tx.object] = 1;
      bytes += problem.objects[tx.object].size_bytes;
    }
    if (bytes > problem.frames[n].capacity_bytes) {
      return Error{"frame " + str(n) + " carries " + str(bytes) + " bytes > capacity " +
                   str(problem.frames[n].capacity_bytes)};
    }
  }
  return ok_status();
}

std::vector<TxTiming> schedule_timing(const SchedulingProblem& problem, const Schedule& schedule) {
  std::vector<TxTiming> out;
  Time frame_start{};
  for (std::size_t n = 0; n < schedule.frames.size() && n < problem.frames.size(); ++n) {
    const Frame& f = problem.frames[n];
    std::int64_t bytes = 0;
    for (const ScheduledTx& tx : schedule.frames[n]) {
      bytes += problem.objects[tx.object].size_bytes;
      // Integer arithmetic in ns: end = start + T * bytes / S (T <= 1e9 ns, bytes << 1e9: no overflow).
      const std::int64_t offset = f.duration.ns * bytes / f.capacity_bytes;
      out.push_back(TxTiming{static_cast<int>(n), tx.object, frame_start + Time{offset}});
    }
    frame_start += f.duration;
  }
  return out;
}

}  // namespace autocast::scheduler

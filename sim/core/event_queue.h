// The discrete-event queue. Events are ordered by (time, priority, insertion sequence): ties never
// depend on pointer values or hash order, so a run replays exactly.
#pragma once

#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

#include "sim/core/time.h"

namespace autocast {

class EventQueue {
 public:
  using Handler = std::function<void()>;

  // Lower priority value runs first among events at the same time.
  void schedule(Time at, int priority, Handler handler);
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  Time next_time() const;  // requires !empty()
  Time now() const { return now_; }

  // Pops and runs the next event; returns false when the queue is empty.
  bool run_next();
  // Runs every event with time <= until; now() ends at `until`.
  void run_until(Time until);

 private:
  struct Entry {
    Time time;
    int priority;
    std::uint64_t seq;
    Handler handler;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      if (a.time != b.time) return a.time > b.time;
      if (a.priority != b.priority) return a.priority > b.priority;
      return a.seq > b.seq;
    }
  };
  std::priority_queue<Entry, std::vector<Entry>, Later> heap_;
  std::uint64_t next_seq_ = 0;
  Time now_{};
};

}  // namespace autocast

#include "sim/core/event_queue.h"

#include "sim/core/check.h"

namespace autocast {

void EventQueue::schedule(Time at, int priority, Handler handler) {
  AC_CHECK_MSG(at >= now_, "event scheduled in the past");
  heap_.push(Entry{at, priority, next_seq_++, std::move(handler)});
}

Time EventQueue::next_time() const {
  AC_CHECK(!heap_.empty());
  return heap_.top().time;
}

bool EventQueue::run_next() {
  if (heap_.empty()) return false;
  // Move the handler out before popping: the handler may schedule new events.
  Entry e = std::move(const_cast<Entry&>(heap_.top()));
  heap_.pop();
  now_ = e.time;
  e.handler();
  return true;
}

void EventQueue::run_until(Time until) {
  while (!heap_.empty() && heap_.top().time <= until) run_next();
  if (now_ < until) now_ = until;
}

}  // namespace autocast

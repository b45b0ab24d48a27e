// The wall clock of a run's record (RunRecord::wall_s), shared by its set-up and its loop. Never
// read by anything that changes a result.
#pragma once

#include <chrono>

namespace autocast::sim {

inline double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace autocast::sim

// A worker pool for the per-vehicle stages (sensing, object maps): each index of a loop is one
// vehicle's work and writes only that vehicle's outputs, so results do not depend on the number of
// threads or on which thread ran what. Workers sleep between loops (no spinning); one pool per run.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace autocast::sim {

class WorkerPool {
 public:
  // threads >= 1; 1 runs every loop inline on the calling thread.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return threads_; }
  // f(i) for every i in [0, n), on up to threads() threads; returns when all are done. Loops of
  // fewer than min_items run inline: waking a worker costs more than a few small items.
  void for_each(std::size_t n, const std::function<void(std::size_t)>& f, std::size_t min_items = 2);

 private:
  struct Arena;
  int threads_ = 1;
  std::unique_ptr<Arena> arena_;
};

}  // namespace autocast::sim

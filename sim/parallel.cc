#include "sim/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace autocast::sim {

// threads - 1 workers that sleep on a condition variable between loops (oneTBB's workers spin and
// sched_yield for a while after every loop, which on a shared 2-core machine takes CPU from the other
// sweep worker and from the serial stages); the calling thread takes indices too.
struct WorkerPool::Arena {
  explicit Arena(int threads) {
    for (int k = 1; k < threads; ++k) workers.emplace_back([this] { work(); });
  }
  ~Arena() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stop = true;
    }
    start.notify_all();
    for (auto& t : workers) t.join();
  }

  // Indices of the loop in hand until none is left; the first exception is kept for the caller.
  void take_indices() {
    for (std::size_t i = next.fetch_add(1, std::memory_order_relaxed); i < n; i = next.fetch_add(1, std::memory_order_relaxed)) {
      try {
        (*job)(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    }
  }

  void work() {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu);
        start.wait(lock, [&] { return stop || generation != seen; });
        if (stop) return;
        seen = generation;
      }
      take_indices();
      {
        std::lock_guard<std::mutex> lock(mu);
        if (--busy == 0) done.notify_one();
      }
    }
  }

  void run(std::size_t count, const std::function<void(std::size_t)>& f) {
    {
      std::lock_guard<std::mutex> lock(mu);
      job = &f;
      n = count;
      next.store(0, std::memory_order_relaxed);
      error = nullptr;
      busy = static_cast<int>(workers.size());
      ++generation;
    }
    start.notify_all();
    take_indices();
    std::unique_lock<std::mutex> lock(mu);
    done.wait(lock, [&] { return busy == 0; });
    job = nullptr;
    if (error) std::rethrow_exception(error);
  }

  std::vector<std::thread> workers;
  std::mutex mu;
  std::condition_variable start, done;
  const std::function<void(std::size_t)>* job = nullptr;
  std::size_t n = 0;
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  int busy = 0;
  std::uint64_t generation = 0;
  bool stop = false;
};

WorkerPool::WorkerPool(int threads) : threads_(std::max(1, threads)) {
  if (threads_ > 1) arena_ = std::make_unique<Arena>(threads_);
}

WorkerPool::~WorkerPool() = default;

void WorkerPool::for_each(std::size_t n, const std::function<void(std::size_t)>& f, std::size_t min_items) {
  if (!arena_ || n < std::max<std::size_t>(2, min_items)) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  // Indices one at a time from a shared counter: a vehicle's work (a LiDAR frame, an object map) is
  // large and uneven.
  arena_->run(n, f);
}

}  // namespace autocast::sim

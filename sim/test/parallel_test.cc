// The worker pool: every index of every loop runs exactly once, loop after loop (its workers sleep
// between loops and must neither miss one nor run one twice), and a loop's exception reaches the
// caller with the pool still usable.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "sim/parallel.h"

namespace autocast::sim {
namespace {

TEST(WorkerPool, EveryIndexOnceLoopAfterLoop) {
  for (int threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t loop = 0; loop < 2000; ++loop) {
      const std::size_t n = loop % 37;  // 0 and 1 run inline; the rest on the workers too
      std::vector<std::atomic<int>> hits(n);
      pool.for_each(n, [&](std::size_t i) { hits[i].fetch_add(1); });
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "threads " << threads << " loop " << loop << " index " << i;
    }
  }
}

TEST(WorkerPool, LoopsBelowMinItemsRunInlineOnTheCaller) {
  WorkerPool pool(2);
  const auto caller = std::this_thread::get_id();
  std::vector<std::thread::id> ran(7);
  pool.for_each(ran.size(), [&](std::size_t i) { ran[i] = std::this_thread::get_id(); }, 8);
  for (const auto& id : ran) EXPECT_EQ(id, caller);
}

TEST(WorkerPool, ExceptionReachesTheCallerAndThePoolGoesOn) {
  WorkerPool pool(2);
  EXPECT_THROW(pool.for_each(50, [](std::size_t i) {
    if (i == 17) throw std::runtime_error("index 17");
  }), std::runtime_error);
  std::atomic<int> sum{0};
  pool.for_each(10, [&](std::size_t i) { sum += static_cast<int>(i); });
  EXPECT_EQ(sum.load(), 45);
}

}  // namespace
}  // namespace autocast::sim

// WorkerPool: every item of a loop runs exactly once, on a worker index in
// [0, size()), over many loops of one pool (the threads are reused, as
// polish reuses them per colour class); uneven ranges and n not a multiple
// of the chunk; a one-thread pool runs in the caller; an exception thrown
// by a body reaches the caller and the pool still works afterwards; a range
// may wait for an earlier one (they are taken in order).
#include "hexframe/util/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

using hexframe::WorkerPool;

TEST(WorkerPool, ARangeMayWaitForAnEarlierOne) {
  // Range r waits until range r - 1 has started: this returns only if no
  // range is taken before the ones below it (a hang fails by ctest's time
  // limit).
  for (int threads : {1, 2, 3}) {
    WorkerPool pool(threads);
    for (int loop = 0; loop < 20; ++loop) {
      const int n = pool.size() + 2;
      std::vector<std::atomic<int>> started(n);
      pool.run(n, 1, [&](int, int b, int e) {
        for (int r = b; r < e; ++r) {
          while (r > 0 && started[r - 1].load() == 0) std::this_thread::yield();
          started[r] = 1;
        }
      });
      for (auto& s : started) EXPECT_EQ(s.load(), 1);
    }
  }
}

TEST(WorkerPool, EveryItemOnceOverManyLoops) {
  WorkerPool pool(4);
  ASSERT_GE(pool.size(), 1);
  ASSERT_LE(pool.size(), 4);
  for (int n : {1, 5, 16, 17, 1000, 4099}) {
    for (int chunk : {1, 3, 16, 5000}) {
      std::vector<std::atomic<int>> hits(n);
      std::atomic<int> bad_worker{0}, bad_range{0};
      pool.run(n, chunk, [&](int w, int b, int e) {
        if (w < 0 || w >= pool.size()) ++bad_worker;
        if (b < 0 || e > n || b >= e || (pool.size() > 1 && n > chunk && e - b > chunk)) ++bad_range;
        for (int i = b; i < e; ++i) ++hits[i];
      });
      EXPECT_EQ(bad_worker.load(), 0) << "n " << n << " chunk " << chunk;
      EXPECT_EQ(bad_range.load(), 0) << "n " << n << " chunk " << chunk;
      int wrong = 0;
      for (auto& h : hits) wrong += h.load() != 1;
      EXPECT_EQ(wrong, 0) << "n " << n << " chunk " << chunk;
    }
  }
}

TEST(WorkerPool, UsesMoreThanOneThreadWhenItHasThem) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one core";
  WorkerPool pool(2);
  if (pool.size() < 2) GTEST_SKIP() << "no second thread could start";
  // Slow items and chunks of one: the pool thread takes some of them.
  std::vector<int> by(64, -1);
  pool.run(64, 1, [&](int w, int b, int e) {
    for (int i = b; i < e; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      by[i] = w;
    }
  });
  int on_pool_thread = 0;
  for (int w : by) on_pool_thread += w == 1;
  EXPECT_GT(on_pool_thread, 0);
}

TEST(WorkerPool, OneThreadRunsInTheCaller) {
  WorkerPool pool(1);
  EXPECT_EQ(pool.size(), 1);
  const auto caller = std::this_thread::get_id();
  int calls = 0, items = 0;
  bool elsewhere = false;
  pool.run(100, 7, [&](int w, int b, int e) {
    ++calls;
    items += e - b;
    elsewhere = elsewhere || w != 0 || std::this_thread::get_id() != caller;
  });
  EXPECT_EQ(items, 100);
  EXPECT_GE(calls, 1);
  EXPECT_FALSE(elsewhere);
  EXPECT_EQ(calls, 1);
  pool.run(0, 4, [&](int, int, int) { ++calls; });  // nothing to do: no call
  EXPECT_EQ(calls, 1);
}

TEST(WorkerPool, AnExceptionReachesTheCallerAndThePoolGoesOn) {
  WorkerPool pool(3);
  EXPECT_THROW(pool.run(1000, 10,
                        [&](int, int b, int) {
                          if (b == 500) throw std::runtime_error("item 500");
                        }),
               std::runtime_error);
  std::atomic<int> items{0};
  pool.run(1000, 10, [&](int, int b, int e) { items += e - b; });
  EXPECT_EQ(items.load(), 1000);
}

}  // namespace

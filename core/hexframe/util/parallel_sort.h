// parallel_sort: std::sort of `items` on up to two threads of `pool`.
//
// The two halves are sorted on their own threads and merged. For a strict
// total order on distinct items (every caller's: keys paired with unique
// indices) the result is the one std::sort gives, whatever the thread
// count. Below kMinParallelSort items, or on a pool of one thread (the
// wasm build), it is std::sort itself. Polish sorts its queue by this each
// round (a million vertices at the mean sweep of a 1M-hex mesh).
#pragma once

#include <algorithm>
#include <vector>

#include "hexframe/util/worker_pool.h"

namespace hexframe {

constexpr int kMinParallelSort = 1 << 16;

template <class T>
void parallel_sort(std::vector<T>& items, WorkerPool& pool) {
  const int n = static_cast<int>(items.size());
  if (pool.size() < 2 || n < kMinParallelSort) {
    std::sort(items.begin(), items.end());
    return;
  }
  const int half = n / 2;
  pool.run(2, 1, [&](int, int lo, int hi) {
    for (int part = lo; part < hi; ++part)
      std::sort(items.begin() + (part == 0 ? 0 : half), part == 0 ? items.begin() + half : items.end());
  });
  std::vector<T> merged(items.size());
  std::merge(items.begin(), items.begin() + half, items.begin() + half, items.end(), merged.begin());
  items.swap(merged);
}

}  // namespace hexframe

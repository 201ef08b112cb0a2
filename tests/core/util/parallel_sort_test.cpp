// parallel_sort: on distinct (key, index) pairs, above and below
// kMinParallelSort, with pools of one to three threads, the same order as
// std::sort; ties in the key are broken by the index as there.
#include "hexframe/util/parallel_sort.h"

#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

namespace {

using namespace hexframe;

std::vector<std::pair<double, int>> random_items(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> key(0, n / 8);  // many equal keys
  std::vector<std::pair<double, int>> items(n);
  for (int i = 0; i < n; ++i) items[i] = {static_cast<double>(key(rng)), i};
  std::shuffle(items.begin(), items.end(), rng);
  return items;
}

TEST(ParallelSort, SameOrderAsStdSort) {
  for (int n : {0, 1, 1000, kMinParallelSort - 1, kMinParallelSort, 3 * kMinParallelSort + 7}) {
    const auto items = random_items(n, 11 + n);
    auto expected = items;
    std::sort(expected.begin(), expected.end());
    for (int threads : {1, 2, 3}) {
      WorkerPool pool(threads);
      auto got = items;
      parallel_sort(got, pool);
      EXPECT_EQ(got, expected) << n << " items, " << threads << " threads";
    }
  }
}

}  // namespace

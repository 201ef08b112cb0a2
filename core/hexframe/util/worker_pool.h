// WorkerPool: a fixed set of threads that run one parallel loop at a time.
//
// run(n, chunk, body) calls body(worker, begin, end) on ranges that cover
// [0, n) exactly once, `chunk` items each (the last may be shorter), spread
// over the pool's threads and the calling thread (a pool of one thread, or
// n <= chunk, makes one call on [0, n) in the caller); it returns when all
// are done, rethrowing the first exception a body threw (ranges not yet
// taken are then skipped). `worker`, in
// [0, size()), names the thread that runs the range (for per-thread
// scratch; the caller is worker 0).
// Ranges are taken from a shared counter (dynamic scheduling): a thread
// that finishes early takes more, so items of uneven cost balance. Which
// worker runs a range, and when, varies from run to run: bodies must only
// touch state their items do not share, and results must not depend on
// that order. One order is kept: ranges are taken in increasing order of
// begin, and a taken range runs at once on the thread that took it, so a
// range may wait for an earlier one to make progress (in a one-call run,
// the earlier items come first). analysis/vertex_colouring.h relies on it.
// The threads start once, in the constructor, and sleep between loops:
// polish runs one loop per colour class, hundreds per stage, and a
// std::thread per loop cost both its start-up and an even split that left
// one core idle while the other finished the dearer half. A thread that
// cannot be started leaves a smaller pool. The wasm build has no threads:
// size() is 1 and run is a plain loop.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hexframe {

class WorkerPool {
 public:
  using Body = std::function<void(int worker, int begin, int end)>;

  // threads: the pool's size, the caller included (at least 1).
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }
  void run(int n, int chunk, const Body& body);

 private:
  void work(int worker);
  void take_ranges(int worker);

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  // The loop being run; generation_ counts loops so a sleeping thread
  // knows a new one started.
  const Body* body_ = nullptr;
  int n_ = 0, chunk_ = 1;
  int next_ = 0;     // first item not yet taken (under mutex_)
  int running_ = 0;  // pool threads still in the current loop
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace hexframe

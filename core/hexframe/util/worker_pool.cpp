#include "hexframe/util/worker_pool.h"

#include <algorithm>
#include <system_error>

namespace hexframe {

WorkerPool::WorkerPool(int threads) {
#if !defined(__EMSCRIPTEN__)
  for (int w = 1; w < threads; ++w) {
    try {
      threads_.emplace_back([this, w] { work(w); });
    } catch (const std::system_error&) {  // no more threads: a smaller pool
      break;
    }
  }
#else
  (void)threads;
#endif
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

// Ranges are taken under the mutex: a range is tens of vertex visits (some
// microseconds each), so one lock per range costs nothing measurable and
// keeps the bookkeeping simple.
void WorkerPool::take_ranges(int worker) {
  for (;;) {
    int begin;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (next_ >= n_ || error_) return;
      begin = next_;
      next_ = std::min(n_, next_ + chunk_);
    }
    try {
      (*body_)(worker, begin, std::min(n_, begin + chunk_));
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      return;
    }
  }
}

void WorkerPool::work(int worker) {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    take_ranges(worker);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--running_ == 0) done_.notify_one();
    }
  }
}

void WorkerPool::run(int n, int chunk, const Body& body) {
  if (n <= 0) return;
  chunk = std::max(1, chunk);
  if (threads_.empty() || n <= chunk) {
    body(0, 0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    n_ = n;
    chunk_ = chunk;
    next_ = 0;
    running_ = static_cast<int>(threads_.size());
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  take_ranges(0);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return running_ == 0; });
    body_ = nullptr;
    error = error_;
    error_ = nullptr;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace hexframe

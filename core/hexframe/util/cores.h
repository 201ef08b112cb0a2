// usable_cores: how many cores this process may run on (its CPU affinity
// mask on Linux, else std::thread::hardware_concurrency), at least 1; always
// 1 in the wasm build, which is single-threaded.
// worker_threads: the threads a stage uses for Options::threads = requested
// (0: usable_cores()), at most 16; 1 in the wasm build.
#pragma once

#include <algorithm>
#include <thread>

#if defined(__linux__) && !defined(__EMSCRIPTEN__)
#include <sched.h>
#endif

namespace hexframe {

inline int usable_cores() {
#if defined(__EMSCRIPTEN__)
  return 1;
#else
  int cores = static_cast<int>(std::thread::hardware_concurrency());
#if defined(__linux__)
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) cores = CPU_COUNT(&set);
#endif
  return std::max(1, cores);
#endif
}

inline int worker_threads(int requested) {
#if defined(__EMSCRIPTEN__)
  (void)requested;
  return 1;
#else
  return std::max(1, std::min(requested > 0 ? requested : usable_cores(), 16));
#endif
}

}  // namespace hexframe

// usable_cores: how many cores this process may run on (its CPU affinity
// mask on Linux, else std::thread::hardware_concurrency), at least 1; always
// 1 in the wasm build, which is single-threaded.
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

}  // namespace hexframe

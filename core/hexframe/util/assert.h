// Always-on invariant checks. HF_ASSERT stays in Release builds (cheap checks
// of the library's own invariants, never input validation: bad input throws
// hexframe::Error). HF_DEBUG_ASSERT is for hot loops and vanishes with NDEBUG.
#pragma once

#include <string>

#include "hexframe/util/error.h"

#define HF_ASSERT(cond)                                                              \
  do {                                                                               \
    if (!(cond))                                                                     \
      throw ::hexframe::Error(std::string("internal error: ") + #cond + " at " +     \
                              __FILE__ + ":" + std::to_string(__LINE__));            \
  } while (0)

#ifdef NDEBUG
#define HF_DEBUG_ASSERT(cond) ((void)0)
#else
#define HF_DEBUG_ASSERT(cond) HF_ASSERT(cond)
#endif

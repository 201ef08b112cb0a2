// std::from_chars for double, which the libc++ of Debian's Emscripten 3.1.6
// (LLVM 14) lacks: the core's text readers call it, so wasm/CMakeLists.txt
// force-includes this header into hexframe_core's sources.
//
// Same contract as C++17's: [first, last) must be exactly a decimal number
// (no leading space, no '+', no hex form, no "0x"); on success ptr points
// past it; out-of-range values give errc::result_out_of_range with ptr past
// the number. Conversion is musl's strtod, which rounds correctly like the
// native libstdc++ from_chars, so both builds read the same doubles.
// Cost: one copy of the token.
#pragma once

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#if defined(__EMSCRIPTEN__) && defined(_LIBCPP_VERSION) && _LIBCPP_VERSION < 15000
namespace std {
inline from_chars_result from_chars(const char* first, const char* last, double& value,
                                    chars_format fmt = chars_format::general) {
  (void)fmt;
  from_chars_result fail{first, errc::invalid_argument};
  if (first == last) return fail;
  const char c = *first;
  if (!(c == '-' || c == '.' || (c >= '0' && c <= '9') || c == 'i' || c == 'I' || c == 'n' ||
        c == 'N'))
    return fail;
  for (const char* p = first; p != last; ++p)
    if (*p == 'x' || *p == 'X' || *p == 'p' || *p == 'P') return fail;
  const std::string copy(first, last);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(copy.c_str(), &end);
  if (end == copy.c_str()) return fail;
  const char* ptr = first + (end - copy.c_str());
  if (errno == ERANGE) return {ptr, errc::result_out_of_range};
  value = x;
  return {ptr, errc()};
}
}  // namespace std
#endif

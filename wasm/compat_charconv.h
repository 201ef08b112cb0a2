// std::from_chars and std::to_chars for double, which the libc++ of Debian's
// Emscripten 3.1.6 (LLVM 14) lacks: the core's readers and writers call them,
// so wasm/CMakeLists.txt force-includes this header into hexframe_core.
//
// from_chars(first, last, double&[, fmt]): as C++17's, [first, last) must
// be exactly a decimal number (no leading space, no '+', no hex form); on
// success ptr points past it; values that become 0 or infinite give
// errc::result_out_of_range (subnormals are in range). Conversion is musl's
// strtod, correctly rounded like the native libstdc++ from_chars, so both
// builds read the same doubles. Cost: one copy of the number's characters.
//
// to_chars(first, last, double): C++17's shortest round-trip form: the fewest
// significant digits that read back to the same double (the nearest such
// decimal, from musl's correctly rounded printf), written in fixed or
// scientific notation, whichever is shorter (fixed on a tie), as %f / %e
// would; integers in fixed form are written exactly (the closest of the
// equally short strings). Checked against libstdc++ on 3M random doubles.
// Returns errc::value_too_large when it does not fit. Cost: up to 17
// snprintf + strtod pairs.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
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
  // Callers pass the rest of the buffer as [first, last): copy only the run
  // of characters a decimal number, "inf", "infinity" or "nan" can use (no
  // 'x' or 'p', so strtod cannot read a hex float), else parsing a file
  // would cost its size squared.
  const char* end_of_run = first;
  while (end_of_run != last && std::strchr("0123456789+-.eEiInNfFtTyYaA", *end_of_run) != nullptr &&
         *end_of_run != '\0')
    ++end_of_run;
  const std::string copy(first, end_of_run);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(copy.c_str(), &end);
  if (end == copy.c_str()) return fail;
  const char* ptr = first + (end - copy.c_str());
  // musl flags subnormal results too; like libstdc++, only a result that
  // became 0 or infinite is out of range.
  if (errno == ERANGE && (x == 0 || std::isinf(x))) return {ptr, errc::result_out_of_range};
  value = x;
  return {ptr, errc()};
}

inline std::string hexframe_shortest_double(double value) {
  if (std::isnan(value)) return std::signbit(value) ? "-nan" : "nan";
  if (std::isinf(value)) return value < 0 ? "-inf" : "inf";
  if (value == 0) return std::signbit(value) ? "-0" : "0";
  char sci[40];
  int digits = 1;
  for (; digits < 17; ++digits) {
    std::snprintf(sci, sizeof sci, "%.*e", digits - 1, value);
    if (std::strtod(sci, nullptr) == value) break;
  }
  std::snprintf(sci, sizeof sci, "%.*e", digits - 1, value);
  // sci = [-]d[.ddd]e(+|-)XX: split into sign, digit string and exponent.
  const std::string s(sci);
  const bool negative = s[0] == '-';
  const std::size_t epos = s.find('e');
  std::string mant = s.substr(negative ? 1 : 0, epos - (negative ? 1 : 0));
  const int exponent = std::atoi(s.c_str() + epos + 1);
  std::string d;
  for (char c : mant)
    if (c != '.') d += c;
  const int p = static_cast<int>(d.size());
  std::string fixed;
  if (exponent >= p - 1) {
    // An integer: all its digits are needed anyway, and of the equally long
    // strings C++17 picks the one closest to the value: the exact integer.
    char exact[400];
    std::snprintf(exact, sizeof exact, "%.0f", std::fabs(value));
    fixed = exact;
  } else if (exponent >= 0) {
    fixed = d.substr(0, exponent + 1) + "." + d.substr(exponent + 1);
  } else {
    fixed = "0." + std::string(-exponent - 1, '0') + d;
  }
  if (negative) fixed = "-" + fixed;
  return fixed.size() <= s.size() ? fixed : s;
}

inline to_chars_result to_chars(char* first, char* last, double value) {
  const std::string text = hexframe_shortest_double(value);
  if (static_cast<std::ptrdiff_t>(text.size()) > last - first) return {last, errc::value_too_large};
  std::memcpy(first, text.data(), text.size());
  return {first + text.size(), errc()};
}
}  // namespace std
#endif

// hexframe::Error: the one exception the core throws for bad input.
//
// what() is a single line, "FILE:PLACE: cause", where PLACE is "line N" for
// text formats or "byte N" for binary ones, and is left out when it does not
// apply. Front ends catch it once (the CLI prints what() and exits 2, wasm
// returns it as a message). Expected outcomes such as "still inverted" are
// Report values, never exceptions.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace hexframe {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// "file:line N: cause"; line <= 0 leaves the place out.
inline Error error_at_line(const std::string& file, long line, const std::string& cause) {
  if (line <= 0) return Error(file + ": " + cause);
  return Error(file + ":line " + std::to_string(line) + ": " + cause);
}

// "file:byte N: cause", for binary data.
inline Error error_at_byte(const std::string& file, std::size_t offset, const std::string& cause) {
  return Error(file + ":byte " + std::to_string(offset) + ": " + cause);
}

}  // namespace hexframe

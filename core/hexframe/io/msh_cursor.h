// MshCursor: the reading position in an MSH file, with the primitive reads the
// MSH reader needs: whitespace-separated text tokens (ints by std::from_chars,
// doubles by std::from_chars), raw lines, and fixed-width binary values in the
// file's byte order.
//
// Errors: fail() throws hexframe::Error "name:line N: cause" while the cursor
// is in text mode and "name:byte N: cause" in binary mode (set once the file
// is known to be binary). Every read checks the remaining size first, and
// check_count() refuses a declared count that the remaining bytes cannot hold,
// so no allocation is made from an absurd count. Each read is O(its length);
// lines are counted as the cursor passes them. Binary blocks of fixed-width
// records are read by take() (one bounds check for the whole block) and
// load_*() per value.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "hexframe/util/error.h"

namespace hexframe {

class MshCursor {
 public:
  MshCursor(const std::string& bytes, const std::string& name)
      : data_(bytes.data()), size_(bytes.size()), name_(name) {}

  std::size_t pos() const { return pos_; }
  long line() const { return line_; }
  std::size_t remaining() const { return size_ - pos_; }
  bool at_end() const { return pos_ >= size_; }
  const char* data() const { return data_; }
  const std::string& name() const { return name_; }

  // Goes back to a position saved with pos() and line() (for look-ahead).
  void seek(std::size_t pos, long line) {
    pos_ = pos;
    line_ = line;
  }

  void set_binary(bool binary, bool swap) {
    binary_ = binary;
    swap_ = swap;
  }
  bool binary() const { return binary_; }

  [[noreturn]] void fail(const std::string& cause) const { fail_at(pos_, line_, cause); }
  [[noreturn]] void fail_at(std::size_t pos, long line, const std::string& cause) const {
    if (binary_) throw error_at_byte(name_, pos, cause);
    throw error_at_line(name_, line, cause);
  }

  // Skips spaces, tabs, CR and LF.
  void skip_ws() {
    while (pos_ < size_) {
      const char c = data_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++pos_;
    }
  }

  // Skips spaces, tabs and CR, then one LF if present (the end of a text line
  // before binary data).
  void skip_line_end() {
    while (pos_ < size_ && (data_[pos_] == ' ' || data_[pos_] == '\t' || data_[pos_] == '\r')) ++pos_;
    if (pos_ < size_ && data_[pos_] == '\n') {
      ++pos_;
      ++line_;
    }
  }

  // The rest of the current line without CR/LF and trailing blanks; moves past it.
  std::string_view read_line() {
    const std::size_t start = pos_;
    const void* nl = pos_ < size_ ? std::memchr(data_ + pos_, '\n', size_ - pos_) : nullptr;
    std::size_t end = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - data_) : size_;
    pos_ = nl ? end + 1 : size_;
    if (nl) ++line_;
    while (end > start && (data_[end - 1] == '\r' || data_[end - 1] == ' ' || data_[end - 1] == '\t')) --end;
    return std::string_view(data_ + start, end - start);
  }

  // The next whitespace-separated token (empty at the end of the file).
  std::string_view read_token() {
    skip_ws();
    const std::size_t start = pos_;
    while (pos_ < size_) {
      const char c = data_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n') break;
      ++pos_;
    }
    return std::string_view(data_ + start, pos_ - start);
  }

  long long read_int(const char* what) {
    skip_ws();
    const char* first = data_ + pos_;
    const char* last = data_ + size_;
    if (first < last && *first == '+') ++first;
    long long value = 0;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || (ptr < last && !is_space(*ptr))) bad_token(what, "an integer");
    pos_ = static_cast<std::size_t>(ptr - data_);
    return value;
  }

  // An int that must fit in 32 bits.
  int read_i32(const char* what) {
    const std::size_t at = pos_;
    const long line = line_;
    const long long v = read_int(what);
    if (v < INT32_MIN || v > INT32_MAX) fail_at(at, line, std::string(what) + " out of range: " + std::to_string(v));
    return static_cast<int>(v);
  }

  // A count or tag: a non-negative integer (up to 2^64 - 1, as size_t tags).
  std::uint64_t read_size(const char* what) {
    skip_ws();
    const char* first = data_ + pos_;
    const char* last = data_ + size_;
    if (first < last && *first == '+') ++first;
    if (first < last && *first == '-') {
      const std::size_t at = pos_;
      const long line = line_;
      std::string_view tok = read_token();
      fail_at(at, line, std::string(what) + " is negative: " + describe(tok));
    }
    std::uint64_t value = 0;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || (ptr < last && !is_space(*ptr))) bad_token(what, "an integer");
    pos_ = static_cast<std::size_t>(ptr - data_);
    return value;
  }

  double read_double(const char* what) {
    skip_ws();
    const char* first = data_ + pos_;
    const char* last = data_ + size_;
    if (first < last && *first == '+') ++first;
    double value = 0;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range) {
      // Denormal or overflowing text: fall back to strtod's rounding.
      std::string tok(first, static_cast<std::size_t>(ptr - first));
      value = std::strtod(tok.c_str(), nullptr);
    } else if (ec != std::errc() || (ptr < last && !is_space(*ptr))) {
      bad_token(what, "a number");
    }
    pos_ = static_cast<std::size_t>(ptr - data_);
    return value;
  }

  // Refuses `count` items of at least `min_bytes` each when the rest of the
  // file is too short to hold them.
  // In a binary section, a count that would fit when read in the other
  // byte order (as 8 or as 4 bytes) is reported as a byte-order mismatch,
  // the usual cause (a file whose data do not match its endianness flag).
  void check_count(std::uint64_t count, std::size_t min_bytes, const char* what) const {
    if (min_bytes == 0) min_bytes = 1;
    if (count <= remaining() / min_bytes) return;
    if (binary_) {
      const std::uint64_t s64 = swap64(count);
      const std::uint64_t s32 = count <= 0xffffffffu ? swap32(static_cast<std::uint32_t>(count)) : count;
      const std::uint64_t other = s64 <= remaining() / min_bytes ? s64 : s32;
      if (other <= remaining() / min_bytes)
        fail(std::string("the file's byte order does not match its endianness flag: declared ") + what +
             " count " + std::to_string(count) + " exceeds the remaining " + std::to_string(remaining()) +
             " bytes, and read in the other byte order it is " + std::to_string(other));
    }
    fail(std::string("declared ") + what + " count " + std::to_string(count) +
         " exceeds what the remaining " + std::to_string(remaining()) + " bytes can hold");
  }

  // Binary reads in the file's byte order.
  void need(std::size_t n, const char* what) const {
    if (n > remaining()) fail(std::string("file ends inside ") + what);
  }
  std::int32_t bin_i32(const char* what) {
    need(4, what);
    std::uint32_t u;
    std::memcpy(&u, data_ + pos_, 4);
    if (swap_) u = swap32(u);
    pos_ += 4;
    std::int32_t v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  std::uint64_t bin_u64(const char* what) {
    need(8, what);
    std::uint64_t u;
    std::memcpy(&u, data_ + pos_, 8);
    if (swap_) u = swap64(u);
    pos_ += 8;
    return u;
  }
  double bin_f64(const char* what) {
    const std::uint64_t u = bin_u64(what);
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
  // A count or tag stored as size_t (8 bytes) or int (4 bytes).
  std::uint64_t bin_size(int width, const char* what) {
    if (width == 8) return bin_u64(what);
    const std::size_t at = pos_;
    const std::int32_t v = bin_i32(what);
    if (v < 0) fail_at(at, line_, std::string(what) + " is negative: " + std::to_string(v));
    return static_cast<std::uint64_t>(v);
  }
  void skip(std::size_t n, const char* what) {
    need(n, what);
    pos_ += n;
  }
  // The next n bytes, moving past them (for whole blocks of fixed-width
  // records, read with load_* below after one bounds check).
  const char* take(std::size_t n, const char* what) {
    need(n, what);
    const char* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  bool swap() const { return swap_; }

  // Fixed-width values at p in the file's byte order (no bounds check: p
  // comes from take()).
  std::uint64_t load_u64(const char* p) const {
    std::uint64_t u;
    std::memcpy(&u, p, 8);
    return swap_ ? swap64(u) : u;
  }
  std::int32_t load_i32(const char* p) const {
    std::uint32_t u;
    std::memcpy(&u, p, 4);
    if (swap_) u = swap32(u);
    std::int32_t v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  double load_f64(const char* p) const {
    const std::uint64_t u = load_u64(p);
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }

  // Consumes `text` (after whitespace) or fails naming what was expected.
  void expect(std::string_view text) {
    skip_ws();
    const std::size_t at = pos_;
    const long line = line_;
    std::string_view tok = read_token();
    if (tok != text) {
      fail_at(at, line, "expected '" + std::string(text) + "', found " + describe(tok));
    }
  }

  static std::string describe(std::string_view tok) {
    if (tok.empty()) return "end of file";
    std::string s(tok.substr(0, 40));
    for (char& c : s)
      if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    if (tok.size() > 40) s += "...";
    return "'" + s + "'";
  }

  static std::uint32_t swap32(std::uint32_t u) {
    return (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
  }
  static std::uint64_t swap64(std::uint64_t u) {
    return (static_cast<std::uint64_t>(swap32(static_cast<std::uint32_t>(u))) << 32) |
           swap32(static_cast<std::uint32_t>(u >> 32));
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

  [[noreturn]] void bad_token(const char* what, const char* kind) {
    const std::size_t at = pos_;
    std::string_view tok = read_token();
    fail_at(at, line_, std::string("expected ") + kind + " (" + what + "), found " + describe(tok));
  }

  const char* data_;
  std::size_t size_;
  std::string name_;
  std::size_t pos_ = 0;
  long line_ = 1;
  bool binary_ = false;
  bool swap_ = false;
};

}  // namespace hexframe

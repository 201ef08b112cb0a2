#include "hexframe/io/text_scan.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

namespace hexframe {

namespace {

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::string quoted(std::string_view t) {
  constexpr std::size_t kMax = 40;
  std::string s(t.substr(0, kMax));
  if (t.size() > kMax) s += "...";
  return "\"" + s + "\"";
}

}  // namespace

bool equals_lower(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != b[i]) return false;
  }
  return true;
}

void TextScan::skip_space() {
  const std::size_t n = bytes_.size();
  while (pos_ < n) {
    const char c = bytes_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (c == '#' && hash_comments_) {
      while (pos_ < n && bytes_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

TextToken TextScan::next() {
  skip_space();
  TextToken t;
  t.offset = pos_;
  t.line = line_;
  const std::size_t n = bytes_.size();
  std::size_t end = pos_;
  while (end < n && !is_space(bytes_[end])) ++end;
  t.text = bytes_.substr(pos_, end - pos_);
  pos_ = end;
  return t;
}

TextToken TextScan::peek() {
  const std::size_t pos = pos_;
  const long line = line_;
  TextToken t = next();
  pos_ = pos;
  line_ = line;
  return t;
}

void TextScan::skip_tokens(std::size_t count, const char* what) {
  for (std::size_t i = 0; i < count; ++i)
    if (next().empty()) throw error(line_, std::string("file ends inside ") + what);
}

TextToken TextScan::expect_token(const char* what) {
  TextToken t = next();
  if (t.empty()) throw error(line_, std::string("file ends where ") + what + " was expected");
  return t;
}

long long TextScan::parse_int(const TextToken& t, const char* what) const {
  if (t.empty()) throw error(line_, std::string("file ends where ") + what + " was expected");
  const char* first = t.text.data();
  const char* last = first + t.text.size();
  if (*first == '+' && last - first > 1 && first[1] != '-') ++first;
  long long value = 0;
  const auto r = std::from_chars(first, last, value);
  if (r.ec == std::errc::result_out_of_range)
    throw error(t.line, std::string(what) + " " + quoted(t.text) + " is out of range");
  if (r.ec != std::errc() || r.ptr != last)
    throw error(t.line, std::string("expected ") + what + " (an integer), found " + quoted(t.text));
  return value;
}

double TextScan::parse_double(const TextToken& t, const char* what) const {
  if (t.empty()) throw error(line_, std::string("file ends where ") + what + " was expected");
  const char* first = t.text.data();
  const char* last = first + t.text.size();
  if (*first == '+' && last - first > 1 && first[1] != '-') ++first;
  double value = 0;
  const auto r = std::from_chars(first, last, value, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range && r.ptr == last) {
    // Underflow (e.g. 1e-400) is a valid tiny number; strtod gives it as 0
    // or a subnormal, and overflow as HUGE_VAL, refused below as non-finite.
    const std::string copy(first, last);
    value = std::strtod(copy.c_str(), nullptr);
  } else if (r.ec != std::errc() || r.ptr != last) {
    throw error(t.line, std::string("expected ") + what + " (a number), found " + quoted(t.text));
  }
  if (!std::isfinite(value))
    throw error(t.line, std::string(what) + " " + quoted(t.text) + " is not a finite number");
  return value;
}

long long TextScan::read_int(const char* what) { return parse_int(next(), what); }

double TextScan::read_double(const char* what) { return parse_double(next(), what); }

std::string_view TextScan::read_line() {
  const std::size_t n = bytes_.size();
  std::size_t end = pos_;
  while (end < n && bytes_[end] != '\n') ++end;
  std::string_view line = bytes_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end;
  if (pos_ < n) {
    ++pos_;
    ++line_;
  }
  return line;
}

void TextScan::seek(std::size_t pos) {
  for (; pos_ < pos && pos_ < bytes_.size(); ++pos_)
    if (bytes_[pos_] == '\n') ++line_;
}

void TextScan::check_count_fits(long long count, long long tokens_per_record, long line,
                                const char* what) const {
  if (count < 0) throw error(line, std::string(what) + " count " + std::to_string(count) + " is negative");
  const long long room = static_cast<long long>(remaining()) + 1;
  const long long per = 2 * tokens_per_record;
  if (per > 0 && count > room / per)
    throw error(line, std::string(what) + " declares " + std::to_string(count) +
                          " records, more than the rest of the file can hold (" +
                          std::to_string(remaining()) + " bytes)");
}

}  // namespace hexframe

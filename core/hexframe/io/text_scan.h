// TextScan: a whitespace-token scanner over a file's bytes, with line numbers,
// shared by the MEDIT and VTK readers.
//
// Input : the whole file as a string_view (not copied: it must outlive the
//         scanner) and the file name used in error messages. With
//         `hash_comments`, a token starting with '#' begins a comment that runs
//         to the end of its line (MEDIT); VTK has no comments.
// Tokens: maximal runs of bytes other than ' ', '\t', '\r', '\n', '\v', '\f'.
//         Each token knows its byte offset and 1-based line, so readers can
//         record where a value sits (coordinate spans) and name the line of a
//         bad value. CRLF files work because '\r' is whitespace.
// Errors: read_int / read_double / expect_token throw hexframe::Error
//         "name:line N: cause" for a missing (end of file), non-numeric,
//         out-of-range or (for coordinates) non-finite value. Numbers are
//         parsed with std::from_chars (a leading '+' is accepted); the whole
//         token must be the number.
// Cost  : O(bytes scanned); no allocation per token.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "hexframe/util/error.h"

namespace hexframe {

struct TextToken {
  std::string_view text;   // empty at end of file
  std::size_t offset = 0;  // byte offset of the first character
  long line = 0;           // 1-based line of the token
  bool empty() const { return text.empty(); }
  std::size_t end() const { return offset + text.size(); }
};

class TextScan {
 public:
  TextScan(std::string_view bytes, std::string name, bool hash_comments)
      : bytes_(bytes), name_(std::move(name)), hash_comments_(hash_comments) {}

  // The next token (empty at end of file), consumed or not.
  TextToken next();
  TextToken peek();

  // Consumes `count` tokens without parsing them; throws naming `what` if
  // the file ends first.
  void skip_tokens(std::size_t count, const char* what);

  // The next token, which must exist; `what` names it in the error.
  TextToken expect_token(const char* what);

  // The next token as an integer / finite double; `what` names the value.
  long long read_int(const char* what);
  double read_double(const char* what);
  // Parse an existing token (same rules and messages).
  long long parse_int(const TextToken& t, const char* what) const;
  double parse_double(const TextToken& t, const char* what) const;

  // The rest of the current line, without its line end, and moves to the
  // start of the next line. Used for line-oriented headers (VTK).
  std::string_view read_line();
  // True when only whitespace (and comments) is left.
  bool at_end() {
    skip_space();
    return pos_ >= bytes_.size();
  }

  // Moves to byte `pos` (>= the current position, <= the size), past binary
  // data embedded in a text file (legacy VTK BINARY). Line numbers keep
  // counting the '\n' bytes passed, as a text editor would.
  void seek(std::size_t pos);
  std::string_view bytes() const { return bytes_; }

  long line() const { return line_; }
  std::size_t offset() const { return pos_; }
  // Bytes from the current position to the end of the file.
  std::size_t remaining() const { return bytes_.size() - pos_; }
  const std::string& name() const { return name_; }

  // "name:line N: cause".
  Error error(long line, const std::string& cause) const { return error_at_line(name_, line, cause); }

  // Checks, before anything is allocated, that `count` records of
  // `tokens_per_record` tokens can fit in the rest of the file (each token
  // needs at least one character and one separator).
  void check_count_fits(long long count, long long tokens_per_record, long line,
                        const char* what) const;

 private:
  void skip_space();

  std::string_view bytes_;
  std::string name_;
  bool hash_comments_;
  std::size_t pos_ = 0;
  long line_ = 1;
};

// True if `a` equals `b` ignoring ASCII case; `b` is lower case.
bool equals_lower(std::string_view a, std::string_view b);

// True if the token starts like a number ([0-9+-.]).
inline bool looks_numeric(std::string_view t) {
  if (t.empty()) return false;
  const char c = t[0];
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

}  // namespace hexframe

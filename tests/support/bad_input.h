// Helpers for tests that feed a reader (or writer) bad input and check its
// refusal: the one-line message of the hexframe::Error it throws, and edits
// that damage a valid text.
//
// error_message(call): runs call(); returns the what() of the hexframe::Error
//   it throws, "" when it returns (any other exception fails the test).
// replace_first(text, from, to): text with its first `from` replaced by `to`;
//   a `from` that is not in `text` fails the test (an edit that misses would
//   test the valid text).
// replace_all(text, from, to): every `from` replaced (left to right, not
//   re-scanning what was put in); none found fails the test likewise.
// expect_message(message, place, cause): the refusal names `place` (e.g.
//   "bad.vtu:line 3:") and contains `cause`; an empty message (no refusal)
//   fails both.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "hexframe/util/error.h"

namespace hexframe::test {

template <class Call>
std::string error_message(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline std::string replace_first(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "not in the text: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

inline std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  EXPECT_NE(text.find(from), std::string::npos) << "not in the text: " << from;
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

inline void expect_message(const std::string& message, const std::string& place, const std::string& cause) {
  EXPECT_NE(message.find(place), std::string::npos) << "wanted " << place << ", got: " << message;
  EXPECT_NE(message.find(cause), std::string::npos) << "wanted " << cause << ", got: " << message;
}

}  // namespace hexframe::test

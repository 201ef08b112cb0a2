#include "hexframe_gmsh/option_keys.h"

#include <cctype>
#include <cstdlib>

#include "hexframe/optimize/option_registry.h"
#include "hexframe/util/error.h"

namespace hexframe::gmsh {

namespace {

// A cursor over the text of a flat JSON object; errors name the byte offset
// the cursor is at.
class FlatJson {
 public:
  explicit FlatJson(const std::string& text) : t(text) {}

  Error fail(const std::string& cause) const { return Error("options:byte " + std::to_string(i) + ": " + cause); }
  bool at_end() const { return i >= t.size(); }
  void skip() {
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
  }
  // Steps over `c` when it is next.
  bool accept(char c) {
    if (i >= t.size() || t[i] != c) return false;
    ++i;
    return true;
  }
  void expect(char c, const char* cause) {
    if (!accept(c)) throw fail(cause);
  }

  // A string with its escapes resolved (\u only for ASCII).
  std::string string() {
    expect('"', "expected a string");
    std::string out;
    while (i < t.size() && t[i] != '"') {
      char c = t[i++];
      if (c == '\\') c = escape();
      out += c;
    }
    if (i >= t.size()) throw fail("unterminated string");
    ++i;
    return out;
  }

  // A value as text: a string, or a bare token (number, true -> "1",
  // false -> "0", null); objects and arrays are refused.
  std::string value() {
    if (i < t.size() && t[i] == '"') return string();
    const std::size_t start = i;
    while (i < t.size() && t[i] != ',' && t[i] != '}' && !std::isspace(static_cast<unsigned char>(t[i]))) {
      if (t[i] == '{' || t[i] == '[') throw fail("nested values are not options");
      ++i;
    }
    std::string value = t.substr(start, i - start);
    if (value.empty()) throw fail("expected a value");
    if (value == "true") value = "1";
    else if (value == "false") value = "0";
    return value;
  }

 private:
  // The character an escape after a backslash stands for.
  char escape() {
    if (i >= t.size()) throw fail("unterminated escape");
    const char e = t[i++];
    switch (e) {
      case 'n': return '\n';
      case 't': return '\t';
      case 'r': return '\r';
      case 'b': return '\b';
      case 'f': return '\f';
      case 'u': {
        if (i + 4 > t.size()) throw fail("bad \\u escape");
        const long code = std::strtol(t.substr(i, 4).c_str(), nullptr, 16);
        i += 4;
        if (code > 0x7f) throw fail("non-ASCII \\u escape");
        return static_cast<char>(code);
      }
      default: return e;
    }
  }

  const std::string& t;
  std::size_t i = 0;
};

}  // namespace

void set_json_options(Options& options, const std::string& text, bool* unknown_name) {
  if (unknown_name) *unknown_name = false;
  for (const auto& [key, value] : parse_flat_json(text)) {
    if (unknown_name) *unknown_name = find_option(key) == nullptr;
    set_option(options, key, value, OptionSpelling::Keyword);
  }
  if (unknown_name) *unknown_name = false;
}

std::vector<std::pair<std::string, std::string>> parse_flat_json(const std::string& t) {
  FlatJson json(t);
  std::vector<std::pair<std::string, std::string>> out;
  json.skip();
  if (json.at_end()) return out;  // empty text: no options
  json.expect('{', "expected '{'");
  json.skip();
  if (!json.accept('}')) {
    for (;;) {
      json.skip();
      std::string key = json.string();
      json.skip();
      json.expect(':', "expected ':'");
      json.skip();
      std::string value = json.value();
      if (value != "null") out.emplace_back(std::move(key), std::move(value));
      json.skip();
      if (json.accept(',')) continue;
      if (json.accept('}')) break;
      throw json.fail("expected ',' or '}'");
    }
  }
  json.skip();
  if (!json.at_end()) throw json.fail("trailing text after the object");
  return out;
}

}  // namespace hexframe::gmsh

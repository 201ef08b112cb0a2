#include "hexframe_gmsh/option_keys.h"

#include <cctype>
#include <cstdlib>

#include "hexframe/optimize/option_registry.h"
#include "hexframe/util/error.h"

namespace hexframe::gmsh {

void set_json_options(Options& options, const std::string& text, bool* unknown_name) {
  if (unknown_name) *unknown_name = false;
  for (const auto& [key, value] : parse_flat_json(text)) {
    if (unknown_name) *unknown_name = find_option(key) == nullptr;
    set_option(options, key, value, OptionSpelling::Keyword);
  }
  if (unknown_name) *unknown_name = false;
}

std::vector<std::pair<std::string, std::string>> parse_flat_json(const std::string& t) {
  std::size_t i = 0;
  auto fail = [&](const std::string& cause) {
    return Error("options:byte " + std::to_string(i) + ": " + cause);
  };
  auto skip = [&] {
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
  };
  auto string = [&] {
    if (i >= t.size() || t[i] != '"') throw fail("expected a string");
    ++i;
    std::string out;
    while (i < t.size() && t[i] != '"') {
      char c = t[i++];
      if (c == '\\') {
        if (i >= t.size()) throw fail("unterminated escape");
        const char e = t[i++];
        switch (e) {
          case 'n': c = '\n'; break;
          case 't': c = '\t'; break;
          case 'r': c = '\r'; break;
          case 'b': c = '\b'; break;
          case 'f': c = '\f'; break;
          case 'u': {
            if (i + 4 > t.size()) throw fail("bad \\u escape");
            const long code = std::strtol(t.substr(i, 4).c_str(), nullptr, 16);
            i += 4;
            if (code > 0x7f) throw fail("non-ASCII \\u escape");
            c = static_cast<char>(code);
            break;
          }
          default: c = e;
        }
      }
      out += c;
    }
    if (i >= t.size()) throw fail("unterminated string");
    ++i;
    return out;
  };
  std::vector<std::pair<std::string, std::string>> out;
  skip();
  if (i >= t.size()) return out;  // empty text: no options
  if (t[i] != '{') throw fail("expected '{'");
  ++i;
  skip();
  if (i < t.size() && t[i] == '}') {
    ++i;
  } else {
    for (;;) {
      skip();
      std::string key = string();
      skip();
      if (i >= t.size() || t[i] != ':') throw fail("expected ':'");
      ++i;
      skip();
      std::string value;
      if (i < t.size() && t[i] == '"') {
        value = string();
      } else {
        const std::size_t start = i;
        while (i < t.size() && t[i] != ',' && t[i] != '}' &&
               !std::isspace(static_cast<unsigned char>(t[i]))) {
          if (t[i] == '{' || t[i] == '[') throw fail("nested values are not options");
          ++i;
        }
        value = t.substr(start, i - start);
        if (value.empty()) throw fail("expected a value");
        if (value == "true") value = "1";
        else if (value == "false") value = "0";
      }
      if (value != "null") out.emplace_back(std::move(key), std::move(value));
      skip();
      if (i < t.size() && t[i] == ',') {
        ++i;
        continue;
      }
      if (i < t.size() && t[i] == '}') {
        ++i;
        break;
      }
      throw fail("expected ',' or '}'");
    }
  }
  skip();
  if (i != t.size()) throw fail("trailing text after the object");
  return out;
}

}  // namespace hexframe::gmsh

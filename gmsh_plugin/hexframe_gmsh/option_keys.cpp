#include "hexframe_gmsh/option_keys.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "hexframe/util/error.h"

namespace hexframe::gmsh {

namespace {

double to_double(const std::string& key, const std::string& value) {
  const char* s = value.c_str();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s, &end);
  if (value.empty() || end == s || *end != '\0' || errno == ERANGE || !std::isfinite(x))
    throw Error("option " + key + ": expected a number, got \"" + value + "\"");
  return x;
}

int to_int(const std::string& key, const std::string& value) {
  const double x = to_double(key, value);
  if (x != std::floor(x) || std::fabs(x) > 2e9)
    throw Error("option " + key + ": expected an integer, got \"" + value + "\"");
  return static_cast<int>(x);
}

}  // namespace

const std::vector<std::string>& option_keys() {
  static const std::vector<std::string> keys = {
      "method", "boundary", "feature_angle_deg", "w_orthogonality", "w_straightness", "w_align",
      "alpha", "beta", "w_regularization", "max_iter", "untangle_max_iter", "polish_max_iter",
      "max_boundary_deviation", "time_limit_s", "threads"};
  return keys;
}

void set_option(Options& o, const std::string& key, const std::string& value) {
  if (key == "method") {
    if (value != "auto" && value != "frame" && value != "untangle" && value != "polish")
      throw Error("option method: expected auto, frame, untangle or polish, got \"" + value + "\"");
    o.method = value;
  } else if (key == "boundary") {
    if (value == "features") o.boundary.mode = BoundaryMode::Features;
    else if (value == "corners") o.boundary.mode = BoundaryMode::Corners;
    else if (value == "fixed") o.boundary.mode = BoundaryMode::Fixed;
    else throw Error("option boundary: expected features, corners or fixed, got \"" + value + "\"");
  } else if (key == "feature_angle_deg") {
    o.boundary.feature_angle_deg = to_double(key, value);
  } else if (key == "w_orthogonality") {
    o.w_orthogonality = to_double(key, value);
  } else if (key == "w_straightness") {
    o.w_straightness = to_double(key, value);
  } else if (key == "w_align") {
    o.w_align = to_double(key, value);
  } else if (key == "alpha") {
    o.alpha = to_double(key, value);
  } else if (key == "beta") {
    o.beta = to_double(key, value);
  } else if (key == "w_regularization") {
    o.w_regularization = to_double(key, value);
  } else if (key == "max_iter") {
    o.max_iter = to_int(key, value);
  } else if (key == "untangle_max_iter") {
    o.untangle_max_iter = to_int(key, value);
  } else if (key == "polish_max_iter") {
    o.polish_max_iter = to_int(key, value);
  } else if (key == "max_boundary_deviation") {
    o.max_boundary_deviation = to_double(key, value);
  } else if (key == "time_limit_s") {
    o.time_limit_s = to_double(key, value);
  } else if (key == "threads") {
    o.threads = to_int(key, value);
  } else {
    std::string known;
    for (const auto& k : option_keys()) known += (known.empty() ? "" : ", ") + k;
    throw Error("unknown option \"" + key + "\" (known: " + known + ")");
  }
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

#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace hexframe::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& flags,
           const std::set<std::string>& valued, const std::map<char, std::string>& aliases,
           const std::function<std::string(const std::string&)>& unknown_message) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name, value;
      bool has_value = false;
      if (a.rfind("--", 0) == 0) {
        name = a.substr(2);
        const auto eq = name.find('=');
        if (eq != std::string::npos) {
          value = name.substr(eq + 1);
          name = name.substr(0, eq);
          has_value = true;
        }
      } else if (a.size() == 2 && aliases.count(a[1])) {
        name = aliases.at(a[1]);
      } else {
        throw UsageError("unknown option '" + a + "'");
      }
      if (flags.count(name)) {
        if (has_value) throw UsageError("option '--" + name + "' takes no value");
        values_[name] = "1";
      } else if (valued.count(name)) {
        if (!has_value) {
          if (i + 1 >= argv.size()) throw UsageError("option '--" + name + "' needs a value");
          value = argv[++i];
        }
        values_[name] = value;
      } else {
        if (unknown_message && a.rfind("--", 0) == 0) throw UsageError(unknown_message("--" + name));
        throw UsageError("unknown option '" + a + "'");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Args::get_double(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  const std::string s = get(name);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(x))
    throw UsageError("option '--" + name + "' expects a number, got '" + s + "'");
  return x;
}

int Args::get_int(const std::string& name, int fallback) const {
  if (!has(name)) return fallback;
  const std::string s = get(name);
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE || x < -2147483647L || x > 2147483647L)
    throw UsageError("option '--" + name + "' expects an integer, got '" + s + "'");
  return static_cast<int>(x);
}

}  // namespace hexframe::cli

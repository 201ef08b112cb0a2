// Args: a small command-line parser for the hexframe subcommands.
//
// Positional arguments and "--name value" / "--name=value" / "-o value"
// options, declared up front so that an unknown option or a missing value is
// a usage error (UsageError, exit 2) rather than a silent default.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexframe::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // `flags` take no value (e.g. "json"), `valued` take one; both without "--".
  // Short aliases map one letter to a long name ("o" -> "output").
  // `unknown_message`, if given, words the error for an unknown long option
  // (given the name as typed, e.g. "--alpah"), e.g. to suggest close names.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& flags,
       const std::set<std::string>& valued, const std::map<char, std::string>& aliases = {},
       const std::function<std::string(const std::string&)>& unknown_message = {});

  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  double get_double(const std::string& name, double fallback) const;
  int get_int(const std::string& name, int fallback) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
};

}  // namespace hexframe::cli

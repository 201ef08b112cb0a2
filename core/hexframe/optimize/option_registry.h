// The option registry: every user-facing field of Options (BoundaryOptions
// included) declared once, with its name, type, range, help and accessors.
// The CLI's parser and --help, hexframe-gmsh, the Gmsh C ABI's JSON keys, the
// Python keywords, the wasm API and the web form are all built from it, so a
// value is accepted or refused with the same message everywhere.
//
// Names. Each option has one canonical name in dash form ("time-limit",
// "feature-angle"). On a command line it is written "--time-limit"; as a
// Python or JavaScript keyword (and a JSON key) "-" becomes "_":
// "time_limit". Lookups treat "_" and "-" alike. The old spellings
// "time-limit-s" and "feature-angle-deg" (time_limit_s, feature_angle_deg
// as keywords) are deprecated aliases: accepted, same result, listed as
// deprecated in the help. Field names in Options keep their units
// (Options::time_limit_s); user-facing names do not.
//
// Values are given as text, whatever the front end: a command-line word, a
// JSON value (true/false as "1"/"0"), a JS number formatted with
// format_number. Types:
//   Number   a finite decimal number ("1e-3", "35"), within [lo, hi] with
//            either end possibly open or infinite;
//   Integer  a number whose value is a whole number ("10", "10.0", "1e2"),
//            within the range;
//   Bool     true, false, 1 or 0;
//   Choice   one of the listed words.
// Defaults are read from a default-constructed Options, never written twice.
//
// Messages (hexframe::Error, one line; user text longer than 80 characters
// is cut):
//   option --alpha: expected a number, got "big"
//   option --max-iter: expected an integer, got "2.5"
//   option --polish-release: expected true or false, got "maybe"
//   option --method: expected auto, frame, untangle or polish, got "fast"
//   option --alpha: -5 is out of range [0, inf)
//   unknown option "time_limt" (closest: time_limit, ...two more)
// The unknown-name message lists the three closest names (edit distance,
// ties in help order), in flag or keyword spelling as the front end asks.
// Cost: set_option is linear in the number of options (and, for an unknown
// name, in the total length of the names).
#pragma once

#include <string>
#include <vector>

#include "hexframe/optimize/options.h"

namespace hexframe {

enum class OptionType { Number, Integer, Bool, Choice };

struct OptionSpec {
  const char* name;   // canonical, dash form
  const char* group;  // heading in help texts and the web form
  OptionType type;
  const char* help;   // one sentence, no default or range (added by the help)
  // Number and Integer: the valid range; infinite ends are written "inf".
  double lo, hi;
  bool lo_open, hi_open;
  std::vector<const char*> choices;  // Choice: the words, in index order
  std::vector<const char*> aliases;  // deprecated spellings, dash form
  // Accessors into Options; exactly one family is set, by type.
  double& (*number)(Options&) = nullptr;
  int& (*integer)(Options&) = nullptr;
  bool& (*boolean)(Options&) = nullptr;
  int (*get_choice)(const Options&) = nullptr;  // index into choices
  void (*set_choice)(Options&, int) = nullptr;
  // Shown in the web form without opening "more options".
  bool basic = false;
};

// Every option, in the order of the help texts (grouped by `group`).
const std::vector<OptionSpec>& option_registry();

// The option named `name` (canonical, alias, "-" or "_" spelling, with or
// without a leading "--"), or null.
const OptionSpec* find_option(const std::string& name);

// How an unknown-name message spells the names it suggests.
enum class OptionSpelling { Flag, Keyword };

// Parses `text` as the value of option `name` and stores it in `options`.
// Throws hexframe::Error (messages above) on an unknown name, a value that
// does not parse or one out of range; `options` is unchanged then.
// `extra_names` are the front end's own options (e.g. "output"), suggested
// in the unknown-name message too.
void set_option(Options& options, const std::string& name, const std::string& text,
                OptionSpelling spelling = OptionSpelling::Flag,
                const std::vector<std::string>& extra_names = {});

// The unknown-name message alone (for a front end's own parser).
std::string unknown_option_message(const std::string& name, OptionSpelling spelling,
                                   const std::vector<std::string>& extra_names = {});

// The value of `spec` in `options` as text that set_option reads back to the
// same value ("100", "0.005", "true", "features").
std::string get_option(const Options& options, const OptionSpec& spec);
// get_option of a default-constructed Options.
std::string option_default(const OptionSpec& spec);
// "[0, inf)", "(0, 180)", "true|false", "auto|frame|untangle|polish".
std::string option_range(const OptionSpec& spec);
// "time_limit" for "time-limit".
std::string option_keyword(const OptionSpec& spec);

// Throws the out-of-range message (as set_option would) for the first field
// of `options` outside its range; a C++ caller filling Options directly gets
// the same check as every front end. api.h's optimize calls it.
void validate_options(const Options& options);

// The shortest decimal text that reads back to x exactly ("0.1", "1e-05").
std::string format_number(double x);

// The options block of a --help text: per group a heading, then per option
// "  --name ARG" and its help, wrapped at 80 columns, with "default: D;
// range: R" and any deprecated alias ("also accepted: --old (deprecated)").
std::string options_help();

// The registry as a JSON array, one object per option: name, keyword, group,
// type ("number", "integer", "bool", "choice"), default (a JSON number, bool
// or string), min, max (null when infinite), min_open, max_open, choices
// (choice only), aliases, help, basic.
std::string options_json();

}  // namespace hexframe

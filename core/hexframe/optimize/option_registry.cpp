#include "hexframe/optimize/option_registry.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "hexframe/util/error.h"

namespace hexframe {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Field accessors as captureless lambdas (they convert to the OptionSpec
// function pointers).
#define HF_NUMBER(field) [](Options& o) -> double& { return o.field; }
#define HF_INTEGER(field) [](Options& o) -> int& { return o.field; }
#define HF_BOOL(field) [](Options& o) -> bool& { return o.field; }

OptionSpec number(const char* name, const char* group, double lo, bool lo_open, double hi,
                  bool hi_open, double& (*field)(Options&), const char* help) {
  OptionSpec s{name, group, OptionType::Number, help, lo, hi, lo_open, hi_open, {}, {}};
  s.number = field;
  return s;
}

OptionSpec integer(const char* name, const char* group, int lo, int& (*field)(Options&),
                   const char* help) {
  OptionSpec s{name, group, OptionType::Integer, help, double(lo), double(INT_MAX), false, false,
               {}, {}};
  s.integer = field;
  return s;
}

OptionSpec boolean(const char* name, const char* group, bool& (*field)(Options&), const char* help) {
  OptionSpec s{name, group, OptionType::Bool, help, 0, 0, false, false, {}, {}};
  s.boolean = field;
  return s;
}

OptionSpec basic(OptionSpec s) {
  s.basic = true;
  return s;
}

OptionSpec with_alias(OptionSpec s, const char* alias) {
  s.aliases.push_back(alias);
  return s;
}

const char* const kMethods[] = {"auto", "frame", "untangle", "polish"};

// The declarations, one function per help group, in help order.
void add_pipeline_and_boundary(std::vector<OptionSpec>& r) {
  OptionSpec method{"method", "pipeline", OptionType::Choice,
                    "auto: frame, then untangle only if hexes are still inverted, then polish "
                    "(frame is skipped on a valid input whose interior vertices are mostly "
                    "irregular, e.g. Gmsh tet-subdivision meshes, where it does not help); or one "
                    "stage alone",
                    0, 0, false, false, {"auto", "frame", "untangle", "polish"}, {}};
  method.get_choice = [](const Options& o) {
    for (int i = 0; i < 4; ++i)
      if (o.method == kMethods[i]) return i;
    return -1;
  };
  method.set_choice = [](Options& o, int i) { o.method = kMethods[i]; };
  r.push_back(basic(method));

  OptionSpec boundary{"boundary", "boundary", OptionType::Choice,
                      "features: surface vertices slide on the surface, feature vertices along "
                      "features, corners stay (where the worst hexes stay below the polish "
                      "threshold their corners and features may slide too, and their boundary "
                      "leave the surface within --max-boundary-deviation); corners: every "
                      "boundary vertex stays, as in the paper; fixed: the boundary never moves",
                      0, 0, false, false, {"features", "corners", "fixed"}, {}};
  boundary.get_choice = [](const Options& o) { return static_cast<int>(o.boundary.mode); };
  boundary.set_choice = [](Options& o, int i) { o.boundary.mode = static_cast<BoundaryMode>(i); };
  r.push_back(basic(boundary));
  r.push_back(basic(with_alias(
      number("feature-angle", "boundary", 0, true, 180, true, HF_NUMBER(boundary.feature_angle_deg),
             "dihedral angle, in degrees, above which a boundary edge is a feature"),
      "feature-angle-deg")));
}

void add_frame(std::vector<OptionSpec>& r) {
  const char* f = "frame stage";
  r.push_back(basic(integer("max-iter", f, 0, HF_INTEGER(max_iter),
                            "frame-stage iterations (targets, solve, rebuild)")));
  r.push_back(number("w-orthogonality", f, 0, false, kInf, true, HF_NUMBER(w_orthogonality),
                     "weight of the frame orthogonality term"));
  r.push_back(number("w-straightness", f, 0, false, kInf, true, HF_NUMBER(w_straightness),
                     "weight of the frame straightness term"));
  r.push_back(number("w-align", f, 0, false, kInf, true, HF_NUMBER(w_align),
                     "weight of the boundary frame lines' alignment with the normal"));
  r.push_back(basic(number("alpha", f, 0, false, kInf, true, HF_NUMBER(alpha),
                           "conformity weight of feature and corner vertices")));
  r.push_back(basic(number("beta", f, 0, false, kInf, true, HF_NUMBER(beta),
                           "conformity weight of surface vertices")));
  r.push_back(number("w-regularization", f, 0, false, kInf, true, HF_NUMBER(w_regularization),
                     "pull toward the current hex centers (keeps the system well posed)"));
  r.push_back(integer("frame-length-smoothing", f, 0, HF_INTEGER(frame_length_smoothing),
                      "passes smoothing the target hex extents along frame lines"));
  r.push_back(number("frame-length-floor", f, 0, false, kInf, true, HF_NUMBER(frame_length_floor),
                     "target lengths are at least this times the local mean edge length"));
  r.push_back(number("frame-solver-tolerance", f, 0, true, 1, false,
                     HF_NUMBER(frame_solver_tolerance),
                     "relative residual at which each frame solve's CG stops"));
  r.push_back(number("frame-rebuild-weight", f, 0, false, kInf, true,
                     HF_NUMBER(frame_rebuild_weight),
                     "weight of 'vertex = mean of its hexes' centers' against fitting the "
                     "solved centers, when rebuilding vertices"));
  r.push_back(number("frame-surface-smoothing", f, 0, false, kInf, true,
                     HF_NUMBER(frame_surface_smoothing),
                     "stiffness of boundary-vertex moves along boundary edges"));
  r.push_back(boolean("frame-step-control", f, HF_BOOL(frame_step_control),
                      "a rebuild may not invert a valid hex or break --min-edge-ratio: its "
                      "vertices' moves are halved, then undone"));
  r.push_back(number("frame-handoff-fraction", f, 0, false, 1, false,
                     HF_NUMBER(frame_handoff_fraction),
                     "the frame stage stops once at most this fraction of hexes is inverted, "
                     "for the untangler to finish (0: until none is)"));
}

void add_untangle(std::vector<OptionSpec>& r) {
  const char* u = "untangle stage";
  r.push_back(integer("untangle-max-iter", u, 0, HF_INTEGER(untangle_max_iter),
                      "untangle outer iterations"));
  r.push_back(integer("untangle-sweeps", u, 1, HF_INTEGER(untangle_sweeps),
                      "vertex Newton sweeps per outer iteration, at most"));
  r.push_back(number("untangle-lambda", u, 0, false, kInf, true, HF_NUMBER(untangle_lambda),
                     "weight of the untangler's volume term"));
  r.push_back(integer("untangle-rings", u, 0, HF_INTEGER(untangle_rings),
                      "layers of hexes around an inverted one that are worked on"));
  r.push_back(boolean("untangle-rescue", u, HF_BOOL(untangle_rescue),
                      "when inversions remain, release the boundary near them step by step "
                      "(boundary features only)"));
  r.push_back(boolean("untangle-rescue-slide", u, HF_BOOL(untangle_rescue_slide),
                      "corners and features may slide (features along their curves; in the "
                      "rescue, corners on the surface and features off their curves); off, "
                      "they stay until the rescue's last level moves them, within the "
                      "deviation bound of where they are"));
  r.push_back(boolean("untangle-rescue-only", u, HF_BOOL(untangle_rescue_only),
                      "skip the pinned and sliding passes and start with the rescue, for an "
                      "input that already went through them"));
}

void add_polish(std::vector<OptionSpec>& r) {
  const char* p = "polish stage";
  r.push_back(integer("polish-max-iter", p, 0, HF_INTEGER(polish_max_iter),
                      "polish rounds (work-queue passes)"));
  r.push_back(number("polish-sj-threshold", p, -1, false, 1, false, HF_NUMBER(polish_sj_threshold),
                     "hexes below this scaled Jacobian are worked on"));
  r.push_back(number("polish-worst-fraction", p, 0, false, 1, false,
                     HF_NUMBER(polish_worst_fraction),
                     "accepted for older scripts; not used (polish works on the hexes "
                     "near the minimum and below polish-sj-threshold)"));
  r.push_back(number("polish-softmin-beta", p, 0, true, kInf, true, HF_NUMBER(polish_softmin_beta),
                     "sharpness of the soft minimum of a hex's corner SJs"));
  r.push_back(number("polish-step", p, 0, true, kInf, true, HF_NUMBER(polish_step),
                     "first trial step, times the local edge length"));
  r.push_back(number("polish-tol", p, 0, false, kInf, true, HF_NUMBER(polish_tol),
                     "stop when a round gains less than this (SJ units)"));
  r.push_back(boolean("polish-release", p, HF_BOOL(polish_release),
                      "when polish stalls, corners and features of the worst hexes may slide "
                      "(boundary features only)"));
  r.push_back(integer("polish-mean-sweeps", p, 0, HF_INTEGER(polish_mean_sweeps),
                      "at most this many sweeps raising the mean SJ once the minimum is "
                      "secured; they stop when a sweep gains less than polish-tol (0: off, "
                      "1: fastest)"));
}

void add_guards(std::vector<OptionSpec>& r) {
  const char* g = "guards";
  r.push_back(number("min-edge-ratio", g, 0, false, 1, true, HF_NUMBER(min_edge_ratio),
                     "no polish move or frame rebuild takes a hex's edge ratio "
                     "(shortest/longest edge) below this; a hex already below it may not "
                     "fall further; 0: no bound"));
  r.push_back(basic(number("max-boundary-deviation", g, -kInf, true, kInf, true,
                           HF_NUMBER(max_boundary_deviation),
                           "largest boundary move off the input surface, as a fraction of the "
                           "bounding-box diagonal (negative: no bound)")));
  r.push_back(basic(with_alias(number("time-limit", g, 0, false, kInf, true, HF_NUMBER(time_limit_s),
                                      "stop after this many seconds (0: no limit)"),
                               "time-limit-s")));
  r.push_back(integer("threads", g, 0, HF_INTEGER(threads),
                      "worker threads (0: all cores); results do not depend on it"));
}

std::vector<OptionSpec> build_registry() {
  std::vector<OptionSpec> r;
  add_pipeline_and_boundary(r);
  add_frame(r);
  add_untangle(r);
  add_polish(r);
  add_guards(r);
  return r;
}

#undef HF_NUMBER
#undef HF_INTEGER
#undef HF_BOOL

// "--time_limit" -> "time-limit".
std::string normalized(const std::string& name) {
  std::string s = name.rfind("--", 0) == 0 ? name.substr(2) : name;
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

// User text echoed in a message, cut to about 80 characters.
std::string echo(const std::string& text) {
  if (text.size() <= 80) return "\"" + text + "\"";
  return "\"" + text.substr(0, 77) + "...\"";
}

std::string spelled(const std::string& name, OptionSpelling spelling) {
  if (spelling == OptionSpelling::Flag) return "--" + name;
  std::string k = name;
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

Error value_error(const OptionSpec& s, const std::string& cause) {
  return Error("option --" + std::string(s.name) + ": " + cause);
}

std::string endpoint(double x) {
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  return format_number(x);
}

// "expected auto, frame, untangle or polish, got "fast"".
Error choice_error(const OptionSpec& s, const std::string& text) {
  std::string list;
  for (std::size_t i = 0; i < s.choices.size(); ++i)
    list += std::string(i == 0 ? "" : i + 1 == s.choices.size() ? " or " : ", ") + s.choices[i];
  return value_error(s, "expected " + list + ", got " + echo(text));
}

bool in_range(const OptionSpec& s, double x) {
  const bool above = s.lo_open ? x > s.lo : x >= s.lo;
  const bool below = s.hi_open ? x < s.hi : x <= s.hi;
  return above && below;
}

// A finite double from the whole of `text`, or false.
bool parse_double(const std::string& text, double* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(x)) return false;
  *out = x;
  return true;
}

std::string json_escaped(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

const char* type_name(OptionType t) {
  switch (t) {
    case OptionType::Number: return "number";
    case OptionType::Integer: return "integer";
    case OptionType::Bool: return "bool";
    case OptionType::Choice: return "choice";
  }
  return "";
}

// Appends `text` wrapped to 80 columns, every line indented by `indent`,
// the first continuing after `column` characters already written.
void wrap(std::string& out, const std::string& text, std::size_t column, std::size_t indent) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t room = 80 - std::min<std::size_t>(column, 60);
    std::size_t end = pos + room;
    if (end >= text.size()) {
      end = text.size();
    } else {
      const std::size_t space = text.rfind(' ', end);
      if (space != std::string::npos && space > pos) end = space;
    }
    out += text.substr(pos, end - pos) + "\n";
    pos = end;
    while (pos < text.size() && text[pos] == ' ') ++pos;
    if (pos < text.size()) out += std::string(indent, ' ');
    column = indent;
  }
}

}  // namespace

const std::vector<OptionSpec>& option_registry() {
  static const std::vector<OptionSpec> registry = build_registry();
  return registry;
}

const OptionSpec* find_option(const std::string& name) {
  const std::string key = normalized(name);
  for (const OptionSpec& s : option_registry()) {
    if (key == s.name) return &s;
    for (const char* a : s.aliases)
      if (key == a) return &s;
  }
  return nullptr;
}

std::string unknown_option_message(const std::string& name, OptionSpelling spelling,
                                   const std::vector<std::string>& extra_names) {
  const std::string key = normalized(name);
  std::vector<std::pair<std::size_t, std::string>> ranked;
  for (const OptionSpec& s : option_registry()) ranked.emplace_back(edit_distance(key, s.name), s.name);
  for (const std::string& e : extra_names) ranked.emplace_back(edit_distance(key, normalized(e)), normalized(e));
  // Stable: equally close names keep the registry's (help) order.
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string closest;
  for (std::size_t i = 0; i < ranked.size() && i < 3; ++i)
    closest += (i ? ", " : "") + spelled(ranked[i].second, spelling);
  return "unknown option " + echo(name) + " (closest: " + closest + ")";
}

void set_option(Options& options, const std::string& name, const std::string& text,
                OptionSpelling spelling, const std::vector<std::string>& extra_names) {
  const OptionSpec* found = find_option(name);
  if (!found) throw Error(unknown_option_message(name, spelling, extra_names));
  const OptionSpec& s = *found;
  switch (s.type) {
    case OptionType::Number:
    case OptionType::Integer: {
      double x = 0;
      const bool integral = s.type == OptionType::Integer;
      // An integer must also fit an int: 1e10 is "not an integer" here, not
      // out of a range whose upper end the help shows as inf.
      if (!parse_double(text, &x) ||
          (integral && (x != std::floor(x) || std::fabs(x) > static_cast<double>(INT_MAX))))
        throw value_error(s, std::string("expected ") + (integral ? "an integer" : "a number") +
                                 ", got " + echo(text));
      if (!in_range(s, x))
        throw value_error(s, (text.size() <= 80 ? text : echo(text)) + " is out of range " +
                                 option_range(s));
      if (integral) s.integer(options) = static_cast<int>(x);
      else s.number(options) = x;
      return;
    }
    case OptionType::Bool:
      if (text == "true" || text == "1") s.boolean(options) = true;
      else if (text == "false" || text == "0") s.boolean(options) = false;
      else throw value_error(s, "expected true or false, got " + echo(text));
      return;
    case OptionType::Choice:
      for (std::size_t i = 0; i < s.choices.size(); ++i)
        if (text == s.choices[i]) {
          s.set_choice(options, static_cast<int>(i));
          return;
        }
      throw choice_error(s, text);
  }
}

std::string get_option(const Options& options, const OptionSpec& s) {
  Options copy = options;  // the accessors hand out references into a mutable Options
  switch (s.type) {
    case OptionType::Number: return format_number(s.number(copy));
    case OptionType::Integer: return std::to_string(s.integer(copy));
    case OptionType::Bool: return s.boolean(copy) ? "true" : "false";
    case OptionType::Choice: {
      const int i = s.get_choice(options);
      return i >= 0 && i < static_cast<int>(s.choices.size()) ? s.choices[i] : "";
    }
  }
  return "";
}

std::string option_default(const OptionSpec& s) { return get_option(Options{}, s); }

std::string option_range(const OptionSpec& s) {
  switch (s.type) {
    case OptionType::Number:
    case OptionType::Integer:
      return std::string(s.lo_open ? "(" : "[") + endpoint(s.lo) + ", " +
             (s.type == OptionType::Integer && s.hi == INT_MAX ? "inf" : endpoint(s.hi)) +
             (s.hi_open || (s.type == OptionType::Integer && s.hi == INT_MAX) ? ")" : "]");
    case OptionType::Bool: return "true|false";
    case OptionType::Choice: {
      std::string out;
      for (std::size_t i = 0; i < s.choices.size(); ++i) out += (i ? "|" : "") + std::string(s.choices[i]);
      return out;
    }
  }
  return "";
}

std::string option_keyword(const OptionSpec& s) { return spelled(s.name, OptionSpelling::Keyword); }

void validate_options(const Options& options) {
  Options copy = options;
  for (const OptionSpec& s : option_registry()) {
    if (s.type == OptionType::Number || s.type == OptionType::Integer) {
      const double x = s.type == OptionType::Number ? s.number(copy) : s.integer(copy);
      if (!std::isfinite(x))
        throw value_error(s, "expected a number, got " + echo(format_number(x)));
      if (!in_range(s, x))
        throw value_error(s, format_number(x) + " is out of range " + option_range(s));
    } else if (s.type == OptionType::Choice) {
      const int i = s.get_choice(options);
      if (i < 0 || i >= static_cast<int>(s.choices.size()))
        throw choice_error(s, std::string(s.name) == "method" ? options.method : std::to_string(i));
    }
  }
}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  char buf[40];
  if (x == std::floor(x) && std::fabs(x) < 1e15) {  // "100", not "1e+02"
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

std::string options_help() {
  std::string out;
  std::string group;
  for (const OptionSpec& s : option_registry()) {
    if (group != s.group) {
      group = s.group;
      out += std::string(out.empty() ? "" : "\n") + group + ":\n";
    }
    std::string arg = s.type == OptionType::Number ? "X" : s.type == OptionType::Integer ? "N"
                                                                                      : option_range(s);
    std::string head = "  --" + std::string(s.name) + " " + arg;
    if (head.size() + 2 > 29) {
      out += head + "\n" + std::string(29, ' ');
    } else {
      out += head + std::string(29 - head.size(), ' ');
    }
    wrap(out, s.help, 29, 29);
    std::string tail = "default: " + option_default(s);
    if (s.type == OptionType::Number || s.type == OptionType::Integer) tail += "; range: " + option_range(s);
    out += std::string(29, ' ');
    wrap(out, tail, 29, 29);
    for (const char* a : s.aliases)
      out += std::string(29, ' ') + "also accepted: --" + std::string(a) + " (deprecated)\n";
  }
  return out;
}

std::string options_json() {
  std::string out = "[";
  for (const OptionSpec& s : option_registry()) {
    if (out.size() > 1) out += ",";
    const std::string d = option_default(s);
    const bool numeric = s.type == OptionType::Number || s.type == OptionType::Integer;
    out += "{\"name\":" + json_escaped(s.name) + ",\"keyword\":" + json_escaped(option_keyword(s)) +
           ",\"group\":" + json_escaped(s.group) + ",\"type\":\"" + type_name(s.type) + "\"" +
           ",\"default\":" + (s.type == OptionType::Choice ? json_escaped(d) : d);
    if (numeric) {
      const double hi = s.type == OptionType::Integer && s.hi == INT_MAX ? kInf : s.hi;
      out += ",\"min\":" + (std::isinf(s.lo) ? std::string("null") : format_number(s.lo)) +
             ",\"max\":" + (std::isinf(hi) ? std::string("null") : format_number(hi)) +
             ",\"min_open\":" + (s.lo_open ? "true" : "false") +
             ",\"max_open\":" + (s.hi_open ? "true" : "false");
    }
    if (s.type == OptionType::Choice) {
      out += ",\"choices\":[";
      for (std::size_t i = 0; i < s.choices.size(); ++i) out += (i ? "," : "") + json_escaped(s.choices[i]);
      out += "]";
    }
    out += ",\"aliases\":[";
    for (std::size_t i = 0; i < s.aliases.size(); ++i) out += (i ? "," : "") + json_escaped(s.aliases[i]);
    out += "],\"help\":" + json_escaped(s.help) + ",\"basic\":" + (s.basic ? "true" : "false") + "}";
  }
  return out + "]";
}

}  // namespace hexframe

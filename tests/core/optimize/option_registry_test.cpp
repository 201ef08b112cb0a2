// The option registry: every Options field has exactly one entry, defaults
// are Options{}'s, values round-trip, ranges refuse what they exclude, and
// the messages are the ones every front end shows.
#include "hexframe/optimize/option_registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <type_traits>
#include <utility>

#include "hexframe/api.h"
#include "hexframe/util/error.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// The number of direct members of an aggregate T: the largest N for which
// T{any, ..., any} (N times) is well formed. `Any` converts to every member
// type, so no brace elision into nested aggregates happens.
struct Any {
  template <class U>
  operator U&() const;
};
template <class T, class Seq, class = void>
struct Braces : std::false_type {};
template <class T, std::size_t... I>
struct Braces<T, std::index_sequence<I...>, std::void_t<decltype(T{(void(I), Any{})...})>>
    : std::true_type {};
template <class T, std::size_t N = 0>
constexpr std::size_t member_count() {
  if constexpr (N > 80) return N;  // safety stop; no options struct is this large
  else if constexpr (Braces<T, std::make_index_sequence<N + 1>>::value) return member_count<T, N + 1>();
  else return N;
}

std::string message_of(const std::string& name, const std::string& text) {
  Options o;
  try {
    set_option(o, name, text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A valid value of `s` other than its default, as text.
std::string other_value(const OptionSpec& s) {
  const std::string d = option_default(s);
  if (s.type == OptionType::Bool) return d == "true" ? "false" : "true";
  if (s.type == OptionType::Choice) return d == s.choices[0] ? s.choices[1] : s.choices[0];
  for (const char* c : {"0.5", "1", "2", "3", "7", "0.25", "-1"}) {
    if (c == d) continue;
    Options o;
    try {
      set_option(o, s.name, c);
      return c;
    } catch (const Error&) {
    }
  }
  ADD_FAILURE() << s.name << ": no other valid value found";
  return d;
}

TEST(OptionRegistry, EveryOptionsFieldHasOneEntry) {
  // Options holds a BoundaryOptions member whose fields are entries of
  // their own. A field added to either struct without an entry fails here.
  const std::size_t fields = member_count<Options>() - 1 + member_count<BoundaryOptions>();
  EXPECT_EQ(member_count<BoundaryOptions>(), 2u);
  EXPECT_EQ(option_registry().size(), fields);
  std::set<std::string> names;
  for (const OptionSpec& s : option_registry()) EXPECT_TRUE(names.insert(s.name).second) << s.name;
}

TEST(OptionRegistry, EachEntryReachesItsOwnField) {
  // Setting one option changes that option and no other: no two entries
  // share a field, so with the count above every field is reachable.
  for (const OptionSpec& s : option_registry()) {
    Options o;
    const std::string v = other_value(s);
    set_option(o, s.name, v);
    EXPECT_EQ(get_option(o, s), v) << s.name;
    for (const OptionSpec& t : option_registry())
      if (&t != &s) EXPECT_EQ(get_option(o, t), option_default(t)) << s.name << " changed " << t.name;
  }
}

TEST(OptionRegistry, DefaultsAreOptionsDefaultsAndRoundTrip) {
  const Options d{};
  EXPECT_EQ(option_default(*find_option("alpha")), "100");
  EXPECT_EQ(option_default(*find_option("feature-angle")), "35");
  EXPECT_EQ(option_default(*find_option("time-limit")), "0");
  EXPECT_EQ(option_default(*find_option("max-boundary-deviation")), "0.005");
  EXPECT_EQ(option_default(*find_option("min-edge-ratio")), "0.1");
  EXPECT_EQ(option_default(*find_option("w-regularization")), "0.001");
  EXPECT_EQ(option_default(*find_option("method")), d.method);
  EXPECT_EQ(option_default(*find_option("boundary")), "features");
  // Writing every default back through set_option changes nothing, bit for bit.
  Options o;
  o.alpha = 1;  // and overwrites a changed value
  for (const OptionSpec& s : option_registry()) set_option(o, s.name, option_default(s));
  EXPECT_EQ(o.alpha, d.alpha);
  EXPECT_EQ(o.frame_solver_tolerance, d.frame_solver_tolerance);
  EXPECT_EQ(o.w_regularization, d.w_regularization);
  for (const OptionSpec& s : option_registry()) EXPECT_EQ(get_option(o, s), get_option(d, s)) << s.name;
  EXPECT_NO_THROW(validate_options(d));
}

TEST(OptionRegistry, RangesRefuseWhatTheyExclude) {
  for (const OptionSpec& s : option_registry()) {
    if (s.type != OptionType::Number && s.type != OptionType::Integer) continue;
    if (std::isfinite(s.lo)) {
      const std::string lo = format_number(s.lo);
      const std::string below = format_number(s.lo - 1);
      EXPECT_NE(message_of(s.name, below).find("is out of range"), std::string::npos) << s.name;
      EXPECT_EQ(message_of(s.name, lo).empty(), !s.lo_open) << s.name;
    }
    if (std::isfinite(s.hi) && s.type == OptionType::Number) {
      const std::string hi = format_number(s.hi);
      EXPECT_NE(message_of(s.name, format_number(s.hi + 1)).find("is out of range"), std::string::npos)
          << s.name;
      EXPECT_EQ(message_of(s.name, hi).empty(), !s.hi_open) << s.name;
    }
  }
}

TEST(OptionRegistry, MessagesFrontEndsShare) {
  EXPECT_EQ(message_of("alpha", "-5"), "option --alpha: -5 is out of range [0, inf)");
  EXPECT_EQ(message_of("feature-angle", "180"), "option --feature-angle: 180 is out of range (0, 180)");
  EXPECT_EQ(message_of("time-limit", "-1"), "option --time-limit: -1 is out of range [0, inf)");
  EXPECT_EQ(message_of("alpha", "big"), "option --alpha: expected a number, got \"big\"");
  EXPECT_EQ(message_of("alpha", "inf"), "option --alpha: expected a number, got \"inf\"");
  EXPECT_EQ(message_of("alpha", ""), "option --alpha: expected a number, got \"\"");
  EXPECT_EQ(message_of("max-iter", "2.5"), "option --max-iter: expected an integer, got \"2.5\"");
  EXPECT_EQ(message_of("max-iter", "1e10"), "option --max-iter: expected an integer, got \"1e10\"");
  EXPECT_EQ(message_of("polish-release", "maybe"),
            "option --polish-release: expected true or false, got \"maybe\"");
  EXPECT_EQ(message_of("method", "fast"),
            "option --method: expected auto, frame, untangle or polish, got \"fast\"");
  EXPECT_EQ(message_of("min-edge-ratio", "1"), "option --min-edge-ratio: 1 is out of range [0, 1)");
  // Echoed text is cut.
  EXPECT_LT(message_of("alpha", std::string(100000, 'x')).size(), 140u);
}

TEST(OptionRegistry, UnknownNameListsTheClosest) {
  const std::string m = message_of("alpah", "1");
  EXPECT_EQ(m.rfind("unknown option \"alpah\" (closest: --alpha", 0), 0u) << m;
  EXPECT_NE(message_of("time-limt", "1").find("--time-limit"), std::string::npos);
  Options o;
  try {
    set_option(o, "time_limt", "1", OptionSpelling::Keyword);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("closest: time_limit"), std::string::npos) << e.what();
  }
  // A front end's own names are suggested too.
  EXPECT_NE(unknown_option_message("outptu", OptionSpelling::Flag, {"output"}).find("--output"),
            std::string::npos);
}

TEST(OptionRegistry, SpellingsAndDeprecatedAliases) {
  Options o;
  set_option(o, "time_limit", "2");
  EXPECT_EQ(o.time_limit_s, 2);
  set_option(o, "--time-limit-s", "3");
  EXPECT_EQ(o.time_limit_s, 3);
  set_option(o, "feature_angle_deg", "40");
  EXPECT_EQ(o.boundary.feature_angle_deg, 40);
  set_option(o, "boundary", "corners");
  EXPECT_EQ(o.boundary.mode, BoundaryMode::Corners);
  set_option(o, "max-iter", "1e1");
  EXPECT_EQ(o.max_iter, 10);
  set_option(o, "polish-release", "0");
  EXPECT_FALSE(o.polish_release);
  // A refused value leaves the options unchanged.
  EXPECT_THROW(set_option(o, "alpha", "-1"), Error);
  EXPECT_EQ(o.alpha, 100);
}

TEST(OptionRegistry, ValidateRefusesFieldsSetDirectly) {
  Options o;
  o.alpha = -5;
  try {
    validate_options(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "option --alpha: -5 is out of range [0, inf)");
  }
  o = Options{};
  o.boundary.feature_angle_deg = 180;
  EXPECT_THROW(validate_options(o), Error);
  o = Options{};
  o.method = "fast";
  EXPECT_THROW(validate_options(o), Error);
  o = Options{};
  o.time_limit_s = std::nan("");
  EXPECT_THROW(validate_options(o), Error);
  // api.h's optimize refuses them before touching the mesh.
  HexMesh mesh = test::make_grid(2, 2, 2);
  const auto before = mesh.points;
  o = Options{};
  o.time_limit_s = -1;
  EXPECT_THROW(optimize(mesh, o), Error);
  EXPECT_EQ(mesh.points, before);
}

TEST(OptionRegistry, HelpAndJsonListEveryOption) {
  const std::string help = options_help();
  const std::string json = options_json();
  for (const OptionSpec& s : option_registry()) {
    EXPECT_NE(help.find("--" + std::string(s.name) + " "), std::string::npos) << s.name;
    EXPECT_NE(json.find("\"keyword\":\"" + option_keyword(s) + "\""), std::string::npos) << s.name;
  }
  EXPECT_NE(help.find("default: 35; range: (0, 180)\n"), std::string::npos) << help;
  EXPECT_NE(help.find("also accepted: --feature-angle-deg (deprecated)"), std::string::npos) << help;
  EXPECT_NE(help.find("also accepted: --time-limit-s (deprecated)"), std::string::npos) << help;
  for (std::size_t start = 0, end; start < help.size(); start = end + 1) {
    end = help.find('\n', start);
    EXPECT_LE(end - start, 80u) << help.substr(start, end - start);
  }
  EXPECT_EQ(json.front(), '[');
  EXPECT_EQ(json.back(), ']');
}

}  // namespace
}  // namespace hexframe

// hexframe optimize's options come from the option registry: every option is
// in --help with its default and range, a bad value is refused with the
// registry's message (the one every front end shows), deprecated spellings
// give the same output, and an unknown name suggests close ones.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_support.h"
#include "hexframe/optimize/option_registry.h"
#include "hexframe/util/error.h"

namespace hexframe::test {
namespace {

std::string core_message(const std::string& name, const std::string& text) {
  Options o;
  try {
    set_option(o, name, text);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string perturbed_grid(const TempDir& dir) {
  Grid g = grid(3);
  perturb_interior(g, 3, 0.3);
  const std::string in = dir.file("in.mesh");
  write_text(in, medit(g.pts, g.hexes));
  return in;
}

TEST(CliOptions, HelpListsEveryRegistryOptionWithDefaultAndRange) {
  const CliResult r = cli("optimize --help");
  ASSERT_EQ(r.code, 0);
  for (const OptionSpec& s : option_registry()) {
    const std::size_t at = r.output.find("  --" + std::string(s.name) + " ");
    ASSERT_NE(at, std::string::npos) << s.name;
    const std::size_t next = r.output.find("\n  --", at + 1);
    const std::string entry = r.output.substr(at, next - at);
    EXPECT_NE(entry.find("default: " + option_default(s)), std::string::npos) << entry;
    if (s.type == OptionType::Number || s.type == OptionType::Integer) {
      EXPECT_NE(entry.find("range: " + option_range(s)), std::string::npos) << entry;
    }
  }
}

TEST(CliOptions, BadValuesGetTheRegistryMessage) {
  TempDir dir;
  const std::string in = perturbed_grid(dir);
  const std::string out = dir.file("out.mesh");
  for (const auto& [name, value] : {std::pair<std::string, std::string>{"alpha", "-5"},
                                    {"feature-angle", "180"},
                                    {"time-limit", "-1"},
                                    {"max-iter", "2.5"},
                                    {"method", "fast"},
                                    {"polish-release", "maybe"},
                                    {"min-edge-ratio", "1"}}) {
    const CliResult r = cli("optimize " + quoted(in) + " -o " + quoted(out) + " --" + name + " " + quoted(value));
    EXPECT_EQ(r.code, 2) << name;
    EXPECT_EQ(r.output, "hexframe: " + core_message(name, value) + "\n");
    EXPECT_FALSE(std::filesystem::exists(out)) << name;
  }
  // The message names the option; the three the issues list word for word.
  EXPECT_EQ(core_message("time-limit", "-1"), "option --time-limit: -1 is out of range [0, inf)");
}

TEST(CliOptions, UnknownNameSuggestsTheClosest) {
  TempDir dir;
  const std::string in = perturbed_grid(dir);
  const CliResult r = cli("optimize " + quoted(in) + " -o " + quoted(dir.file("o.mesh")) + " --time-limt 5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown option \"--time-limt\" (closest: --time-limit"), std::string::npos)
      << r.output;
  const CliResult own = cli("optimize " + quoted(in) + " -o " + quoted(dir.file("o.mesh")) + " --reprot r.json");
  EXPECT_NE(own.output.find("--report"), std::string::npos) << own.output;
}

TEST(CliOptions, EveryOptionAtItsDefaultAndDeprecatedSpellingsChangeNothing) {
  TempDir dir;
  const std::string in = perturbed_grid(dir);
  auto run_with = [&](const std::string& name, const std::string& options) {
    const std::string out = dir.file(name + ".mesh");
    const CliResult r = cli("optimize " + quoted(in) + " -o " + quoted(out) + " --quiet " + options);
    EXPECT_EQ(r.code, 0) << options << "\n" << r.output;
    return read_text(out);
  };
  const std::string plain = run_with("plain", "");
  ASSERT_FALSE(plain.empty());
  std::string all;
  for (const OptionSpec& s : option_registry()) all += " --" + std::string(s.name) + " " + option_default(s);
  EXPECT_EQ(run_with("all_defaults", all), plain);
  // A non-default value reaches the optimizer (the output differs) ...
  // (above 90 degrees the box's edges are no features, so they may slide) ...
  const std::string angle = run_with("angle", "--feature-angle 120");
  EXPECT_NE(angle, plain);
  // ... and the old spellings are the same options.
  EXPECT_EQ(run_with("angle_deg", "--feature-angle-deg 120"), angle);
  EXPECT_EQ(run_with("limit_s", "--time-limit-s 1000"), plain);
}

}  // namespace
}  // namespace hexframe::test

// hexframe-gmsh's optimizer options are the option registry's: the same
// names as hexframe optimize, every one in --help with default and range,
// the same message for the same bad value, deprecated spellings accepted.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "hexframe/optimize/option_registry.h"
#include "support/temp_dir.h"

namespace hexframe::test {
namespace {

using CliRun = ProgramRun;

CliRun run(const TempDir& dir, const std::string& program, const std::string& args) {
  return run_program(dir, program + " " + args);
}

std::string gmsh_cli() {
  return (std::filesystem::path(HEXFRAME_CLI).parent_path() / "hexframe-gmsh").string();
}

// A unit box, meshed by subdivision at size 0.5 (a few hundred hexes).
std::string box_geo(const TempDir& dir) {
  const std::string path = dir.file("box.geo");
  write_text(path, "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 1, 1};\n");
  return path + " --size 0.5";
}

TEST(GmshCliOptions, HelpListsEveryRegistryOptionWithDefaultAndRange) {
  TempDir dir;
  const CliRun help = run(dir, gmsh_cli(), "--help");
  ASSERT_EQ(help.code, 0);
  for (const OptionSpec& s : option_registry()) {
    const std::size_t at = help.out.find("  --" + std::string(s.name) + " ");
    ASSERT_NE(at, std::string::npos) << s.name;
    const std::string entry = help.out.substr(at, help.out.find("\n  --", at + 1) - at);
    EXPECT_NE(entry.find("default: " + option_default(s)), std::string::npos) << entry;
    if (s.type == OptionType::Number || s.type == OptionType::Integer) {
      EXPECT_NE(entry.find("range: " + option_range(s)), std::string::npos) << entry;
    }
  }
  // hexframe optimize lists the same block.
  const CliRun core = run(dir, HEXFRAME_CLI, "optimize --help");
  EXPECT_NE(core.out.find(options_help()), std::string::npos);
  EXPECT_NE(help.out.find(options_help()), std::string::npos);
}

TEST(GmshCliOptions, SameBadValueSameMessageAsHexframeOptimize) {
  TempDir dir;
  const std::string geo = box_geo(dir);
  write_text(dir.file("in.mesh"), "MeshVersionFormatted 2\nDimension 3\nVertices\n0\nEnd\n");
  for (const auto& [name, value] : {std::pair<std::string, std::string>{"alpha", "-5"},
                                    {"feature-angle", "180"},
                                    {"time-limit", "-1"},
                                    {"feature-angle-deg", "180"},
                                    {"max-iter", "2.5"}}) {
    const CliRun g = run(dir, gmsh_cli(), geo + " --" + name + " " + value);
    const CliRun c = run(dir, HEXFRAME_CLI, "optimize " + dir.file("in.mesh") + " -o " +
                                                dir.file("out.mesh") + " --" + name + " " + value);
    EXPECT_EQ(g.code, 2) << name;
    EXPECT_EQ(c.code, 2) << name;
    ASSERT_EQ(g.err.rfind("hexframe-gmsh: ", 0), 0u) << g.err;
    ASSERT_EQ(c.err.rfind("hexframe: ", 0), 0u) << c.err;
    EXPECT_EQ(g.err.substr(15), c.err.substr(10)) << name;
    EXPECT_EQ(g.err.find("option --" + std::string(find_option(name)->name) + ": "), 15u) << g.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("box.hexframe.msh")));
  }
  const CliRun typo = run(dir, gmsh_cli(), geo + " --time-limt 5");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("unknown option \"--time-limt\" (closest: --time-limit"), std::string::npos)
      << typo.err;
}

TEST(GmshCliOptions, NewAndDeprecatedSpellingsRun) {
  TempDir dir;
  const std::string geo = box_geo(dir);
  const CliRun now = run(dir, gmsh_cli(), geo + " --quiet --time-limit 100 --feature-angle 40 -o " + dir.file("a.msh"));
  EXPECT_EQ(now.code, 0) << now.err;
  const CliRun old = run(dir, gmsh_cli(),
                         geo + " --quiet --time-limit-s 100 --feature-angle-deg=40 -o " + dir.file("b.msh"));
  EXPECT_EQ(old.code, 0) << old.err;
  EXPECT_EQ(read_text(dir.file("a.msh")), read_text(dir.file("b.msh")));
}

}  // namespace
}  // namespace hexframe::test

// build/bin/hexframe-gmsh: usage, exit codes, generation modes, the report
// and the written mesh (read back with the Gmsh API).
#include <gmsh.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/temp_dir.h"

namespace hexframe::test {
namespace {

std::string cli() {
  return (std::filesystem::path(HEXFRAME_CLI).parent_path() / "hexframe-gmsh").string();
}

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun run(const TempDir& dir, const std::string& args) {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const int status = std::system((cli() + " " + args + " >" + out + " 2>" + err).c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

const char* kBoxMinusCylinder =
    "SetFactory(\"OpenCASCADE\");\n"
    "Box(1) = {0, 0, 0, 2, 1, 1};\n"
    "Cylinder(2) = {1, 0.5, -0.5, 0, 0, 2, 0.25};\n"
    "BooleanDifference{ Volume{1}; Delete; }{ Volume{2}; Delete; }\n";

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(GmshCli, HelpAndUsageErrors) {
  TempDir dir;
  const CliRun help = run(dir, "--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("usage: hexframe-gmsh"), std::string::npos);
  EXPECT_NE(help.out.find("--generate"), std::string::npos);

  const CliRun none = run(dir, "");
  EXPECT_EQ(none.code, 2);
  EXPECT_EQ(count_lines(none.err), 1) << none.err;

  const CliRun missing = run(dir, dir.file("nothere.step"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;

  write_text(dir.file("part.stl"), "solid x\nendsolid x\n");
  const CliRun ext = run(dir, dir.file("part.stl"));
  EXPECT_EQ(ext.code, 2);
  EXPECT_NE(ext.err.find("unsupported input"), std::string::npos) << ext.err;

  write_text(dir.file("part.geo"), kBoxMinusCylinder);
  const CliRun bogus = run(dir, dir.file("part.geo") + " --bogus 1");
  EXPECT_EQ(bogus.code, 2);
  EXPECT_NE(bogus.err.find("--bogus"), std::string::npos) << bogus.err;
  const CliRun bad_value = run(dir, dir.file("part.geo") + " --alpha soft");
  EXPECT_EQ(bad_value.code, 2);
  EXPECT_NE(bad_value.err.find("alpha"), std::string::npos) << bad_value.err;
  const CliRun bad_gen = run(dir, dir.file("part.geo") + " --generate delaunay");
  EXPECT_EQ(bad_gen.code, 2);
}

TEST(GmshCli, GeoSyntaxErrorIsOneLine) {
  TempDir dir;
  write_text(dir.file("bad.geo"), "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0, 1,1;\n");
  const CliRun r = run(dir, dir.file("bad.geo"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("syntax error"), std::string::npos) << r.err;
}

TEST(GmshCli, SubdivisionOptimizeWriteAndReport) {
  TempDir dir;
  write_text(dir.file("part.geo"), kBoxMinusCylinder);
  const CliRun r = run(dir, dir.file("part.geo") + " --size 0.5 -o " + dir.file("out.msh") +
                             " --report " + dir.file("r.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("before"), std::string::npos);
  EXPECT_NE(r.out.find("after"), std::string::npos);
  EXPECT_NE(r.out.find("generated (subdivision)"), std::string::npos) << r.out;
  const std::string report = read_text(dir.file("r.json"));
  EXPECT_NE(report.find("\"output\":{\"min_sj\":"), std::string::npos) << report;
  EXPECT_NE(report.find("\"gmsh\":{\"hexes\":"), std::string::npos);
  EXPECT_NE(report.find("\"seconds_generate\":"), std::string::npos);

  // The written mesh has the hexes; a .msh input takes the discrete path.
  ::gmsh::initialize(0, nullptr, false);
  ::gmsh::option::setNumber("General.Terminal", 0);
  ::gmsh::open(dir.file("out.msh"));
  std::vector<std::size_t> hexes, nodes;
  ::gmsh::model::mesh::getElementsByType(5, hexes, nodes);
  EXPECT_GT(hexes.size(), 100u);
  ::gmsh::finalize();

  const CliRun again = run(dir, dir.file("out.msh") + " --quiet --method polish --polish-max-iter 3 -o " +
                                 dir.file("again.msh") + " --report " + dir.file("r2.json"));
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(again.out.empty()) << again.out;
  EXPECT_NE(read_text(dir.file("r2.json")).find("\"discrete\":true"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir.file("again.msh")));
}

TEST(GmshCli, StepAndBrepInputs) {
  TempDir dir;
  // The CAD files come from Gmsh's OpenCASCADE kernel itself.
  ::gmsh::initialize(0, nullptr, false);
  ::gmsh::option::setNumber("General.Terminal", 0);
  ::gmsh::model::add("part");
  const int box = ::gmsh::model::occ::addBox(0, 0, 0, 2, 1, 1);
  const int cyl = ::gmsh::model::occ::addCylinder(1, 0.5, -0.5, 0, 0, 2, 0.25);
  ::gmsh::vectorpair out;
  std::vector<::gmsh::vectorpair> map;
  ::gmsh::model::occ::cut({{3, box}}, {{3, cyl}}, out, map);
  ::gmsh::model::occ::synchronize();
  ::gmsh::write(dir.file("part.step"));
  ::gmsh::write(dir.file("part.brep"));
  ::gmsh::finalize();
  for (const char* name : {"part.step", "part.brep"}) {
    const CliRun r = run(dir, dir.file(name) + " --size 0.5 --quiet --max-iter 3 --report " + dir.file("r.json"));
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    const std::string report = read_text(dir.file("r.json"));
    EXPECT_NE(report.find("\"discrete\":false"), std::string::npos) << name;
    EXPECT_NE(report.find("\"inverted\":0"), std::string::npos) << name;
    EXPECT_TRUE(std::filesystem::exists(dir.file("part.hexframe.msh")));
  }
}

TEST(GmshCli, TransfiniteBox) {
  TempDir dir;
  write_text(dir.file("box.geo"), "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 2, 1};\n");
  const CliRun r = run(dir, dir.file("box.geo") + " --generate transfinite --size 0.25 --quiet --report " +
                             dir.file("r.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("box.hexframe.msh")));  // default output name
  const std::string report = read_text(dir.file("r.json"));
  EXPECT_NE(report.find("\"inverted\":0"), std::string::npos);
  EXPECT_EQ(report.find("\"hexes\":0,"), std::string::npos) << report;
}

}  // namespace
}  // namespace hexframe::test

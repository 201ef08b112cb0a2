// `hexframe convert` between every pair of formats and variants (MSH 4.1
// text and binary, MSH 2.2, MEDIT, legacy VTK ASCII and BINARY, VTU base64
// and ascii, Abaqus, Exodus II when built), and `optimize` in each: the same hexes and coordinates
// come out of every path, and every format optimizes to the same result.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "cli_support.h"
#include "hexframe/io/read_exodus.h"

using namespace hexframe::test;

namespace {

// Output name suffix and the convert flags that make that variant.
// Exodus II joins when the build has it.
const std::vector<std::pair<std::string, std::string>> kAll = {
    {"41.msh", "--msh-version 41 --ascii"}, {"41b.msh", "--msh-version 41 --binary"},
    {"22.msh", "--msh-version 22 --ascii"}, {".mesh", ""},
    {"a.vtk", "--ascii"},                   {"b.vtk", "--binary"},
    {"b.vtu", "--binary"},                  {"a.vtu", "--ascii"},
    {".inp", ""},                           {".exo", ""},
};

std::vector<std::pair<std::string, std::string>> targets() {
  std::vector<std::pair<std::string, std::string>> t;
  for (const auto& x : kAll)
    if (x.first != ".exo" || hexframe::have_exodus()) t.push_back(x);
  return t;
}
const std::vector<std::pair<std::string, std::string>> kTargets = targets();

TEST(CliConvertFormats, EveryPairKeepsHexesAndCoordinates) {
  TempDir dir;
  Grid g = grid(3);
  perturb_interior(g, 3, 0.3);
  const std::string src = dir.file("src.mesh");
  write_text(src, medit(g.pts, g.hexes));
  const Quality base = quality(src);
  ASSERT_EQ(base.code, 0) << base.json;
  ASSERT_EQ(base.hexes, 27);
  // Every format from the MEDIT source, then from each of those to every other.
  for (const auto& [a, fa] : kTargets) {
    const std::string pa = dir.file("first" + a);
    const CliResult ca = cli("convert " + quoted(src) + " " + quoted(pa) + " " + fa);
    ASSERT_EQ(ca.code, 0) << a << ": " << ca.output;
    const Quality qa = quality(pa);
    EXPECT_EQ(qa.hexes, 27) << a;
    EXPECT_EQ(qa.min_sj, base.min_sj) << a;
    EXPECT_EQ(json_number(qa.json, "avg_sj"), json_number(base.json, "avg_sj")) << a;
    for (const auto& [b, fb] : kTargets) {
      const std::string pb = dir.file("from" + a + "-to" + b);
      // MSH flags only apply to MSH outputs; other flags only to their formats.
      const bool msh = b.find(".msh") != std::string::npos;
      std::string flags = fb;
      if (!msh && a.find(".msh") == std::string::npos && a.substr(a.size() - 4) == b.substr(b.size() - 4) &&
          fa != fb)
        flags = "";  // the same format is written back in its own variant
      const CliResult cb = cli("convert " + quoted(pa) + " " + quoted(pb) + " " + flags);
      ASSERT_EQ(cb.code, 0) << a << " -> " << b << ": " << cb.output;
      const Quality qb = quality(pb);
      EXPECT_EQ(qb.hexes, 27) << a << " -> " << b;
      EXPECT_EQ(qb.min_sj, base.min_sj) << a << " -> " << b;
      EXPECT_EQ(json_number(qb.json, "avg_sj"), json_number(base.json, "avg_sj")) << a << " -> " << b;
      if (a == b) {
        EXPECT_EQ(read_text(pb), read_text(pa)) << a << " written back is not byte-identical";
      }
    }
  }
}

TEST(CliConvertFormats, EveryFormatOptimizesToTheSameMesh) {
  TempDir dir;
  Grid g = grid(3);
  perturb_interior(g, 3, 0.45);
  const std::string src = dir.file("src.mesh");
  write_text(src, medit(g.pts, g.hexes));
  std::string reference;
  for (const auto& [a, fa] : kTargets) {
    const std::string in = dir.file("in" + a);
    ASSERT_EQ(cli("convert " + quoted(src) + " " + quoted(in) + " " + fa).code, 0) << a;
    const std::string out = dir.file("out" + a);
    const CliResult o = cli("optimize --quiet " + quoted(in) + " -o " + quoted(out));
    ASSERT_TRUE(o.code == 0 || o.code == 3) << a << ": " << o.output;
    // The result, as MEDIT, is the same whatever format carried it.
    const std::string back = dir.file("back" + a + ".mesh");
    ASSERT_EQ(cli("convert " + quoted(out) + " " + quoted(back)).code, 0) << a;
    const Quality q = quality(back);
    if (reference.empty()) reference = q.json;
    EXPECT_EQ(json_number(q.json, "min_sj"), json_number(reference, "min_sj")) << a;
    EXPECT_EQ(json_number(q.json, "avg_sj"), json_number(reference, "avg_sj")) << a;
  }
}

TEST(CliConvertFormats, NonHexElementsAreNotDroppedByAnotherFormat) {
  TempDir dir;
  const std::string vtu = dir.file("mixed.vtu");
  write_text(vtu, R"(<VTKFile type="UnstructuredGrid" version="1.0">
<UnstructuredGrid><Piece NumberOfPoints="9" NumberOfCells="2"><Points>
<DataArray type="Float64" NumberOfComponents="3" format="ascii">
0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 2 0 0
</DataArray></Points><Cells>
<DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7 1 8 2 5</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">8 12</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">12 10</DataArray>
</Cells></Piece></UnstructuredGrid></VTKFile>
)");
  for (const std::string out : {"o.inp", "o.vtk"}) {
    const CliResult c = cli("convert " + quoted(vtu) + " " + quoted(dir.file(out)));
    EXPECT_EQ(c.code, 2) << c.output;
    EXPECT_NE(c.output.find("tetrahedra (1)"), std::string::npos) << c.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file(out)));
  }
  EXPECT_EQ(cli("convert " + quoted(vtu) + " " + quoted(dir.file("same.vtu"))).code, 0);
  EXPECT_EQ(read_text(dir.file("same.vtu")), read_text(vtu));
}

}  // namespace

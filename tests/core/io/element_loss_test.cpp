// io/element_loss.h with the writers of every format: boundary quads go into
// a new VTK or VTU file (ASCII and binary) or Abaqus file and read back; a
// new Exodus file cannot hold them and the write is refused by name;
// a source's other elements are named per kind; a relabeled source is written
// anew, in its own format too, and then loses its other elements.
#include "hexframe/io/element_loss.h"

#include <gtest/gtest.h>

#include <string>

#include "hexframe/api.h"
#include "hexframe/io/read_inp.h"
#include "hexframe/io/read_vtk.h"
#include "hexframe/io/read_vtu.h"
#include "hexframe/io/reorient_hexes.h"
#include "hexframe/io/write_inp.h"
#include "hexframe/io/write_vtk.h"
#include "hexframe/io/write_vtu.h"
#include "hexframe/util/error.h"
#include "support/bad_input.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// make_grid(2, 1, 1) with its two bottom faces as boundary quads.
HexMesh grid_with_quads() {
  HexMesh g = test::make_grid(2, 1, 1);
  for (const auto& hex : g.hexes) {
    g.quads.push_back({hex[0], hex[3], hex[2], hex[1]});
    g.quad_tags.push_back(0);
  }
  return g;
}

std::string error_of(const HexMesh& mesh, const std::string& name) {
  return test::error_message([&] { write_mesh_bytes(mesh, name); });
}

TEST(ElementLoss, NewVtkAndVtuFilesCarryTheBoundaryQuads) {
  const HexMesh g = grid_with_quads();
  for (int binary : {0, 1}) {
    SCOPED_TRACE(binary);
    const HexMesh vtk = read_vtk(write_vtk(g, binary), "q.vtk");
    EXPECT_EQ(vtk.hexes, g.hexes);
    EXPECT_EQ(vtk.quads, g.quads);
    EXPECT_TRUE(vtk.source->other_elements.empty());
    const HexMesh vtu = read_vtu(write_vtu(g, binary), "q.vtu");
    EXPECT_EQ(vtu.hexes, g.hexes);
    EXPECT_EQ(vtu.quads, g.quads);
    EXPECT_TRUE(vtu.source->other_elements.empty());
  }
  EXPECT_EQ(elements_lost(g, Format::Vtk), "");
  EXPECT_EQ(elements_lost(g, Format::Vtu), "");
  EXPECT_EQ(elements_lost(g, Format::Msh), "");
}

TEST(ElementLoss, AbaqusCarriesQuadsAndExodusCannotAndSaysSo) {
  const HexMesh g = grid_with_quads();
  EXPECT_EQ(elements_lost(g, Format::Inp), "");
  const HexMesh inp = read_inp(write_inp(g), "q.inp");
  EXPECT_EQ(inp.hexes, g.hexes);
  EXPECT_EQ(inp.quads, g.quads);
  EXPECT_TRUE(inp.source->other_elements.empty());
  EXPECT_EQ(elements_lost(g, Format::Exodus), "boundary quadrangles (2)");
  const std::string e = error_of(g, "out.exo");
  EXPECT_NE(e.find("out.exo: an Exodus II file written by hexframe cannot hold the input's boundary quadrangles (2) "
                   "(only hexahedra)"),
            std::string::npos)
      << e;
}

TEST(ElementLoss, OtherElementsAreNamedPerKindAndARelabeledSourceLosesThem) {
  // Two hexes, a tet and two lines; the hexes listed in the mirror order.
  const std::string vtk =
      "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 double\n"
      "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n0 0 1\n1 0 1\n2 0 1\n0 1 1\n1 1 1\n2 1 1\n"
      "CELLS 5 29\n8 0 3 4 1 6 9 10 7\n8 1 4 5 2 7 10 11 8\n4 0 1 3 6\n2 0 1\n2 1 2\n"
      "CELL_TYPES 5\n12\n12\n10\n3\n3\n";
  HexMesh m = read_vtk(vtk, "mixed.vtk");
  EXPECT_EQ(elements_lost(m, Format::Vtk), "");  // the same format copies the bytes
  EXPECT_EQ(write_mesh_bytes(m, "same.vtk"), vtk);
  EXPECT_EQ(elements_lost(m, Format::Vtu), "lines (2), tetrahedra (1)");
  EXPECT_NE(error_of(m, "out.vtu").find("cannot hold mixed.vtk's lines (2), tetrahedra (1)"), std::string::npos);
  reorient_hexes(m);
  // Written anew even as VTK: the file's hex records no longer match.
  EXPECT_EQ(elements_lost(m, Format::Vtk), "lines (2), tetrahedra (1)");
  WriteOptions drop;
  drop.drop_unsupported = true;
  EXPECT_EQ(read_vtk(write_mesh_bytes(m, "again.vtk", drop), "again.vtk").hexes, m.hexes);
  EXPECT_EQ(read_vtu(write_mesh_bytes(m, "again.vtu", drop), "again.vtu").hexes, m.hexes);
}

}  // namespace
}  // namespace hexframe

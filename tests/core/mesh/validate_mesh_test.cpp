// validate_mesh: a grid passes; the first hex with a vertex out of range or
// repeated is named; of several hexes with one vertex set (in any corner
// order) the first two by index are named, and the first such set in the
// order of their smallest vertex is the one reported.
#include "hexframe/mesh/hex_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "hexframe/util/error.h"
#include "support/mesh_builders.h"

namespace {

using namespace hexframe;

std::string message(const HexMesh& mesh) {
  try {
    validate_mesh(mesh, "m.msh");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ValidateMesh, AGridPasses) {
  EXPECT_EQ(message(test::make_grid(5, 4, 3)), "");
  EXPECT_EQ(message(HexMesh{}), "");
}

TEST(ValidateMesh, NamesTheFirstBadHex) {
  HexMesh m = test::make_grid(3, 3, 3);
  m.hexes[7][2] = m.nverts();
  m.hexes[9][5] = m.hexes[9][0];
  EXPECT_EQ(message(m), "m.msh: hex 8 refers to vertex " + std::to_string(m.nverts() + 1) +
                            ", which does not exist (" + std::to_string(m.nverts()) + " vertices)");
  m.hexes[7] = test::make_grid(3, 3, 3).hexes[7];
  EXPECT_EQ(message(m), "m.msh: hex 10 uses vertex " + std::to_string(m.hexes[9][0] + 1) + " twice");
}

TEST(ValidateMesh, NamesTheFirstPairOfHexesWithTheSameVertices) {
  HexMesh m = test::make_grid(4, 4, 4);  // 64 hexes
  const auto late = m.hexes[40], early = m.hexes[5];
  auto rotated = early;
  std::rotate(rotated.begin(), rotated.begin() + 3, rotated.end());
  m.hexes.push_back(late);     // hex 65: the same set as hex 41
  m.hexes.push_back(rotated);  // hex 66: hex 6's vertices in another order
  m.hexes.push_back(early);    // hex 67: hex 6 again
  m.hex_tags.resize(m.hexes.size(), 0);
  // Hex 6's smallest vertex comes before hex 41's.
  EXPECT_LT(*std::min_element(early.begin(), early.end()), *std::min_element(late.begin(), late.end()));
  EXPECT_EQ(message(m), "m.msh: hexes 6 and 66 have the same vertices");
  m.hexes.resize(65);
  m.hex_tags.resize(65);
  EXPECT_EQ(message(m), "m.msh: hexes 41 and 65 have the same vertices");
}

}  // namespace

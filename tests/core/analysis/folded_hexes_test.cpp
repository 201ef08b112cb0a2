// folded_hexes: a hex whose two boundary faces sharing an edge lie on one
// patch is found, and its corners at that edge are flat; cubes, grids and
// faces on different patches are not folded.
#include "hexframe/analysis/folded_hexes.h"

#include <gtest/gtest.h>

#include "hexframe/analysis/quality.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

std::vector<int> folded_of(const HexMesh& mesh) {
  const HexTopology topo = build_topology(mesh);
  const BoundaryClasses classes = classify_boundary(mesh, topo, BoundaryOptions{});
  return folded_hexes(mesh, topo, classes);
}

// The unit cube with its -y face (0 1 5 4) swung down into the bottom plane:
// the bottom face (0 3 2 1) and that face share edge 0-1 and both lie in z = 0.
HexMesh folded_hex() {
  auto c = test::unit_cube();
  c[4] = Vector3d(0, -1, 0);
  c[5] = Vector3d(1, -1, 0);
  return test::make_hex(c);
}

TEST(FoldedHexes, FindsTwoFacesOnOnePlane) {
  const HexMesh mesh = folded_hex();
  EXPECT_EQ(folded_of(mesh), std::vector<int>{0});
  // The corners at the shared edge have all three edges in the plane.
  EXPECT_LE(hex_scaled_jacobian(mesh, mesh.points, 0), 1e-15);
}

TEST(FoldedHexes, CubesAndGridsAreNotFolded) {
  EXPECT_TRUE(folded_of(test::make_hex(test::unit_cube())).empty());
  EXPECT_TRUE(folded_of(test::make_grid(3, 2, 2)).empty());
}

TEST(FoldedHexes, FacesOnDifferentPatchesDoNotCount) {
  // A box corner hex has three boundary faces, each on its own patch.
  const HexMesh mesh = test::make_grid(2, 2, 2);
  const HexTopology topo = build_topology(mesh);
  const BoundaryClasses classes = classify_boundary(mesh, topo, BoundaryOptions{});
  EXPECT_EQ(classes.npatches, 6);
  EXPECT_TRUE(folded_hexes(mesh, topo, classes).empty());
  // With every quad put on one patch, each hex touching two box sides is folded.
  BoundaryClasses one = classes;
  std::fill(one.quad_patch.begin(), one.quad_patch.end(), 0);
  EXPECT_EQ(folded_hexes(mesh, topo, one).size(), 8u);
}

TEST(FoldedHexes, MismatchedClassesGiveNothing) {
  const HexMesh mesh = folded_hex();
  const HexTopology topo = build_topology(mesh);
  BoundaryClasses empty;
  EXPECT_TRUE(folded_hexes(mesh, topo, empty).empty());
}

}  // namespace
}  // namespace hexframe

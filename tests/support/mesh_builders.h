// Meshes the tests build for themselves: grids, perturbed grids, one hex.
#pragma once

#include <Eigen/Core>
#include <array>
#include <random>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe::test {

// An nx x ny x nz grid of cubes of side h, origin at 0; vertex (i,j,k) has
// index i + (nx+1) * (j + (ny+1) * k).
inline HexMesh make_grid(int nx, int ny, int nz, double h = 1.0) {
  HexMesh m;
  auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.points.emplace_back(i * h, j * h, k * h);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        m.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                           id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                           id(i, j + 1, k + 1)});
        m.hex_tags.push_back(0);
      }
  return m;
}

// A single hex with the given corners.
inline HexMesh make_hex(const std::array<Eigen::Vector3d, 8>& corners) {
  HexMesh m;
  for (const auto& c : corners) m.points.push_back(c);
  m.hexes.push_back({0, 1, 2, 3, 4, 5, 6, 7});
  m.hex_tags.push_back(0);
  return m;
}

// The unit cube's corners in hexframe's local order.
inline std::array<Eigen::Vector3d, 8> unit_cube() {
  return {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0),
          Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1),
          Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 1, 1)};
}

}  // namespace hexframe::test

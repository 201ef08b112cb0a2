// A program outside the hexframe tree: builds a 2x2x2 grid of unit hexes,
// moves the centre vertex off its place, optimizes, and prints the input and
// output min scaled Jacobian, "input_min_sj=A output_min_sj=B". Built against
// an installed hexframe by tests/install/install_test.sh.
#include <hexframe/api.h>

#include <cstdio>

int main() {
  hexframe::HexMesh mesh;
  auto id = [](int i, int j, int k) { return i + 3 * j + 9 * k; };
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) mesh.points.emplace_back(i, j, k);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        mesh.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                              id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                              id(i, j + 1, k + 1)});
  mesh.hex_tags.assign(mesh.hexes.size(), 0);
  mesh.points[id(1, 1, 1)] += Eigen::Vector3d(0.4, 0.3, -0.35);
  hexframe::Options options;
  const hexframe::Report report = hexframe::optimize(mesh, options);
  std::printf("input_min_sj=%.6f output_min_sj=%.6f\n", report.input.min_sj, report.output.min_sj);
  return report.output.min_sj > report.input.min_sj ? 0 : 1;
}

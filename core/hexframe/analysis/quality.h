// Verdict's hex scaled Jacobian (Knupp 2000) and mesh quality statistics.
//
// hex_scaled_jacobian(corners): the minimum, over the 8 corner frames of
// mesh/numbering.h (kHexCornerFrame) and the centre frame of principal axes,
// of det[a, b, c] / (|a| |b| |c|). In [-1, 1]; a cube is 1; <= 0 is inverted.
// A zero-length edge or principal axis makes the element degenerate and
// returns -1 (Verdict returns +DBL_MAX there, which would call a collapsed
// element perfect). Cost: constant.
//
// quality_stats(mesh): per-hex SJ and summary figures, see QualityStats. An
// empty mesh gives min = mean = 0 and nhexes = 0. Cost O(n), two threads.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

double hex_scaled_jacobian(const std::array<Eigen::Vector3d, 8>& corners);

// Scaled Jacobian of hex h of `mesh` with its vertices at `points`.
double hex_scaled_jacobian(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points, int h);

struct QualityStats {
  int nhexes = 0;
  int nverts = 0;
  double min_sj = 0;
  double mean_sj = 0;
  int inverted = 0;   // SJ <= 0 (inverted or degenerate)
  int below_0_2 = 0;  // SJ < 0.2
  int below_0_5 = 0;  // SJ < 0.5
  // histogram[i] counts hexes with SJ in [-1 + i*0.1, -1 + (i+1)*0.1); the
  // last bin includes 1.
  std::array<int, 20> histogram{};
  std::vector<int> worst;  // indices of the lowest-SJ hexes, worst first
  std::vector<double> sj;  // per hex
};

// Stats of `mesh` with its vertices at `points` (defaults to mesh.points).
// `nworst` bounds the length of `worst`.
QualityStats quality_stats(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                           int nworst = 10);
QualityStats quality_stats(const HexMesh& mesh, int nworst = 10);

// Lower edge of histogram bin i, for printing.
inline double histogram_bin_low(int i) { return -1.0 + 0.1 * i; }

}  // namespace hexframe

// boundary_release: the one policy by which the untangle and polish stages
// let the boundary go near hexes they cannot fix with it held, in
// BoundaryMode::Features only (in the Corners and Fixed modes the user
// pinned the boundary). Fixed and locked vertices are never released.
//
// The levels, from the least to the most freedom (ReleaseLevel):
//   CornersSlide             Corner vertices slide on their nearest patch
//                            (on noisy organic surfaces most corners are
//                            ends of spurious one-edge feature chains);
//   CornersAndFeaturesSlide  Corner and Feature vertices slide on their
//                            nearest patch (the feature gets locally
//                            rounded; the surface deviation stays ~0);
//   OffSurface               Surface vertices, and with `slide` the Corner
//                            and Feature ones too, leave the surface within
//                            the off-surface limit of their nearest patch
//                            (for folded reference surfaces);
//   OffPointOrCurve          without `slide`: Corner and Feature vertices
//                            leave their point or curve within the limit of
//                            where they are released (a caller measuring
//                            against another surface than the reference,
//                            the Gmsh path with the CAD, then sees them
//                            move at most the limit from there).
// Who uses which:
//   - the untangle rescue walks release_levels(slide) once, near the
//     inverted hexes (release_region_inverted, 2 rings), the nearest
//     patches measured once when it starts;
//   - polish, each time its rounds stall below polish_sj_threshold, takes
//     the first of CornersAndFeaturesSlide and OffSurface (slide on) that
//     releases a vertex, near its worst hexes (release_region_worst), the
//     nearest patches measured at that moment; it leaves the surface only
//     under a finite limit.
// A released vertex is Surface on its nearest patch (sliding levels) or
// Interior with an OffSurfaceBound (off-surface levels, entity -1).
// Cost: O(hexes) for a region, O(boundary quads) closest-point queries for
// the nearest patches, O(vertices) per release.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/optimize/options.h"
#include "hexframe/optimize/stage.h"

namespace hexframe {

enum class ReleaseLevel : std::uint8_t { CornersSlide, CornersAndFeaturesSlide, OffSurface, OffPointOrCurve };

// The untangle rescue's levels in order: with slide CornersSlide,
// CornersAndFeaturesSlide, OffSurface; without, OffSurface, OffPointOrCurve.
std::vector<ReleaseLevel> release_levels(bool slide);

// What the notes call the level: "corners slide on the surface", ...
const char* release_level_name(ReleaseLevel level);

// Whether `level` releases a vertex of class c (Surface, Corner, Feature;
// never Interior or Fixed).
bool release_takes(ReleaseLevel level, bool slide, VertClass c);

// Where a vertex released off the surface may go: within `limit` of the
// patch it is measured on or, when patch < 0 (no sliding), of the point
// where it was released (on its point, curve or patch; a curve's reference
// may extend past its ends, so it is not used).
struct OffSurfaceBound {
  double limit = 0;  // 0: not released
  int patch = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d foot(const ReferenceSurface& surface, const Eigen::Vector3d& p) const {
    return patch >= 0 ? surface.closest_on_patch(patch, p).point : point;
  }
};

// The off-surface limit, absolute: 0.9 x Options::max_boundary_deviation x
// diagonal; kUnboundedRelease when the deviation is unbounded (< 0); 0
// (nothing may leave the surface) when the bound or the diagonal is 0.
constexpr double kUnboundedRelease = 1e300;
double release_off_surface_limit(const Options& options, double diagonal);

// Per vertex, 1 for the vertices of hexes whose SJ (sj, per hex) is at most
// `limit`.
std::vector<std::uint8_t> release_region_worst(const HexMesh& mesh, const std::vector<double>& sj,
                                               double limit);
// Per vertex, 1 for the vertices of inverted hexes (Verdict SJ <= 0 at x),
// grown by `rings` layers of hexes sharing a vertex.
std::vector<std::uint8_t> release_region_inverted(const StageInput& in,
                                                  const std::vector<Eigen::Vector3d>& x, int rings);

// Per vertex (only those with region[v], all when region is null), the
// patch of its boundary quads closest to x[v] (ties go to the first quad);
// -1 elsewhere, and everywhere when the classes have no quad patches.
std::vector<int> release_nearest_patch(const StageInput& in, const std::vector<Eigen::Vector3d>& x,
                                       const std::vector<std::uint8_t>* region);

// Releases at `level` every vertex v with region[v], a patch (patch[v] >=
// 0), not locked, of a class the level takes: vert_class / vert_entity
// change as said above; an off-surface release sets off[v] (off is sized
// to the mesh on the first one) with `limit` (> 0), x[v] and, with slide,
// patch[v]. Returns how many vertices were released.
int release_boundary(const HexMesh& mesh, ReleaseLevel level, bool slide,
                     const std::vector<std::uint8_t>& region, const std::vector<int>& patch,
                     const std::vector<Eigen::Vector3d>& x, double limit,
                     std::vector<VertClass>& vert_class, std::vector<int>& vert_entity,
                     std::vector<OffSurfaceBound>& off);

}  // namespace hexframe

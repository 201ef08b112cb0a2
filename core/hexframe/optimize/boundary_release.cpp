#include "hexframe/optimize/boundary_release.h"

#include <limits>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/vertex_rings.h"
#include "hexframe/util/assert.h"

namespace hexframe {

std::vector<ReleaseLevel> release_levels(bool slide) {
  if (slide)
    return {ReleaseLevel::CornersSlide, ReleaseLevel::CornersAndFeaturesSlide, ReleaseLevel::OffSurface};
  return {ReleaseLevel::OffSurface, ReleaseLevel::OffPointOrCurve};
}

const char* release_level_name(ReleaseLevel level) {
  switch (level) {
    case ReleaseLevel::CornersSlide:
      return "corners slide on the surface";
    case ReleaseLevel::CornersAndFeaturesSlide:
      return "features leave their curves";
    case ReleaseLevel::OffSurface:
      return "boundary leaves the surface";
    case ReleaseLevel::OffPointOrCurve:
      return "corners and features move off their point or curve";
  }
  return "";
}

bool release_takes(ReleaseLevel level, bool slide, VertClass c) {
  const bool corner_or_feature = c == VertClass::Corner || c == VertClass::Feature;
  switch (level) {
    case ReleaseLevel::CornersSlide:
      return c == VertClass::Corner;
    case ReleaseLevel::CornersAndFeaturesSlide:
      return corner_or_feature;
    case ReleaseLevel::OffSurface:
      return c == VertClass::Surface || (slide && corner_or_feature);
    case ReleaseLevel::OffPointOrCurve:
      return corner_or_feature;
  }
  return false;
}

double release_off_surface_limit(const Options& options, double diagonal) {
  return options.max_boundary_deviation < 0 ? kUnboundedRelease
                                            : 0.9 * options.max_boundary_deviation * diagonal;
}

std::vector<std::uint8_t> release_region_worst(const HexMesh& mesh, const std::vector<double>& sj,
                                               double limit) {
  std::vector<std::uint8_t> region(mesh.nverts(), 0);
  for (int h = 0; h < mesh.nhexes(); ++h)
    if (sj[h] <= limit)
      for (int v : mesh.hexes[h]) region[v] = 1;
  return region;
}

std::vector<std::uint8_t> release_region_inverted(const StageInput& in,
                                                  const std::vector<Eigen::Vector3d>& x, int rings) {
  std::vector<int> inverted;
  for (int h = 0; h < in.mesh.nhexes(); ++h)
    if (hex_scaled_jacobian(in.mesh, x, h) <= 0) inverted.push_back(h);
  return vertex_rings(in.mesh, in.topo, inverted, rings);
}

std::vector<int> release_nearest_patch(const StageInput& in, const std::vector<Eigen::Vector3d>& x,
                                       const std::vector<std::uint8_t>* region) {
  const int nv = in.mesh.nverts();
  const BoundaryClasses& cl = in.classes;
  std::vector<int> patch(nv, -1);
  if (static_cast<int>(cl.quad_patch.size()) != in.topo.nboundary()) return patch;
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  for (int q = 0; q < in.topo.nboundary(); ++q)
    for (int v : in.topo.boundary[q].verts) {
      const int pq = cl.quad_patch[q];
      if ((region && !(*region)[v]) || pq < 0 || pq == patch[v]) continue;
      const double d = (in.surface.closest_on_patch(pq, x[v]).point - x[v]).norm();
      if (d < dist[v]) {
        dist[v] = d;
        patch[v] = pq;
      }
    }
  return patch;
}

int release_boundary(const HexMesh& mesh, ReleaseLevel level, bool slide,
                     const std::vector<std::uint8_t>& region, const std::vector<int>& patch,
                     const std::vector<Eigen::Vector3d>& x, double limit,
                     std::vector<VertClass>& vert_class, std::vector<int>& vert_entity,
                     std::vector<OffSurfaceBound>& off) {
  const int nv = mesh.nverts();
  const bool off_surface = level == ReleaseLevel::OffSurface || level == ReleaseLevel::OffPointOrCurve;
  HF_ASSERT(!off_surface || limit > 0);
  int count = 0;
  for (int v = 0; v < nv; ++v) {
    if (!region[v] || patch[v] < 0 || mesh.vert_is_locked(v)) continue;
    VertClass& c = vert_class[v];
    if (!release_takes(level, slide, c)) continue;
    if (!off_surface) {
      c = VertClass::Surface;
      vert_entity[v] = patch[v];
    } else {
      if (off.empty()) off.assign(nv, OffSurfaceBound{});
      OffSurfaceBound& b = off[v];
      b.limit = limit;
      b.point = x[v];
      if (slide) b.patch = patch[v];
      c = VertClass::Interior;
      if (!vert_entity.empty()) vert_entity[v] = -1;
    }
    ++count;
  }
  return count;
}

}  // namespace hexframe

// CadSurface: hexframe's ReferenceSurface answered by the Gmsh model's CAD.
//
// closest_on_patch(patch, p): getClosestPoint(2, surface) for the point, then
//   getParametrization + getNormal for the unit normal (Gmsh 4.8.4 returns
//   uv = 0 from getClosestPoint on surfaces), flipped per patch so that it
//   points out of the meshed volume (sign voted once from the outward normals
//   of sampled boundary quads of the patch).
// closest_on_curve(curve, p): getClosestPoint(1, curve) and getDerivative at
//   the returned t for the unit tangent.
// A surface query past the bounds of a trimmed face (Gmsh's
// getParametrization throws there) is retried from the mesh reference's
// closest point, which lies on the patch; curve parameters are clamped to
// the curve's range. Entities whose CAD does not answer (discrete entities of a mesh loaded
// from .msh, where Gmsh returns zeros; orphan patches) are detected once at
// construction by querying a few of their own nodes: a closest point farther
// than 1e-6 of the diagonal, or a zero normal/tangent, marks the entity
// "mesh only", and its queries go to the core's make_mesh_surface over the
// input boundary instead (Gmsh's S/F/C classification is kept either way).
// Planes, cylinders, tori, straight lines and circles (entity types "Plane",
// "Cylinder", "Torus", "Line", "Circle", fitted from CAD answers and checked
// against the entity's nodes) are answered in closed form, without Gmsh:
// mechanical parts are mostly made of them (a torus is a fillet along a
// circle), and a Gmsh projection costs 30-150 us, the hot query.
// Thread-safe: every Gmsh call holds gmsh_mutex(). Construction: a few Gmsh
// queries per entity plus, when needed, make_mesh_surface (O(n log n)).
// Query: one to three Gmsh calls. Gmsh errors throw hexframe::Error.
#pragma once

#include <atomic>
#include <memory>
#include <utility>
#include <vector>

#include "hexframe/analysis/reference_surface.h"
#include "hexframe_gmsh/model_mesh.h"

namespace hexframe::gmsh {

class CadSurface final : public ReferenceSurface {
 public:
  // `mm` must outlive the CadSurface; its current points are the reference
  // for mesh-only entities. `threads` bounds the fallback's build as
  // Options::threads does.
  explicit CadSurface(const ModelMesh& mm, int threads = 0);

  SurfacePoint closest_on_patch(int patch, const Eigen::Vector3d& p) const override;
  SurfacePoint closest_on_curve(int curve, const Eigen::Vector3d& p) const override;

  bool patch_has_cad(int patch) const { return patch_cad_[patch] != 0; }
  bool curve_has_cad(int curve) const { return curve_cad_[curve] != 0; }
  int patch_sign(int patch) const { return patch_sign_[patch]; }
  int n_mesh_only_patches() const;
  int n_mesh_only_curves() const;
  bool any_cad() const;
  // Entities answered in closed form (planes, cylinders, tori; lines, circles).
  int n_closed_form_patches() const;
  int n_closed_form_curves() const;
  // The core's mesh reference over the input boundary (always built).
  const ReferenceSurface& mesh_reference() const { return *fallback_; }
  // The reference for the optimizer's inner iterations: the closed forms
  // where an entity has one, the mesh reference elsewhere, never a Gmsh
  // query (a microsecond against 30 us to 1 ms). Valid while *this lives.
  const ReferenceSurface& inner() const { return inner_; }
  // Gmsh CAD queries made so far, and the time spent in them (lock included).
  long cad_queries() const { return queries_.load(); }
  double cad_seconds() const { return 1e-9 * static_cast<double>(nanoseconds_.load()); }

 private:
  class Inner final : public ReferenceSurface {
   public:
    explicit Inner(const CadSurface& cad) : cad_(cad) {}
    SurfacePoint closest_on_patch(int patch, const Eigen::Vector3d& p) const override;
    SurfacePoint closest_on_curve(int curve, const Eigen::Vector3d& p) const override;

   private:
    const CadSurface& cad_;
  };
  // The closed-form answer, false when the entity has none.
  bool closed_form_patch(int patch, const Eigen::Vector3d& p, SurfacePoint& out) const;
  bool closed_form_curve(int curve, const Eigen::Vector3d& p, SurfacePoint& out) const;
  // CAD answers; false when Gmsh fails or answers nothing usable.
  bool cad_patch(int tag, const Eigen::Vector3d& p, SurfacePoint& out) const;
  bool cad_curve(int curve, const Eigen::Vector3d& p, SurfacePoint& out) const;

  const ModelMesh& mm_;
  std::vector<Eigen::Vector3d> reference_points_;  // input positions, for the fallback
  std::vector<char> patch_cad_, curve_cad_;
  std::vector<int> patch_sign_;
  std::vector<std::pair<double, double>> curve_bounds_;  // t range per curve
  // Planes, cylinders, tori, straight lines and circles (Gmsh types "Plane",
  // "Cylinder", "Torus", "Line", "Circle"), fitted from CAD answers and verified on
  // the entity's nodes, are answered in closed form without Gmsh or the lock
  // (the full plane, cylinder and circle; lines are clamped to their ends).
  struct Plane {
    bool on = false;
    Eigen::Vector3d p0, n;  // a point and the CAD unit normal (before the sign)
  };
  struct Line {
    bool on = false;
    Eigen::Vector3d a, b;  // the ends at t0 and t1
  };
  struct Cylinder {
    bool on = false;
    Eigen::Vector3d c, a;  // a point of the axis, the unit axis
    double r = 0;
    double radial_sign = 1;  // CAD normal = radial_sign * radial direction
  };
  struct Torus {
    bool on = false;
    Eigen::Vector3d c, a;  // centre, unit axis
    double R = 0, r = 0;   // radius of the tube's centre circle, tube radius
    double radial_sign = 1;  // CAD normal = radial_sign * (x - tube centre) / r
  };
  struct Circle {
    bool on = false;
    Eigen::Vector3d c, m;  // centre, unit normal of its plane
    double r = 0;
    double tangent_sign = 1;  // CAD tangent = tangent_sign * m x radial
  };
  // Construction steps, in this order; `verts` are the nodes known to lie on
  // the entity, `tol` the on-entity tolerance (length).
  void read_curve_bounds();
  void probe_patch(int patch, const std::vector<int>& verts, const std::vector<int>& quads, double tol);
  void probe_curve(int curve, const std::vector<int>& verts, double tol);
  void fit_patch(int patch, const std::vector<int>& verts, double tol);
  void fit_cylinder(int patch, const std::vector<int>& samples, const std::vector<SurfacePoint>& at, double tol);
  Torus fit_torus(int tag, const std::vector<int>& samples, const std::vector<SurfacePoint>& at,
                  double tol) const;
  void fit_line(int curve, const std::vector<int>& verts, double tol);
  void fit_circle(int curve, const std::vector<int>& verts, double tol);
  std::vector<Plane> planes_;
  std::vector<Line> lines_;
  std::vector<Cylinder> cylinders_;
  std::vector<Torus> tori_;
  std::vector<Circle> circles_;
  std::unique_ptr<ReferenceSurface> fallback_;
  Inner inner_{*this};
  mutable std::atomic<long> queries_{0};
  mutable std::atomic<long long> nanoseconds_{0};
};

}  // namespace hexframe::gmsh

#include "hexframe_gmsh/cad_surface.h"

#include <gmsh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "hexframe_gmsh/gmsh_call.h"

namespace hexframe::gmsh {

namespace {

constexpr double kOnEntityTol = 1e-6;  // relative to the diagonal
constexpr int kSamples = 4;            // nodes tried per entity
constexpr int kSignSamples = 8;        // quads voting per patch

// Counts one CAD query and its duration.
class QueryClock {
 public:
  QueryClock(std::atomic<long>& n, std::atomic<long long>& ns)
      : n_(n), ns_(ns), t0_(std::chrono::steady_clock::now()) {}
  ~QueryClock() {
    ++n_;
    ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::atomic<long>& n_;
  std::atomic<long long>& ns_;
  std::chrono::steady_clock::time_point t0_;
};

Eigen::Vector3d vec(const std::vector<double>& a, std::size_t i = 0) {
  return {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
}

// Up to `n` elements of `items`, evenly spaced.
std::vector<int> spread(const std::vector<int>& items, int n) {
  std::vector<int> out;
  const int m = static_cast<int>(items.size());
  if (m <= n) return items;
  for (int i = 0; i < n; ++i) out.push_back(items[static_cast<std::size_t>(i) * m / n]);
  return out;
}

// The circle through A, B, C: false when they are (nearly) collinear.
bool circumcircle(const Eigen::Vector3d& A, const Eigen::Vector3d& B, const Eigen::Vector3d& C,
                  double tol, Eigen::Vector3d& centre, Eigen::Vector3d& normal, double& radius) {
  const Eigen::Vector3d ab = B - A, ac = C - A, m = ab.cross(ac);
  if (!(m.norm() > tol * tol)) return false;
  centre = A + (m.cross(ab) * ac.squaredNorm() + ac.cross(m) * ab.squaredNorm()) / (2 * m.squaredNorm());
  normal = m.normalized();
  radius = (A - centre).norm();
  return true;
}

// A CAD answer that lies on the node it was asked for, with a usable direction.
bool answers(const SurfacePoint& sp, const Eigen::Vector3d& p, double tol) {
  return sp.point.allFinite() && (sp.point - p).norm() <= tol && sp.direction.allFinite() &&
         sp.direction.norm() > 0.5;
}

// The Gmsh type of an entity ("Plane", "Line", ...), empty when Gmsh fails.
std::string type_of(int dim, int tag) {
  std::string type;
  try {
    gmsh_call("getType", [&] { ::gmsh::model::getType(dim, tag, type); });
  } catch (const Error&) {
  }
  return type;
}

// Nodes known to lie on each patch/curve: their own nodes, and the vertices
// of the boundary quads of each patch (up to kSamples of them); the boundary
// quads of each patch.
struct EntityNodes {
  std::vector<std::vector<int>> patch_verts, curve_verts, patch_quads;
};

EntityNodes entity_nodes(const ModelMesh& mm) {
  const BoundaryClasses& bc = mm.classes;
  EntityNodes out;
  out.patch_verts.resize(bc.npatches);
  out.curve_verts.resize(bc.ncurves);
  out.patch_quads.resize(bc.npatches);
  for (int v = 0; v < mm.mesh.nverts(); ++v) {
    const EntityRef e = mm.entity[v];
    if (e.dim == 2 && bc.vert_entity[v] >= 0) out.patch_verts[bc.vert_entity[v]].push_back(v);
    if (e.dim == 1 && bc.vert_entity[v] >= 0) out.curve_verts[bc.vert_entity[v]].push_back(v);
  }
  for (int q = 0; q < mm.topo.nboundary(); ++q) {
    const int patch = bc.quad_patch[q];
    if (patch < 0) continue;
    out.patch_quads[patch].push_back(q);
    if (out.patch_verts[patch].size() < static_cast<std::size_t>(kSamples))
      for (int v : mm.topo.boundary[q].verts) out.patch_verts[patch].push_back(v);
  }
  return out;
}

}  // namespace

bool CadSurface::cad_patch(int tag, const Eigen::Vector3d& p, SurfacePoint& sp) const {
  const QueryClock clock(queries_, nanoseconds_);
  std::vector<double> closest, uv_bad, uv, normal;
  try {
    std::lock_guard<std::mutex> lock(gmsh_mutex());
    gmsh_call("getClosestPoint", [&] {
      ::gmsh::model::getClosestPoint(2, tag, {p.x(), p.y(), p.z()}, closest, uv_bad);
    });
    if (closest.size() < 3) return false;
    // Throws for points outside the face's parametric bounds.
    gmsh_call("getParametrization",
              [&] { ::gmsh::model::getParametrization(2, tag, closest, uv); });
    if (uv.size() < 2) return false;
    gmsh_call("getNormal", [&] { ::gmsh::model::getNormal(tag, uv, normal); });
  } catch (const Error&) {
    return false;
  }
  sp.point = vec(closest);
  sp.direction = normal.size() >= 3 ? vec(normal) : Eigen::Vector3d::Zero();
  const double len = sp.direction.norm();
  if (!(len > 0) || !std::isfinite(len) || !sp.point.allFinite()) return false;
  sp.direction /= len;
  return true;
}

bool CadSurface::cad_curve(int curve, const Eigen::Vector3d& p, SurfacePoint& sp) const {
  const int tag = mm_.curve_tag[curve];
  const QueryClock clock(queries_, nanoseconds_);
  std::vector<double> closest, t_bad, t, d, value;
  try {
    std::lock_guard<std::mutex> lock(gmsh_mutex());
    gmsh_call("getClosestPoint", [&] {
      ::gmsh::model::getClosestPoint(1, tag, {p.x(), p.y(), p.z()}, closest, t_bad);
    });
    if (closest.size() < 3) return false;
    // 4.8.4's getClosestPoint returns t = 0 on OCC lines; ask for t.
    gmsh_call("getParametrization",
              [&] { ::gmsh::model::getParametrization(1, tag, closest, t); });
    if (t.empty()) return false;
    const auto& [t0, t1] = curve_bounds_[curve];
    if (t0 < t1 && (t[0] < t0 || t[0] > t1)) {  // past an end: the end point
      t[0] = std::clamp(t[0], t0, t1);
      gmsh_call("getValue", [&] { ::gmsh::model::getValue(1, tag, t, value); });
      if (value.size() >= 3) closest = value;
    }
    gmsh_call("getDerivative", [&] { ::gmsh::model::getDerivative(1, tag, t, d); });
  } catch (const Error&) {
    return false;
  }
  sp.point = vec(closest);
  sp.direction = d.size() >= 3 ? vec(d) : Eigen::Vector3d::Zero();
  const double len = sp.direction.norm();
  if (!(len > 0) || !std::isfinite(len) || !sp.point.allFinite()) return false;
  sp.direction /= len;
  return true;
}

// A torus's tube centres x + s r n (r = 1 / |a principal curvature|, s = +-1)
// lie on one circle, its centre circle. Both curvatures of the first sample
// and both signs are tried; a fit is kept only when every sample's tube
// centre is on that circle and every sample node on the torus with the CAD's
// normal, within tol.
CadSurface::Torus CadSurface::fit_torus(int tag, const std::vector<int>& samples,
                                        const std::vector<SurfacePoint>& at, double tol) const {
  const std::size_t m = at.size();
  if (m < 3) return {};
  std::vector<double> uv, kmax, kmin, dmax, dmin;
  try {
    std::lock_guard<std::mutex> lock(gmsh_mutex());
    gmsh_call("getParametrization", [&] {
      ::gmsh::model::getParametrization(2, tag, {at[0].point.x(), at[0].point.y(), at[0].point.z()}, uv);
    });
    if (uv.size() < 2) return {};
    gmsh_call("getPrincipalCurvatures",
              [&] { ::gmsh::model::getPrincipalCurvatures(tag, uv, kmax, kmin, dmax, dmin); });
  } catch (const Error&) {
    return {};
  }
  if (kmax.empty() || kmin.empty()) return {};
  for (double k : {kmax[0], kmin[0]}) {
    if (!(std::abs(k) > 0) || !std::isfinite(k)) continue;
    for (double s : {1.0, -1.0}) {
      Torus t;
      t.r = 1 / std::abs(k);
      auto tube_centre = [&](std::size_t i) { return Eigen::Vector3d(at[i].point + s * t.r * at[i].direction); };
      if (!circumcircle(tube_centre(0), tube_centre(m / 3), tube_centre(2 * m / 3), tol, t.c, t.a, t.R)) continue;
      t.radial_sign = -s;  // x - tube centre = -s r n
      bool fits = true;
      for (std::size_t i = 0; i < m && fits; ++i) {
        const Eigen::Vector3d w = tube_centre(i) - t.c;
        fits = std::abs(t.a.dot(w)) <= tol && std::abs((w - t.a * t.a.dot(w)).norm() - t.R) <= tol;
        const Eigen::Vector3d x = mm_.mesh.points[samples[i]];
        const Eigen::Vector3d wx = x - t.c, wp = wx - t.a * t.a.dot(wx);
        if (!fits || !(wp.norm() > tol)) break;
        const Eigen::Vector3d d = x - (t.c + t.R * wp.normalized());
        fits = std::abs(d.norm() - t.r) <= tol && d.norm() > tol &&
               t.radial_sign * at[i].direction.dot(d.normalized()) > 1 - 1e-9;
      }
      if (fits) {
        t.on = true;
        return t;
      }
    }
  }
  return {};
}

CadSurface::CadSurface(const ModelMesh& mm, int threads) : mm_(mm), reference_points_(mm.mesh.points) {
  const BoundaryClasses& bc = mm.classes;
  const double tol = kOnEntityTol * std::max(mm.diagonal, 1e-300);
  patch_cad_.assign(bc.npatches, 1);
  curve_cad_.assign(bc.ncurves, 1);
  patch_sign_.assign(bc.npatches, 1);
  read_curve_bounds();
  const EntityNodes nodes = entity_nodes(mm);
  for (int patch = 0; patch < bc.npatches; ++patch)
    probe_patch(patch, nodes.patch_verts[patch], nodes.patch_quads[patch], tol);
  for (int curve = 0; curve < bc.ncurves; ++curve) probe_curve(curve, nodes.curve_verts[curve], tol);

  // Closed forms, kept only when every sampled node agrees with them.
  planes_.assign(bc.npatches, Plane{});
  lines_.assign(bc.ncurves, Line{});
  cylinders_.assign(bc.npatches, Cylinder{});
  tori_.assign(bc.npatches, Torus{});
  circles_.assign(bc.ncurves, Circle{});
  for (int patch = 0; patch < bc.npatches; ++patch) fit_patch(patch, nodes.patch_verts[patch], tol);
  for (int curve = 0; curve < bc.ncurves; ++curve) fit_line(curve, nodes.curve_verts[curve], tol);
  for (int curve = 0; curve < bc.ncurves; ++curve) fit_circle(curve, nodes.curve_verts[curve], tol);

  // Always built: it answers mesh-only entities, and CAD queries that fail
  // (a point past the edge of a trimmed face) retry from its answer.
  fallback_ = make_mesh_surface(mm.mesh, reference_points_, mm.topo, mm.classes, threads);
}

void CadSurface::read_curve_bounds() {
  curve_bounds_.assign(mm_.classes.ncurves, {0.0, 0.0});
  for (int curve = 0; curve < mm_.classes.ncurves; ++curve) {
    std::vector<double> lo, hi;
    try {
      gmsh_call("getParametrizationBounds", [&] {
        ::gmsh::model::getParametrizationBounds(1, mm_.curve_tag[curve], lo, hi);
      });
    } catch (const Error&) {
    }
    if (lo.size() == 1 && hi.size() == 1) curve_bounds_[curve] = {lo[0], hi[0]};
  }
}

void CadSurface::probe_patch(int patch, const std::vector<int>& verts, const std::vector<int>& quads,
                             double tol) {
  const int tag = mm_.patch_tag[patch];
  if (tag < 0 || verts.empty()) {
    patch_cad_[patch] = 0;
    return;
  }
  for (int v : spread(verts, kSamples)) {
    SurfacePoint sp;
    if (!cad_patch(tag, mm_.mesh.points[v], sp) || !answers(sp, mm_.mesh.points[v], tol)) {
      patch_cad_[patch] = 0;
      return;
    }
  }
  // Outward sign: vote with the boundary quads' outward normals.
  double vote = 0;
  for (int q : spread(quads, kSignSamples)) {
    const auto& qv = mm_.topo.boundary[q].verts;
    const auto& P = mm_.mesh.points;
    const Eigen::Vector3d n = (P[qv[2]] - P[qv[0]]).cross(P[qv[3]] - P[qv[1]]);
    const Eigen::Vector3d c = (P[qv[0]] + P[qv[1]] + P[qv[2]] + P[qv[3]]) / 4.0;
    SurfacePoint sp;
    if (cad_patch(tag, c, sp)) vote += n.normalized().dot(sp.direction);
  }
  patch_sign_[patch] = vote < 0 ? -1 : 1;
}

void CadSurface::probe_curve(int curve, const std::vector<int>& verts, double tol) {
  if (verts.empty()) {
    curve_cad_[curve] = 0;
    return;
  }
  for (int v : spread(verts, kSamples)) {
    SurfacePoint sp;
    if (!cad_curve(curve, mm_.mesh.points[v], sp) || !answers(sp, mm_.mesh.points[v], tol)) {
      curve_cad_[curve] = 0;
      return;
    }
  }
}

void CadSurface::fit_patch(int patch, const std::vector<int>& verts, double tol) {
  if (!patch_cad_[patch]) return;
  const std::string type = type_of(2, mm_.patch_tag[patch]);
  if (type != "Plane" && type != "Cylinder" && type != "Torus") return;
  const std::vector<int> samples = spread(verts, 64);
  std::vector<SurfacePoint> answers_at;  // CAD answers at the samples
  for (int v : samples) {
    SurfacePoint sp;
    if (!cad_patch(mm_.patch_tag[patch], mm_.mesh.points[v], sp)) break;
    answers_at.push_back(sp);
  }
  if (answers_at.size() != samples.size()) return;
  const SurfacePoint& first = answers_at[0];
  if (type == "Plane") {
    bool flat = true;
    for (std::size_t i = 0; i < samples.size(); ++i)
      flat = flat && std::abs(first.direction.dot(mm_.mesh.points[samples[i]] - first.point)) <= tol &&
             answers_at[i].direction.dot(first.direction) > 1 - 1e-12;
    if (flat) planes_[patch] = {true, first.point, first.direction};
  } else if (type == "Torus") {
    tori_[patch] = fit_torus(mm_.patch_tag[patch], samples, answers_at, tol);
  } else {
    fit_cylinder(patch, samples, answers_at, tol);
  }
}

// Cylinder: the axis is along n0 x ni, and the normal lines meet on it.
void CadSurface::fit_cylinder(int patch, const std::vector<int>& samples, const std::vector<SurfacePoint>& at,
                              double tol) {
  const SurfacePoint& first = at[0];
  std::size_t other = 0;
  for (std::size_t i = 1; i < at.size() && !other; ++i)
    if (first.direction.cross(at[i].direction).norm() > 0.1) other = i;
  if (!other) return;
  const Eigen::Vector3d n0 = first.direction, ni = at[other].direction;
  Cylinder cyl;
  cyl.a = n0.cross(ni).normalized();
  const Eigen::Vector3d w = first.point - at[other].point;
  const double b = n0.dot(ni), d = n0.dot(w), e = ni.dot(w);
  const double s0 = (b * e - d) / (1 - b * b);
  cyl.c = first.point + s0 * n0;
  auto radial = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d r = x - cyl.c;
    return Eigen::Vector3d(r - cyl.a * cyl.a.dot(r));
  };
  cyl.r = radial(first.point).norm();
  if (!(cyl.r > tol)) return;
  cyl.radial_sign = n0.dot(radial(first.point)) >= 0 ? 1.0 : -1.0;
  bool fits = true;
  for (std::size_t i = 0; i < samples.size() && fits; ++i) {
    const Eigen::Vector3d rx = radial(mm_.mesh.points[samples[i]]);
    fits = std::abs(rx.norm() - cyl.r) <= tol &&
           cyl.radial_sign * at[i].direction.dot(rx.normalized()) > 1 - 1e-9;
  }
  cyl.on = fits;
  cylinders_[patch] = cyl;
}

void CadSurface::fit_line(int curve, const std::vector<int>& verts, double tol) {
  const auto [t0, t1] = curve_bounds_[curve];
  if (!curve_cad_[curve] || !(t0 < t1) || type_of(1, mm_.curve_tag[curve]) != "Line") return;
  std::vector<double> ends;
  try {
    gmsh_call("getValue", [&] { ::gmsh::model::getValue(1, mm_.curve_tag[curve], {t0, t1}, ends); });
  } catch (const Error&) {
    return;
  }
  if (ends.size() != 6) return;
  Line line{true, vec(ends, 0), vec(ends, 1)};
  if (!((line.b - line.a).norm() > tol)) return;
  const Eigen::Vector3d d = (line.b - line.a).normalized();
  for (int v : spread(verts, 64)) {
    const Eigen::Vector3d r = mm_.mesh.points[v] - line.a;
    line.on = line.on && (r - r.dot(d) * d).norm() <= tol;
  }
  lines_[curve] = line;
}

void CadSurface::fit_circle(int curve, const std::vector<int>& verts, double tol) {
  const auto [t0, t1] = curve_bounds_[curve];
  if (!curve_cad_[curve] || !(t0 < t1) || type_of(1, mm_.curve_tag[curve]) != "Circle") return;
  const int tag = mm_.curve_tag[curve];
  const double tm = t0 + (t1 - t0) / 3, tn = t0 + 2 * (t1 - t0) / 3;
  std::vector<double> pts, der;
  try {
    gmsh_call("getValue", [&] { ::gmsh::model::getValue(1, tag, {t0, tm, tn}, pts); });
    gmsh_call("getDerivative", [&] { ::gmsh::model::getDerivative(1, tag, {tm}, der); });
  } catch (const Error&) {
    return;
  }
  if (pts.size() != 9 || der.size() != 3) return;
  Circle circle;
  if (!circumcircle(vec(pts, 0), vec(pts, 1), vec(pts, 2), tol, circle.c, circle.m, circle.r)) return;
  const Eigen::Vector3d u = (vec(pts, 1) - circle.c).normalized();
  circle.tangent_sign = vec(der).dot(circle.m.cross(u)) >= 0 ? 1.0 : -1.0;
  bool fits = circle.r > tol;
  for (int v : spread(verts, 64)) {
    const Eigen::Vector3d w = mm_.mesh.points[v] - circle.c;
    const Eigen::Vector3d wp = w - circle.m * circle.m.dot(w);
    fits = fits && std::abs(circle.m.dot(w)) <= tol && std::abs(wp.norm() - circle.r) <= tol;
  }
  circle.on = fits;
  circles_[curve] = circle;
}

int CadSurface::n_mesh_only_patches() const {
  return static_cast<int>(std::count(patch_cad_.begin(), patch_cad_.end(), 0));
}
int CadSurface::n_mesh_only_curves() const {
  return static_cast<int>(std::count(curve_cad_.begin(), curve_cad_.end(), 0));
}
int CadSurface::n_closed_form_patches() const {
  int n = 0;
  for (std::size_t i = 0; i < planes_.size(); ++i) n += planes_[i].on || cylinders_[i].on || tori_[i].on;
  return n;
}
int CadSurface::n_closed_form_curves() const {
  int n = 0;
  for (std::size_t i = 0; i < lines_.size(); ++i) n += lines_[i].on || circles_[i].on;
  return n;
}
bool CadSurface::any_cad() const {
  return std::count(patch_cad_.begin(), patch_cad_.end(), 1) +
             std::count(curve_cad_.begin(), curve_cad_.end(), 1) > 0;
}

bool CadSurface::closed_form_patch(int patch, const Eigen::Vector3d& p, SurfacePoint& out) const {
  if (planes_[patch].on) {
    const Plane& pl = planes_[patch];
    out = {p - pl.n * pl.n.dot(p - pl.p0), pl.n * patch_sign_[patch]};
    return true;
  }
  if (cylinders_[patch].on) {
    const Cylinder& cyl = cylinders_[patch];
    const Eigen::Vector3d w = p - cyl.c;
    const double along = cyl.a.dot(w);
    const Eigen::Vector3d radial = w - cyl.a * along;
    const double len = radial.norm();
    if (len > 1e-9 * cyl.r) {
      const Eigen::Vector3d u = radial / len;
      out = {cyl.c + cyl.a * along + cyl.r * u, u * (cyl.radial_sign * patch_sign_[patch])};
      return true;
    }
  }
  if (tori_[patch].on) {
    const Torus& t = tori_[patch];
    const Eigen::Vector3d w = p - t.c, wp = w - t.a * t.a.dot(w);
    const double len = wp.norm();
    if (len > 1e-9 * t.R) {
      const Eigen::Vector3d q = t.c + t.R * (wp / len), d = p - q;
      const double dl = d.norm();
      if (dl > 1e-9 * t.r) {
        const Eigen::Vector3d u = d / dl;
        out = {q + t.r * u, u * (t.radial_sign * patch_sign_[patch])};
        return true;
      }
    }
  }
  return false;
}

bool CadSurface::closed_form_curve(int curve, const Eigen::Vector3d& p, SurfacePoint& out) const {
  if (circles_[curve].on) {
    const Circle& ci = circles_[curve];
    const Eigen::Vector3d w = p - ci.c;
    const Eigen::Vector3d wp = w - ci.m * ci.m.dot(w);
    const double len = wp.norm();
    if (len > 1e-9 * ci.r) {
      const Eigen::Vector3d u = wp / len;
      out = {ci.c + ci.r * u, ci.m.cross(u) * ci.tangent_sign};
      return true;
    }
  }
  if (lines_[curve].on) {
    const Line& l = lines_[curve];
    const Eigen::Vector3d ab = l.b - l.a;
    const double t = std::clamp((p - l.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    out = {l.a + t * ab, ab.normalized()};
    return true;
  }
  return false;
}

SurfacePoint CadSurface::closest_on_patch(int patch, const Eigen::Vector3d& p) const {
  if (patch < 0 || patch >= static_cast<int>(patch_cad_.size()))
    throw Error("gmsh: closest_on_patch: no patch " + std::to_string(patch));
  if (!patch_cad_[patch]) return fallback_->closest_on_patch(patch, p);
  SurfacePoint closed;
  if (closed_form_patch(patch, p, closed)) return closed;
  SurfacePoint sp;
  if (!cad_patch(mm_.patch_tag[patch], p, sp)) {
    // Past the face's bounds: retry from the mesh reference's answer, which
    // lies on the patch.
    const SurfacePoint mesh_sp = fallback_->closest_on_patch(patch, p);
    if (!cad_patch(mm_.patch_tag[patch], mesh_sp.point, sp)) return mesh_sp;
  }
  sp.direction *= patch_sign_[patch];
  return sp;
}

SurfacePoint CadSurface::closest_on_curve(int curve, const Eigen::Vector3d& p) const {
  if (curve < 0 || curve >= static_cast<int>(curve_cad_.size()))
    throw Error("gmsh: closest_on_curve: no curve " + std::to_string(curve));
  if (!curve_cad_[curve]) return fallback_->closest_on_curve(curve, p);
  SurfacePoint closed;
  if (closed_form_curve(curve, p, closed)) return closed;
  SurfacePoint sp;
  if (!cad_curve(curve, p, sp)) return fallback_->closest_on_curve(curve, p);
  return sp;
}

SurfacePoint CadSurface::Inner::closest_on_patch(int patch, const Eigen::Vector3d& p) const {
  if (patch < 0 || patch >= static_cast<int>(cad_.patch_cad_.size()))
    throw Error("gmsh: closest_on_patch: no patch " + std::to_string(patch));
  SurfacePoint closed;
  if (cad_.patch_cad_[patch] && cad_.closed_form_patch(patch, p, closed)) return closed;
  return cad_.fallback_->closest_on_patch(patch, p);
}

SurfacePoint CadSurface::Inner::closest_on_curve(int curve, const Eigen::Vector3d& p) const {
  if (curve < 0 || curve >= static_cast<int>(cad_.curve_cad_.size()))
    throw Error("gmsh: closest_on_curve: no curve " + std::to_string(curve));
  SurfacePoint closed;
  if (cad_.curve_cad_[curve] && cad_.closed_form_curve(curve, p, closed)) return closed;
  return cad_.fallback_->closest_on_curve(curve, p);
}

}  // namespace hexframe::gmsh

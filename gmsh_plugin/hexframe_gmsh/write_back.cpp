#include "hexframe_gmsh/write_back.h"

#include <gmsh.h>

#include <algorithm>
#include <array>
#include <limits>
#include <map>

#include "hexframe/analysis/quality.h"

#include "hexframe_gmsh/gmsh_call.h"

namespace hexframe::gmsh {

namespace {

Eigen::Vector3d affine(const std::array<double, 16>& t, const Eigen::Vector3d& p) {
  return {t[0] * p.x() + t[1] * p.y() + t[2] * p.z() + t[3],
          t[4] * p.x() + t[5] * p.y() + t[6] * p.z() + t[7],
          t[8] * p.x() + t[9] * p.y() + t[10] * p.z() + t[11]};
}

Eigen::Vector3d vec3(const std::vector<double>& a, std::size_t i) {
  return {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
}

std::vector<double> flat(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& verts) {
  std::vector<double> out;
  out.reserve(3 * verts.size());
  for (int v : verts) out.insert(out.end(), {points[v].x(), points[v].y(), points[v].z()});
  return out;
}

// Which (dim, tag) entities the CAD answers for.
class CadEntities {
 public:
  CadEntities(const ModelMesh& mm, const CadSurface& cad) {
    for (int p = 0; p < static_cast<int>(mm.patch_tag.size()); ++p)
      if (mm.patch_tag[p] >= 0) {
        surface_[mm.patch_tag[p]] = cad.patch_has_cad(p);
        patch_id_[mm.patch_tag[p]] = p;
      }
    for (int c = 0; c < static_cast<int>(mm.curve_tag.size()); ++c) {
      curve_[mm.curve_tag[c]] = cad.curve_has_cad(c);
      curve_id_[mm.curve_tag[c]] = c;
    }
    any_ = cad.any_cad();
  }
  bool has(const EntityRef& e) const {
    if (e.dim == 2) return find(surface_, e.tag);
    if (e.dim == 1) return find(curve_, e.tag);
    if (e.dim == 0) return any_;  // a model point of a CAD model
    return false;
  }

 private:
  static bool find(const std::map<int, bool>& m, int tag) {
    auto it = m.find(tag);
    return it != m.end() && it->second;
  }
  std::map<int, bool> surface_, curve_;
  std::map<int, int> patch_id_, curve_id_;

 public:
  // Dense patch (dim 2) or curve (dim 1) id of a Gmsh entity.
  int id(const EntityRef& e) const {
    const auto& m = e.dim == 2 ? patch_id_ : curve_id_;
    auto it = m.find(e.tag);
    return it == m.end() ? -1 : it->second;
  }
  bool any_ = false;
};

// The stored parametric coordinates of the vertices of `verts` that have
// them (todo, uv: np per vertex), the others in `rest`, and the entity's
// parametric bounds; ok false when Gmsh answers with the wrong sizes.
struct StoredStart {
  bool ok = false;
  std::vector<int> todo, rest;
  std::vector<double> uv, lo, hi;
};

StoredStart stored_start(const ModelMesh& mm, const EntityRef& e, const std::vector<int>& verts) {
  const int np = e.dim;
  StoredStart s;
  std::vector<std::size_t> tags;
  std::vector<double> coord, stored;
  gmsh_call("getNodes", [&] {
    ::gmsh::model::mesh::getNodes(tags, coord, stored, e.dim, e.tag, false, true);
  });
  gmsh_call("getParametrizationBounds",
            [&] { ::gmsh::model::getParametrizationBounds(e.dim, e.tag, s.lo, s.hi); });
  if (stored.size() != tags.size() * np || s.lo.size() != static_cast<std::size_t>(np) ||
      s.hi.size() != static_cast<std::size_t>(np))
    return s;
  std::map<std::size_t, std::size_t> index;
  for (std::size_t i = 0; i < tags.size(); ++i) index[tags[i]] = i;
  for (int v : verts) {
    auto it = index.find(mm.node_tags[v]);
    if (it == index.end()) {
      s.rest.push_back(v);
      continue;
    }
    s.todo.push_back(v);
    s.uv.insert(s.uv.end(), stored.begin() + np * it->second, stored.begin() + np * (it->second + 1));
  }
  s.ok = true;
  return s;
}

// Whether the entity's parametrization closes on itself in each parameter
// (a full cylinder or torus in u, a sphere's longitude): S at the lower
// bound equals S at the upper one, at three values of the other parameter.
std::array<bool, 2> closed_parameters(const EntityRef& e, const std::vector<double>& lo,
                                      const std::vector<double>& hi, double tol) {
  std::array<bool, 2> closed = {false, false};
  if (e.dim != 2) return closed;
  for (int k = 0; k < 2; ++k) {
    std::vector<double> uv;
    for (double f : {0.2, 0.5, 0.8}) {
      const double other = lo[1 - k] + f * (hi[1 - k] - lo[1 - k]);
      for (double t : {lo[k], hi[k]}) {
        uv.push_back(k == 0 ? t : other);
        uv.push_back(k == 0 ? other : t);
      }
    }
    std::vector<double> value;
    gmsh_call("getValue", [&] { ::gmsh::model::getValue(2, e.tag, uv, value); });
    if (value.size() != 18) continue;
    closed[k] = true;
    for (std::size_t i = 0; i < 6; i += 2) closed[k] = closed[k] && (vec3(value, i) - vec3(value, i + 1)).norm() <= tol;
  }
  return closed;
}

// The derivatives of S at one vertex's parameters: d[k] = dS/du_k and
// dd = the second derivatives (uu, vv, uv; curves: uu).
struct Derivatives {
  Eigen::Vector3d d[2];
  Eigen::Vector3d dd[3];
};

// One Newton step on f(u) = |p - S(u)|^2 / 2 in the np parameters, for the
// residual r = p - S(u), taken inside the parametric box [lo, hi]: the
// Hessian J'J - r.S'' where it is positive definite (it converges in a few
// steps even when the point is far from the surface compared with its
// radius of curvature, where Gauss-Newton crawls), J'J elsewhere. A
// parameter at its bound whose descent direction points out of the box is
// held there and the step is solved in the other (a projected Newton), so
// that a point whose closest point lies on the face's edge converges to it;
// on a closed parameter it is carried across instead (`wraps` times at
// most). Updates `uv`; returns the move of S, to first order.
double box_newton_step(int np, const Eigen::Vector3d& r, const Derivatives& g,
                       const std::vector<double>& lo, const std::vector<double>& hi,
                       const std::array<bool, 2>& closed, int& wraps, double* uv) {
  // A curve (np 1) uses the top-left entries only.
  Eigen::Matrix2d gn = Eigen::Matrix2d::Identity();
  Eigen::Vector2d grad = Eigen::Vector2d::Zero();
  for (int k = 0; k < np; ++k) {
    grad[k] = g.d[k].dot(r);
    for (int l = 0; l < np; ++l) gn(k, l) = g.d[k].dot(g.d[l]);
  }
  Eigen::Matrix2d h = gn;
  h(0, 0) -= r.dot(g.dd[0]);
  if (np == 2) {
    h(1, 1) -= r.dot(g.dd[1]);
    h(0, 1) -= r.dot(g.dd[2]);
    h(1, 0) = h(0, 1);
  }
  const bool newton = h(0, 0) > 0 && h.determinant() > 1e-300;
  const Eigen::Matrix2d& m = newton ? h : gn;
  Eigen::Vector2d delta = Eigen::Vector2d::Zero();
  if (np == 1) {
    if (m(0, 0) > 0) delta[0] = grad[0] / m(0, 0);
  } else if (m.determinant() > 1e-300) {
    delta = m.inverse() * grad;
  }
  bool held[2] = {false, false};
  for (int k = 0; k < np; ++k) {
    held[k] = (uv[k] <= lo[k] && grad[k] < 0) || (uv[k] >= hi[k] && grad[k] > 0);
    if (held[k] && closed[k] && wraps > 0) {
      // The same point, seen from the other side of the seam.
      --wraps;
      uv[k] = uv[k] <= lo[k] ? hi[k] : lo[k];
      return std::numeric_limits<double>::infinity();
    }
  }
  if (np == 2 && held[0] != held[1]) {
    const int k = held[0] ? 1 : 0;
    delta = Eigen::Vector2d::Zero();
    if (m(k, k) > 0) delta[k] = grad[k] / m(k, k);
  } else if (held[0] || held[1]) {
    delta = Eigen::Vector2d::Zero();
  }
  Eigen::Vector3d move = Eigen::Vector3d::Zero();
  for (int k = 0; k < np; ++k) {
    const double t = std::clamp(uv[k] + delta[k], lo[k], hi[k]);
    move += g.d[k] * (t - uv[k]);
    uv[k] = t;
  }
  return move.norm();
}

// Snapping warm-started from the nodes' stored parametric coordinates (the
// input mesh's, which Gmsh keeps until setNode): box-projected Newton steps
// on |S(u) - p|^2 for every vertex of `verts` at once, one getValue,
// getDerivative and getSecondDerivative call per step, instead of a Gmsh
// projection per node (getClosestPoint costs 0.1 ms to 50 ms a node on
// B-spline faces). A step that does not bring the point closer is halved.
// A vertex is done when its move falls below 1e-12 of the diagonal; the
// done ones are appended to `out`, the others returned for the caller's
// projection. Done on the edge of the parametric box is a right answer:
// that is where the face's closest point is (Gmsh 4.8.4's getClosestPoint
// wraps u by a trimmed face's range there and answers from the far side).
std::vector<int> snap_from_stored(const ModelMesh& mm, const EntityRef& e,
                                  const std::vector<int>& verts,
                                  std::vector<Eigen::Vector3d>& points,
                                  std::vector<NodeUpdate>& out) {
  const int np = e.dim;
  StoredStart s = stored_start(mm, e, verts);
  if (!s.ok) return verts;
  const std::vector<int>& todo = s.todo;
  std::vector<double>& uv = s.uv;
  const std::size_t n = todo.size();
  const double tol = 1e-12 * std::max(mm.diagonal, 1e-300);
  const std::array<bool, 2> closed = closed_parameters(e, s.lo, s.hi, 1e-9 * mm.diagonal);
  std::vector<char> done(n, 0);
  std::vector<int> wraps(n, 2);
  std::vector<double> prev_uv = uv, prev_dist(n, std::numeric_limits<double>::infinity());
  std::vector<double> value, der, der2;
  for (int step = 0; step < 24; ++step) {
    gmsh_call("getValue", [&] { ::gmsh::model::getValue(e.dim, e.tag, uv, value); });
    gmsh_call("getDerivative", [&] { ::gmsh::model::getDerivative(e.dim, e.tag, uv, der); });
    gmsh_call("getSecondDerivative", [&] { ::gmsh::model::getSecondDerivative(e.dim, e.tag, uv, der2); });
    const std::size_t nd2 = np == 2 ? 3 : 1;
    if (value.size() != 3 * n || der.size() != 3 * np * n || der2.size() != 3 * nd2 * n) return verts;
    bool all = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (done[i]) continue;
      all = false;
      double* t = &uv[np * i];
      const Eigen::Vector3d r = points[todo[i]] - vec3(value, i);
      if (r.norm() > prev_dist[i]) {  // overshot: halve the step
        for (int k = 0; k < np; ++k) t[k] = 0.5 * (t[k] + prev_uv[np * i + k]);
        continue;
      }
      prev_dist[i] = r.norm();
      std::copy(t, t + np, prev_uv.begin() + np * i);
      Derivatives g;
      for (int k = 0; k < 2; ++k) g.d[k] = k < np ? vec3(der, np * i + k) : Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < 3; ++k) g.dd[k] = k < nd2 ? vec3(der2, nd2 * i + k) : Eigen::Vector3d::Zero();
      if (box_newton_step(np, r, g, s.lo, s.hi, closed, wraps[i], t) <= tol) done[i] = 1;
    }
    if (all) break;
  }
  // The converged vertices get S(uv), computed at the final uv.
  gmsh_call("getValue", [&] { ::gmsh::model::getValue(e.dim, e.tag, uv, value); });
  if (value.size() != 3 * n) return verts;
  std::vector<int> rest = std::move(s.rest);
  for (std::size_t i = 0; i < n; ++i) {
    const int v = todo[i];
    if (!done[i]) {
      rest.push_back(v);
      continue;
    }
    points[v] = vec3(value, i);
    out.push_back({v, points[v], std::vector<double>(uv.begin() + np * i, uv.begin() + np * (i + 1))});
  }
  return rest;
}

// Parametric coordinates (and, when `snap`, the snapped positions) of
// `verts`, all on entity e, in one batch of Gmsh calls.
void parametrize_batch(const EntityRef& e, const std::vector<int>& verts,
                 std::vector<Eigen::Vector3d>& points, bool snap,
                 std::vector<NodeUpdate>& out) {
  const std::vector<double> xyz = flat(points, verts);
  std::vector<double> closest, param, value;
  std::lock_guard<std::mutex> lock(gmsh_mutex());
  if (e.dim == 0) {
    gmsh_call("getValue", [&] { ::gmsh::model::getValue(0, e.tag, {}, value); });
    for (int v : verts) {
      if (snap && value.size() >= 3) points[v] = {value[0], value[1], value[2]};
      out.push_back({v, points[v], {}});
    }
    return;
  }
  // getClosestPoint's parametric output is wrong in 4.8.4 (uv = 0 on
  // surfaces, t = 0 on OCC lines): ask getParametrization at the point.
  std::vector<double> param_bad;
  if (snap)
    gmsh_call("getClosestPoint",
              [&] { ::gmsh::model::getClosestPoint(e.dim, e.tag, xyz, closest, param_bad); });
  gmsh_call("getParametrization",
            [&] { ::gmsh::model::getParametrization(e.dim, e.tag, snap ? closest : xyz, param); });
  if (e.dim == 1) {
    std::vector<double> lo, hi;
    gmsh_call("getParametrizationBounds",
              [&] { ::gmsh::model::getParametrizationBounds(1, e.tag, lo, hi); });
    if (lo.size() == 1 && hi.size() == 1 && lo[0] < hi[0])
      for (double& t : param) t = std::clamp(t, lo[0], hi[0]);
  }
  const std::size_t np = static_cast<std::size_t>(e.dim);
  if (param.size() != np * verts.size())
    throw Error("gmsh: no parametric coordinates for entity (" + std::to_string(e.dim) + ", " +
                std::to_string(e.tag) + ")");
  if (snap) gmsh_call("getValue", [&] { ::gmsh::model::getValue(e.dim, e.tag, param, value); });
  for (std::size_t i = 0; i < verts.size(); ++i) {
    const int v = verts[i];
    if (snap && value.size() == 3 * verts.size())
      points[v] = {value[3 * i], value[3 * i + 1], value[3 * i + 2]};
    out.push_back({v, points[v], std::vector<double>(param.begin() + np * i, param.begin() + np * (i + 1))});
  }
}

// One vertex at a time, through CadSurface's queries (which retry from the
// mesh reference past a face's bounds); a vertex Gmsh cannot parametrize
// keeps its (snapped) position without parametric coordinates.
void parametrize_each(const EntityRef& e, int id, const std::vector<int>& verts,
                      std::vector<Eigen::Vector3d>& points, bool snap, const CadSurface& cad,
                      std::vector<NodeUpdate>& out, int& unparametrized) {
  for (int v : verts) {
    if (snap && id >= 0)
      points[v] = (e.dim == 2 ? cad.closest_on_patch(id, points[v]) : cad.closest_on_curve(id, points[v])).point;
    std::vector<NodeUpdate> one;
    try {
      parametrize_batch(e, {v}, points, snap, one);
    } catch (const Error&) {
      // Past the face's bounds (a closed-form plane answers there too):
      // start again from the mesh reference's point, which is on the patch.
      one.clear();
      if (snap && id >= 0) {
        points[v] = (e.dim == 2 ? cad.mesh_reference().closest_on_patch(id, points[v])
                                : cad.mesh_reference().closest_on_curve(id, points[v])).point;
        try {
          parametrize_batch(e, {v}, points, snap, one);
        } catch (const Error&) {
          one.clear();
        }
      }
      if (one.empty()) {
        ++unparametrized;
        one.assign(1, NodeUpdate{v, points[v], {}});
      }
    }
    out.push_back(one.front());
  }
}

void parametrize(const ModelMesh& mm, const EntityRef& e, const CadEntities& ids,
                 const std::vector<int>& verts_in, std::vector<Eigen::Vector3d>& points, bool snap,
                 const CadSurface& cad, std::vector<NodeUpdate>& out, int& unparametrized) {
  std::vector<int> verts = verts_in;
  // Surfaces only: on curves (few nodes) Gmsh's projection is kept, which
  // also clamps to the curve's ends.
  if (snap && e.dim == 2) {
    try {
      std::lock_guard<std::mutex> lock(gmsh_mutex());
      verts = snap_from_stored(mm, e, verts_in, points, out);
    } catch (const Error&) {
      verts = verts_in;
    }
    if (verts.empty()) return;
  }
  const std::vector<Eigen::Vector3d> before = points;
  std::vector<NodeUpdate> batch;
  try {
    parametrize_batch(e, verts, points, snap, batch);
  } catch (const Error&) {
    for (int v : verts) points[v] = before[v];
    parametrize_each(e, ids.id(e), verts, points, snap, cad, out, unparametrized);
    return;
  }
  out.insert(out.end(), batch.begin(), batch.end());
}

}  // namespace

int follow_periodic_masters(const ModelMesh& mm, std::vector<Eigen::Vector3d>& points) {
  int moved = 0;
  // A master may itself be a slave: a few passes settle chains.
  for (int pass = 0; pass < 4; ++pass) {
    bool changed = false;
    for (const PeriodicLink& link : mm.periodic) {
      const Eigen::Vector3d p = affine(mm.transforms[link.transform], points[link.master]);
      if (p != points[link.slave]) {
        points[link.slave] = p;
        changed = true;
        if (pass == 0) ++moved;
      }
    }
    if (!changed) break;
  }
  return moved;
}

std::vector<NodeUpdate> snap_to_model(const ModelMesh& mm, std::vector<Eigen::Vector3d>& points,
                                      const CadSurface& cad,
                                      const std::vector<Eigen::Vector3d>& input,
                                      int* unparametrized_out) {
  int unparametrized = 0;
  const CadEntities cad_entities(mm, cad);
  const int n = mm.mesh.nverts();
  std::vector<char> is_slave(n, 0);
  for (const PeriodicLink& link : mm.periodic) is_slave[link.slave] = 1;

  std::vector<NodeUpdate> out;
  std::map<std::pair<int, int>, std::vector<int>> by_entity;
  for (int v = 0; v < n; ++v) {
    if (is_slave[v] || points[v] == input[v]) continue;
    const EntityRef e = mm.entity[v];
    if (e.dim >= 0 && e.dim <= 2 && cad_entities.has(e)) {
      by_entity[{e.dim, e.tag}].push_back(v);
    } else {
      out.push_back({v, points[v], {}});
    }
  }
  for (const auto& [key, verts] : by_entity)
    parametrize(mm, {key.first, key.second}, cad_entities, verts, points, true, cad, out, unparametrized);

  if (!mm.periodic.empty()) {
    follow_periodic_masters(mm, points);
    std::map<std::pair<int, int>, std::vector<int>> slaves;
    for (const PeriodicLink& link : mm.periodic) {
      const int s = link.slave;
      if (points[s] == input[s]) continue;
      const EntityRef e = mm.entity[s];
      if (e.dim >= 1 && e.dim <= 2 && cad_entities.has(e)) {
        slaves[{e.dim, e.tag}].push_back(s);
      } else {
        out.push_back({s, points[s], {}});
      }
    }
    for (const auto& [key, verts] : slaves)
      parametrize(mm, {key.first, key.second}, cad_entities, verts, points, false, cad, out,
                  unparametrized);
  }
  if (unparametrized_out) *unparametrized_out = unparametrized;
  return out;
}

void apply_updates(const ModelMesh& mm, const std::vector<NodeUpdate>& updates) {
  std::lock_guard<std::mutex> lock(gmsh_mutex());
  for (const NodeUpdate& u : updates) {
    gmsh_call("setNode", [&] {
      ::gmsh::model::mesh::setNode(mm.node_tags[u.v], {u.xyz.x(), u.xyz.y(), u.xyz.z()}, u.param);
    });
  }
}

std::vector<OffCadNode> keep_off_cad(const ModelMesh& mm, const std::vector<Eigen::Vector3d>& optimized,
                                     std::vector<Eigen::Vector3d>& written,
                                     std::vector<NodeUpdate>& updates, double bound, double floor_sj) {
  const HexMesh& mesh = mm.mesh;
  const HexTopology& topo = mm.topo;
  const int nh = mesh.nhexes(), nv = mesh.nverts();
  std::vector<OffCadNode> out;
  if (!(bound > 0) || nh == 0) return out;
  const std::vector<Eigen::Vector3d> snapped = written;
  std::vector<char> off(nv, 0);
  // Periodic nodes stay on the CAD: a slave follows its master's snapped image.
  std::vector<char> periodic(nv, 0);
  for (const PeriodicLink& link : mm.periodic) periodic[link.slave] = periodic[link.master] = 1;
  std::vector<double> sj_opt(nh);
  for (int h = 0; h < nh; ++h) sj_opt[h] = hex_scaled_jacobian(mesh, optimized, h);
  auto qualifies = [&](int h) {
    const double s = hex_scaled_jacobian(mesh, written, h);
    return (s <= 0 || s < floor_sj) && s < sj_opt[h];
  };
  std::vector<int> check(nh);
  for (int h = 0; h < nh; ++h) check[h] = h;
  std::vector<char> queued(nh, 0);
  while (!check.empty()) {
    std::vector<int> moved;
    for (int h : check) {
      if (!qualifies(h)) continue;
      for (int v : mesh.hexes[h]) {
        if (off[v] || periodic[v] || written[v] == optimized[v]) continue;
        if ((optimized[v] - snapped[v]).norm() > bound) continue;
        written[v] = optimized[v];
        off[v] = 1;
        moved.push_back(v);
      }
    }
    check.clear();
    std::fill(queued.begin(), queued.end(), 0);
    for (int v : moved)
      for (int i = topo.vert_hex_start[v]; i < topo.vert_hex_start[v + 1]; ++i) {
        const int h = topo.vert_hexes[i];
        if (!queued[h]) {
          queued[h] = 1;
          check.push_back(h);
        }
      }
    std::sort(check.begin(), check.end());
  }
  for (NodeUpdate& u : updates)
    if (off[u.v]) u.xyz = written[u.v];
  for (int v = 0; v < nv; ++v)
    if (off[v]) out.push_back({v, (written[v] - snapped[v]).norm()});
  return out;
}

}  // namespace hexframe::gmsh

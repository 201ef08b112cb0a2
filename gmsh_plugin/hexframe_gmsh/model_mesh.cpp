#include "hexframe_gmsh/model_mesh.h"

#include <gmsh.h>

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "hexframe_gmsh/gmsh_call.h"

namespace hexframe::gmsh {

namespace {

constexpr int kHex8 = 5;

// Dense id for a Gmsh tag, created on first use.
int dense_id(std::map<int, int>& ids, std::vector<int>& tags, int tag) {
  auto it = ids.find(tag);
  if (it != ids.end()) return it->second;
  const int id = static_cast<int>(tags.size());
  ids.emplace(tag, id);
  tags.push_back(tag);
  return id;
}

// Surfaces adjacent to a curve (dim 1) or to a point (dim 0, through its curves).
class SurfaceAdjacency {
 public:
  const std::set<int>& of(const EntityRef& e) {
    const long key = static_cast<long>(e.dim) * (1L << 40) + e.tag;
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    std::set<int> out;
    if (e.dim == 1) {
      for (int s : upward(1, e.tag)) out.insert(s);
    } else if (e.dim == 0) {
      for (int c : upward(0, e.tag))
        for (int s : upward(1, c)) out.insert(s);
    } else if (e.dim == 2) {
      out.insert(e.tag);
    }
    return cache_.emplace(key, std::move(out)).first->second;
  }

 private:
  static std::vector<int> upward(int dim, int tag) {
    std::vector<int> up, down;
    gmsh_call("getAdjacencies", [&] { ::gmsh::model::getAdjacencies(dim, tag, up, down); });
    for (int& t : up) t = std::abs(t);
    return up;
  }
  std::unordered_map<long, std::set<int>> cache_;
};

}  // namespace

EntityRef resolve_parent(int dim, int tag) {
  EntityRef e{dim, tag};
  for (int guard = 0; guard < 8; ++guard) {
    int pdim = -1, ptag = -1;
    gmsh_call("getParent", [&] { ::gmsh::model::getParent(e.dim, e.tag, pdim, ptag); });
    if (pdim < 0 || ptag < 0) break;
    e = {pdim, ptag};
  }
  return e;
}

ModelMesh read_model_mesh() {
  require_gmsh_initialized();
  ModelMesh mm;
  HexMesh& mesh = mm.mesh;

  // 1. Hexes per volume entity (hex_tags = resolved volume).
  ::gmsh::vectorpair volumes;
  gmsh_call("getEntities", [&] { ::gmsh::model::getEntities(volumes, 3); });
  std::vector<std::size_t> hex_nodes;
  std::vector<int> hex_volume;
  for (const auto& [dim, tag] : volumes) {
    std::vector<std::size_t> etags, ntags;
    gmsh_call("getElementsByType",
              [&] { ::gmsh::model::mesh::getElementsByType(kHex8, etags, ntags, tag); });
    if (ntags.size() != 8 * etags.size())
      throw Error("gmsh: volume " + std::to_string(tag) + ": hexahedron node list is not 8 per element");
    const int vol = resolve_parent(dim, tag).tag;
    hex_nodes.insert(hex_nodes.end(), ntags.begin(), ntags.end());
    hex_volume.insert(hex_volume.end(), etags.size(), vol);
  }
  if (hex_nodes.empty()) {
    std::vector<int> types;
    gmsh_call("getElementTypes", [&] { ::gmsh::model::mesh::getElementTypes(types, 3); });
    const bool high_order = std::any_of(types.begin(), types.end(),
                                        [](int t) { return t == 12 || t == 17 || t == 92 || t == 93; });
    throw Error(high_order ? "gmsh: the model has only high-order hexahedra; hexframe needs 8-node ones "
                             "(set Mesh.ElementOrder=1)"
                           : "gmsh: the current model has no 8-node hexahedra (element type 5)");
  }

  // 2. Dense vertex numbering in ascending node-tag order.
  mm.node_tags = hex_nodes;
  std::sort(mm.node_tags.begin(), mm.node_tags.end());
  mm.node_tags.erase(std::unique(mm.node_tags.begin(), mm.node_tags.end()), mm.node_tags.end());
  const int nverts = static_cast<int>(mm.node_tags.size());
  std::unordered_map<std::size_t, int> index;
  index.reserve(2 * mm.node_tags.size());
  for (int v = 0; v < nverts; ++v) index.emplace(mm.node_tags[v], v);
  auto vert_of = [&](std::size_t tag) {
    auto it = index.find(tag);
    return it == index.end() ? -1 : it->second;
  };

  mesh.hexes.resize(hex_volume.size());
  mesh.hex_tags = hex_volume;
  for (std::size_t h = 0; h < hex_volume.size(); ++h)
    for (int lv = 0; lv < 8; ++lv) mesh.hexes[h][lv] = vert_of(hex_nodes[8 * h + lv]);

  // 3. Positions and classification from the entities the nodes are on.
  mesh.points.assign(nverts, Eigen::Vector3d::Zero());
  mm.entity.assign(nverts, EntityRef{});
  ::gmsh::vectorpair entities;
  gmsh_call("getEntities", [&] { ::gmsh::model::getEntities(entities, -1); });
  for (const auto& [dim, tag] : entities) {
    std::vector<std::size_t> ntags;
    std::vector<double> coord, param;
    gmsh_call("getNodes", [&] {
      ::gmsh::model::mesh::getNodes(ntags, coord, param, dim, tag, false, false);
    });
    if (ntags.empty()) continue;
    const EntityRef parent = resolve_parent(dim, tag);
    if (parent.dim != dim || parent.tag != tag) mm.partitioned = true;
    for (std::size_t i = 0; i < ntags.size(); ++i) {
      const int v = vert_of(ntags[i]);
      if (v < 0) continue;
      mesh.points[v] = {coord[3 * i], coord[3 * i + 1], coord[3 * i + 2]};
      mm.entity[v] = parent;
    }
  }
  for (int v = 0; v < nverts; ++v) {
    if (mm.entity[v].dim >= 0) continue;
    std::vector<double> coord, param;
    gmsh_call("getNode", [&] { ::gmsh::model::mesh::getNode(mm.node_tags[v], coord, param); });
    if (coord.size() >= 3) mesh.points[v] = {coord[0], coord[1], coord[2]};
  }

  // 4. Nodes shared with non-hex 3D elements are locked.
  mesh.locked.assign(nverts, 0);
  {
    std::vector<int> types;
    gmsh_call("getElementTypes", [&] { ::gmsh::model::mesh::getElementTypes(types, 3); });
    for (int type : types) {
      if (type == kHex8) continue;
      std::vector<std::size_t> etags, ntags;
      gmsh_call("getElementsByType",
                [&] { ::gmsh::model::mesh::getElementsByType(type, etags, ntags, -1); });
      for (std::size_t t : ntags) {
        const int v = vert_of(t);
        if (v >= 0 && !mesh.locked[v]) {
          mesh.locked[v] = 1;
          ++mm.nlocked;
        }
      }
    }
  }

  validate_mesh(mesh, "gmsh model");
  mm.topo = build_topology(mesh, "gmsh model");

  Eigen::Vector3d lo = mesh.points[0], hi = mesh.points[0];
  for (const auto& p : mesh.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  mm.diagonal = (hi - lo).norm();

  // 5. Classes.
  BoundaryClasses& bc = mm.classes;
  std::map<int, int> patch_ids, curve_ids;
  bc.vert_class.assign(nverts, VertClass::Interior);
  bc.vert_entity.assign(nverts, -1);
  for (int v = 0; v < nverts; ++v) {
    const EntityRef e = mm.entity[v];
    VertClass c = VertClass::Interior;
    if (e.dim == 0) {
      c = VertClass::Corner;
    } else if (e.dim == 1) {
      c = VertClass::Feature;
      bc.vert_entity[v] = dense_id(curve_ids, mm.curve_tag, e.tag);
    } else if (e.dim == 2) {
      c = VertClass::Surface;
      bc.vert_entity[v] = dense_id(patch_ids, mm.patch_tag, e.tag);
    } else if (e.dim == 3) {
      c = mm.topo.vert_is_boundary[v] ? VertClass::Fixed : VertClass::Interior;
    } else {
      c = VertClass::Fixed;
    }
    if (mesh.locked[v]) {
      c = VertClass::Fixed;
      bc.vert_entity[v] = -1;
    }
    bc.vert_class[v] = c;
  }

  // 6. A surface patch per boundary quad.
  SurfaceAdjacency adjacency;
  int orphan_patch = -1;
  bc.quad_patch.assign(mm.topo.nboundary(), -1);
  for (int q = 0; q < mm.topo.nboundary(); ++q) {
    const auto& verts = mm.topo.boundary[q].verts;
    std::map<int, int> votes;
    for (int v : verts)
      if (mm.entity[v].dim == 2) ++votes[mm.entity[v].tag];
    int surface = -1;
    if (!votes.empty()) {
      surface = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
                  return a.second < b.second;
                })->first;
    } else {
      std::set<int> common;
      bool first = true;
      for (int v : verts) {
        const EntityRef e = mm.entity[v];
        if (e.dim < 0 || e.dim > 2) continue;
        const std::set<int>& s = adjacency.of(e);
        if (first) {
          common = s;
          first = false;
        } else {
          std::set<int> both;
          std::set_intersection(common.begin(), common.end(), s.begin(), s.end(),
                                std::inserter(both, both.begin()));
          common.swap(both);
        }
      }
      if (common.size() == 1) {
        surface = *common.begin();
      } else if (common.size() > 1) {
        // Nearest candidate to the quad centre (CAD query; a discrete surface
        // answers zeros and simply loses).
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int v : verts) c += mesh.points[v] / 4.0;
        double best = std::numeric_limits<double>::infinity();
        for (int s : common) {
          std::vector<double> closest, uv;
          try {
            gmsh_call("getClosestPoint", [&] {
              ::gmsh::model::getClosestPoint(2, s, {c.x(), c.y(), c.z()}, closest, uv);
            });
          } catch (const Error&) {
            continue;
          }
          if (closest.size() < 3) continue;
          const double d = (Eigen::Vector3d(closest[0], closest[1], closest[2]) - c).norm();
          if (d < best) {
            best = d;
            surface = s;
          }
        }
        if (surface < 0) surface = *common.begin();
      }
    }
    if (surface >= 0) {
      bc.quad_patch[q] = dense_id(patch_ids, mm.patch_tag, surface);
    } else {
      if (orphan_patch < 0) {
        orphan_patch = static_cast<int>(mm.patch_tag.size());
        mm.patch_tag.push_back(-1);
      }
      bc.quad_patch[q] = orphan_patch;
    }
  }
  bc.npatches = static_cast<int>(mm.patch_tag.size());
  bc.ncurves = static_cast<int>(mm.curve_tag.size());

  // 7. Periodic entities: slaves follow their masters, so they are Fixed here.
  std::vector<char> is_slave(nverts, 0);
  for (int dim = 0; dim <= 2; ++dim) {
    ::gmsh::vectorpair ents;
    gmsh_call("getEntities", [&] { ::gmsh::model::getEntities(ents, dim); });
    for (const auto& [d, tag] : ents) {
      int master = tag;
      std::vector<std::size_t> slaves, masters;
      std::vector<double> affine;
      gmsh_call("getPeriodicNodes", [&] {
        ::gmsh::model::mesh::getPeriodicNodes(d, tag, master, slaves, masters, affine, false);
      });
      if (master == tag || slaves.empty() || slaves.size() != masters.size()) continue;
      std::array<double, 16> t{};
      if (affine.size() == 16) {
        std::copy(affine.begin(), affine.end(), t.begin());
      } else {
        t = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      }
      int transform = -1;
      for (std::size_t i = 0; i < slaves.size(); ++i) {
        const int s = vert_of(slaves[i]), m = vert_of(masters[i]);
        if (s < 0 || m < 0 || s == m || is_slave[s]) continue;
        if (transform < 0) {
          transform = static_cast<int>(mm.transforms.size());
          mm.transforms.push_back(t);
        }
        is_slave[s] = 1;
        mm.periodic.push_back({s, m, transform});
        bc.vert_class[s] = VertClass::Fixed;
        bc.vert_entity[s] = -1;
      }
    }
  }
  return mm;
}

}  // namespace hexframe::gmsh

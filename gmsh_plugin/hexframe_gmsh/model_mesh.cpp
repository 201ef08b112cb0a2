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

// Dense vertex id per Gmsh node tag (-1: not a node of a hexahedron).
class NodeIndex {
 public:
  explicit NodeIndex(const std::vector<std::size_t>& tags) {
    index_.reserve(2 * tags.size());
    for (std::size_t v = 0; v < tags.size(); ++v) index_.emplace(tags[v], static_cast<int>(v));
  }
  int of(std::size_t tag) const {
    auto it = index_.find(tag);
    return it == index_.end() ? -1 : it->second;
  }

 private:
  std::unordered_map<std::size_t, int> index_;
};

// The 8-node hexahedra of every volume entity: 8 node tags each, and the
// resolved volume they belong to.
struct HexList {
  std::vector<std::size_t> nodes;
  std::vector<int> volume;
};

// Step 1: hexes per volume entity (hex_tags = resolved volume).
HexList read_hexes() {
  ::gmsh::vectorpair volumes;
  gmsh_call("getEntities", [&] { ::gmsh::model::getEntities(volumes, 3); });
  HexList hexes;
  for (const auto& [dim, tag] : volumes) {
    std::vector<std::size_t> etags, ntags;
    gmsh_call("getElementsByType",
              [&] { ::gmsh::model::mesh::getElementsByType(kHex8, etags, ntags, tag); });
    if (ntags.size() != 8 * etags.size())
      throw Error("gmsh: volume " + std::to_string(tag) + ": hexahedron node list is not 8 per element");
    const int vol = resolve_parent(dim, tag).tag;
    hexes.nodes.insert(hexes.nodes.end(), ntags.begin(), ntags.end());
    hexes.volume.insert(hexes.volume.end(), etags.size(), vol);
  }
  if (hexes.nodes.empty()) {
    std::vector<int> types;
    gmsh_call("getElementTypes", [&] { ::gmsh::model::mesh::getElementTypes(types, 3); });
    const bool high_order = std::any_of(types.begin(), types.end(),
                                        [](int t) { return t == 12 || t == 17 || t == 92 || t == 93; });
    throw Error(high_order ? "gmsh: the model has only high-order hexahedra; hexframe needs 8-node ones "
                             "(set Mesh.ElementOrder=1)"
                           : "gmsh: the current model has no 8-node hexahedra (element type 5)");
  }
  return hexes;
}

// Step 2: dense vertex numbering in ascending node-tag order; fills
// mm.node_tags, mesh.hexes and mesh.hex_tags.
NodeIndex number_vertices(const HexList& hexes, ModelMesh& mm) {
  mm.node_tags = hexes.nodes;
  std::sort(mm.node_tags.begin(), mm.node_tags.end());
  mm.node_tags.erase(std::unique(mm.node_tags.begin(), mm.node_tags.end()), mm.node_tags.end());
  NodeIndex index(mm.node_tags);
  HexMesh& mesh = mm.mesh;
  mesh.hexes.resize(hexes.volume.size());
  mesh.hex_tags = hexes.volume;
  for (std::size_t h = 0; h < hexes.volume.size(); ++h)
    for (int lv = 0; lv < 8; ++lv) mesh.hexes[h][lv] = index.of(hexes.nodes[8 * h + lv]);
  return index;
}

// Step 3: positions and classification from the entities the nodes are on;
// a node on no entity is asked for its position alone.
void read_positions(const NodeIndex& index, ModelMesh& mm) {
  const int nverts = static_cast<int>(mm.node_tags.size());
  HexMesh& mesh = mm.mesh;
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
      const int v = index.of(ntags[i]);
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
}

// Step 4: nodes shared with non-hex 3D elements are locked.
void lock_mixed_nodes(const NodeIndex& index, ModelMesh& mm) {
  HexMesh& mesh = mm.mesh;
  mesh.locked.assign(mm.node_tags.size(), 0);
  std::vector<int> types;
  gmsh_call("getElementTypes", [&] { ::gmsh::model::mesh::getElementTypes(types, 3); });
  for (int type : types) {
    if (type == kHex8) continue;
    std::vector<std::size_t> etags, ntags;
    gmsh_call("getElementsByType",
              [&] { ::gmsh::model::mesh::getElementsByType(type, etags, ntags, -1); });
    for (std::size_t t : ntags) {
      const int v = index.of(t);
      if (v >= 0 && !mesh.locked[v]) {
        mesh.locked[v] = 1;
        ++mm.nlocked;
      }
    }
  }
}

double bounding_diagonal(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

// Step 5: a class per vertex from its entity; dense curve and patch ids in
// vertex order (patch_ids: surface tag -> patch id, continued by step 6).
void classify_vertices(std::map<int, int>& patch_ids, ModelMesh& mm) {
  BoundaryClasses& bc = mm.classes;
  const int nverts = mm.mesh.nverts();
  std::map<int, int> curve_ids;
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
    if (mm.mesh.locked[v]) {
      c = VertClass::Fixed;
      bc.vert_entity[v] = -1;
    }
    bc.vert_class[v] = c;
  }
}

// The surface, among `candidates`, nearest to the centre of quad `verts`
// (CAD query; a discrete surface answers zeros and simply loses); the first
// candidate when none answers.
int nearest_surface(const std::set<int>& candidates, const std::array<int, 4>& verts,
                    const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : verts) c += points[v] / 4.0;
  double best = std::numeric_limits<double>::infinity();
  int surface = -1;
  for (int s : candidates) {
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
  return surface < 0 ? *candidates.begin() : surface;
}

// The Gmsh surface a boundary quad lies on (-1: none): the one most of its
// surface nodes are on; else the one adjacent to the entities of all four.
int quad_surface(const std::array<int, 4>& verts, const ModelMesh& mm, SurfaceAdjacency& adjacency) {
  std::map<int, int> votes;
  for (int v : verts)
    if (mm.entity[v].dim == 2) ++votes[mm.entity[v].tag];
  if (!votes.empty())
    return std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
             return a.second < b.second;
           })->first;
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
  if (common.empty()) return -1;
  if (common.size() == 1) return *common.begin();
  return nearest_surface(common, verts, mm.mesh.points);
}

// Step 6: a surface patch per boundary quad; quads on no surface share one
// orphan patch (patch_tag -1).
void assign_quad_patches(std::map<int, int>& patch_ids, ModelMesh& mm) {
  BoundaryClasses& bc = mm.classes;
  SurfaceAdjacency adjacency;
  int orphan_patch = -1;
  bc.quad_patch.assign(mm.topo.nboundary(), -1);
  for (int q = 0; q < mm.topo.nboundary(); ++q) {
    const int surface = quad_surface(mm.topo.boundary[q].verts, mm, adjacency);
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
}

// Step 7: periodic entities: slaves follow their masters, so they are Fixed here.
void link_periodic(const NodeIndex& index, ModelMesh& mm) {
  BoundaryClasses& bc = mm.classes;
  std::vector<char> is_slave(mm.node_tags.size(), 0);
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
        const int s = index.of(slaves[i]), m = index.of(masters[i]);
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
}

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
  const HexList hexes = read_hexes();
  const NodeIndex index = number_vertices(hexes, mm);
  read_positions(index, mm);
  lock_mixed_nodes(index, mm);

  validate_mesh(mm.mesh, "gmsh model");
  mm.topo = build_topology(mm.mesh, "gmsh model");
  mm.diagonal = bounding_diagonal(mm.mesh.points);

  std::map<int, int> patch_ids;
  classify_vertices(patch_ids, mm);
  assign_quad_patches(patch_ids, mm);
  mm.classes.npatches = static_cast<int>(mm.patch_tag.size());
  mm.classes.ncurves = static_cast<int>(mm.curve_tag.size());
  link_periodic(index, mm);
  return mm;
}

}  // namespace hexframe::gmsh

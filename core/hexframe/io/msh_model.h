// MshModel: everything read_msh parses from a Gmsh MSH file, so that
// write_msh can re-emit it in another version (2.2, 4.0, 4.1) or mode (ASCII,
// binary). Node coordinates are not stored here: they are the mesh's points
// (node blocks hold dense index ranges into them), so moved nodes are written
// where they are now.
//
// The model is kept in SourceFile::model (as shared_ptr<const void> holding a
// MshModel). Sections come in file order in `sections`; each entry points into
// the vector holding its parsed content.
//
// msh_load_elements(model, bytes) decodes the element blocks read_msh left in
// the source bytes (binary 4.x), see MshElementBlock.
//
// msh_type_nodes(type) gives the node count of a Gmsh element type (types 1-137
// of Gmsh 4.8, fixed-size ones), -1 for an unknown or variable-size type;
// msh_type_dim(type) its dimension (-1 unknown). Both O(1).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "hexframe/io/msh_cursor.h"

namespace hexframe {

int msh_type_nodes(int type);
int msh_type_dim(int type);

// One model entity of $Entities. Points of 4.1 store their position in
// box[0..2]; 4.0 points store a full box like curves.
struct MshEntity {
  int dim = 0;
  int tag = 0;
  std::array<double, 6> box{};
  std::vector<int> physicals;
  std::vector<int> boundary;  // signed tags of the bounding entities (dim >= 1)
};

// One entity of $PartitionedEntities.
struct MshPartitionedEntity {
  int dim = 0;
  int tag = 0;
  int parent_dim = 0;
  int parent_tag = 0;
  std::vector<int> partitions;
  std::array<double, 6> box{};
  std::vector<int> physicals;
  std::vector<int> boundary;
};

struct MshPartitioned {
  std::size_t npartitions = 0;
  std::vector<std::array<int, 2>> ghosts;  // (ghost entity tag, partition)
  std::vector<MshPartitionedEntity> entities;  // ordered points, curves, surfaces, volumes
};

// A run of nodes on one entity. Nodes [first, first + count) of the mesh's
// points, their tags, and nparam parametric coordinates per node.
// 2.2 $Nodes gives one block with dim = tag = -1 (no classification).
struct MshNodeBlock {
  int dim = -1;
  int tag = -1;
  bool parametric = false;
  int nparam = 0;
  std::size_t first = 0;
  std::vector<int> index;  // when not empty: the nodes' dense indices (overrides first)
  std::vector<std::uint64_t> tags;
  std::vector<double> params;  // nparam per node

  // The dense index (into the points) of the block's i-th node.
  int node(std::size_t i) const { return index.empty() ? static_cast<int>(first + i) : index[i]; }
};

// A run of elements of one type. 4.x: one block per (entity, type).
// 2.2: consecutive elements of the same type and tag count; `etags` holds
// ntags tags per element (physical, elementary, partitions...), entity_tag is 0.
//
// Binary 4.x files: read_msh leaves the block's records in the file
// (in_source): `count` records from byte `source_at`, each the element tag
// then nnodes node tags, `source_width` (8 or 4) bytes each, byte-swapped
// when source_swap; `tags` and `nodes` stay empty (the reader has checked
// every record) until msh_load_elements fills them from the same bytes. So
// a binary read keeps no second copy of the file's largest section, and
// only a version or mode change pays for decoding it.
struct MshElementBlock {
  int dim = 0;
  int entity_tag = 0;
  int type = 0;
  int nnodes = 0;
  int ntags = 0;                       // 2.2 only
  std::vector<std::uint64_t> tags;     // element tags
  std::vector<std::uint64_t> nodes;    // node tags, nnodes per element
  std::vector<int> etags;              // 2.2 only, ntags per element
  bool in_source = false;
  std::size_t count = 0;               // elements, when in_source
  std::size_t source_at = 0;
  int source_width = 8;
  bool source_swap = false;

  std::size_t size() const { return in_source ? count : tags.size(); }
};

// Element e of a block in_source, from the file's bytes: out[0] its tag,
// out[1..nnodes] its node tags. O(nnodes).
inline void msh_source_record(const MshElementBlock& b, const char* bytes, std::size_t e, std::uint64_t* out) {
  const std::size_t w = static_cast<std::size_t>(b.source_width);
  const char* p = bytes + b.source_at + e * w * static_cast<std::size_t>(b.nnodes + 1);
  if (w == 8) {
    std::memcpy(out, p, 8 * static_cast<std::size_t>(b.nnodes + 1));
    if (b.source_swap)
      for (int k = 0; k <= b.nnodes; ++k) out[k] = MshCursor::swap64(out[k]);
    return;
  }
  for (int k = 0; k <= b.nnodes; ++k) {
    std::uint32_t u;
    std::memcpy(&u, p + 4 * k, 4);
    if (b.source_swap) u = MshCursor::swap32(u);
    out[k] = u;  // checked non-negative by read_msh
  }
}

struct MshPeriodicLink {
  int dim = 0;
  int tag = 0;
  int master = 0;
  std::vector<double> affine;  // empty or 16 values
  std::vector<std::array<std::uint64_t, 2>> nodes;  // (node, master node)
};

struct MshGhostElement {
  std::uint64_t tag = 0;
  int partition = 0;
  std::vector<int> ghost_partitions;
};

// $NodeData, $ElementData, $ElementNodeData.
struct MshData {
  std::string kind;  // "NodeData", "ElementData" or "ElementNodeData"
  std::vector<std::string> string_tags;  // as written, quotes included
  std::vector<std::string> real_tags;    // as written
  std::vector<long long> int_tags;
  int ncomp = 1;
  std::vector<std::uint64_t> tags;  // node or element tags
  std::vector<int> nper;            // ElementNodeData: nodes per element
  std::vector<double> values;       // ncomp (* nper) per entry
};

// A section kept as raw bytes (unknown, $InterpolationScheme, $Parametrizations,
// 2.2's $ParametricNodes is parsed instead). `body` is everything between the
// "$Name\n" line and "$EndName".
struct MshRaw {
  std::string name;
  std::string body;
};

enum class MshSection {
  PhysicalNames, Entities, PartitionedEntities, Nodes, Elements, Periodic, GhostElements, Data, Raw
};

struct MshModel;

// Node tag -> dense index (the node's point) over every node block of a
// model's $Nodes sections: a vector when the tags are compact (largest minus
// smallest below twice their count + 1024), a hash map otherwise. build()
// returns the tag of a duplicate (0 when all are distinct); find() gives -1
// for an unknown tag. build O(nodes), find O(1).
class MshNodeIndex {
 public:
  std::size_t size() const { return built_for_; }
  std::uint64_t build(const std::vector<std::vector<MshNodeBlock>>& sections);
  int find(std::uint64_t tag) const {
    if (use_dense_) {
      if (tag < min_ || tag - min_ >= dense_.size()) return -1;
      return dense_[static_cast<std::size_t>(tag - min_)];
    }
    auto it = sparse_.find(tag);
    return it == sparse_.end() ? -1 : it->second;
  }

 private:
  std::size_t built_for_ = 0;
  bool use_dense_ = true;
  std::uint64_t min_ = 0;
  std::vector<int> dense_;
  std::unordered_map<std::uint64_t, int> sparse_;
};

// Fills tags and nodes of every element block left in_source, from `bytes`,
// the file the model was read from (SourceFile::bytes). O(elements).
void msh_load_elements(MshModel& model, const std::string& bytes);
bool msh_elements_in_source(const MshModel& model);

struct MshModel {
  int version_major = 4;
  int version_minor = 1;
  bool binary = false;
  bool parametric_nodes_22 = false;  // 2.2 file used $ParametricNodes

  std::vector<std::pair<MshSection, std::size_t>> sections;  // file order, index in its vector

  struct PhysicalName { int dim; int tag; std::string name; };  // name as written, quotes included
  std::vector<std::vector<PhysicalName>> physical_names;  // one per $PhysicalNames
  std::vector<std::vector<MshEntity>> entities;  // one vector per $Entities
  std::vector<MshPartitioned> partitioned;
  std::vector<std::vector<MshNodeBlock>> nodes;    // one per $Nodes section
  std::vector<std::vector<MshElementBlock>> elements;
  std::vector<std::vector<MshPeriodicLink>> periodic;
  std::vector<std::vector<MshGhostElement>> ghosts;
  std::vector<MshData> data;
  std::vector<MshRaw> raw;
};

}  // namespace hexframe

#include "hexframe/io/msh_model.h"

#include <algorithm>

#include "hexframe/util/assert.h"
#include "hexframe/util/huge_pages.h"

namespace hexframe {

namespace {

// Node count and dimension of Gmsh's fixed-size element types, as reported by
// gmsh::model::mesh::getElementProperties in Gmsh 4.8 (prisms 90, 91 and
// 106-117 from GmshDefines.h names). 0 nodes = not a fixed-size type.
struct TypeInfo {
  short nodes;
  signed char dim;
};

constexpr int kMaxType = 140;

struct TypeTable {
  TypeInfo info[kMaxType + 1];
  TypeTable() : info() {
    for (auto& i : info) i = {0, -1};
    auto set = [this](int t, int n, int d) { info[t] = {static_cast<short>(n), static_cast<signed char>(d)}; };
    // points and lines
    set(15, 1, 0);
    set(1, 2, 1); set(8, 3, 1); set(26, 4, 1); set(27, 5, 1); set(28, 6, 1);
    set(62, 7, 1); set(63, 8, 1); set(64, 9, 1); set(65, 10, 1); set(66, 11, 1); set(84, 1, 1);
    // triangles
    set(2, 3, 2); set(9, 6, 2); set(20, 9, 2); set(21, 10, 2); set(22, 12, 2); set(23, 15, 2);
    set(24, 15, 2); set(25, 21, 2); set(42, 28, 2); set(43, 36, 2); set(44, 45, 2); set(45, 55, 2);
    set(46, 66, 2); set(52, 18, 2); set(53, 21, 2); set(54, 24, 2); set(55, 27, 2); set(56, 30, 2);
    set(85, 1, 2);
    // quadrangles
    set(3, 4, 2); set(10, 9, 2); set(16, 8, 2); set(36, 16, 2); set(37, 25, 2); set(38, 36, 2);
    set(39, 12, 2); set(40, 16, 2); set(41, 20, 2); set(47, 49, 2); set(48, 64, 2); set(49, 81, 2);
    set(50, 100, 2); set(51, 121, 2); set(57, 24, 2); set(58, 28, 2); set(59, 32, 2); set(60, 36, 2);
    set(61, 40, 2); set(86, 1, 2);
    // tetrahedra
    set(4, 4, 3); set(11, 10, 3); set(29, 20, 3); set(30, 35, 3); set(31, 56, 3); set(32, 22, 3);
    set(33, 28, 3); set(71, 84, 3); set(72, 120, 3); set(73, 165, 3); set(74, 220, 3);
    set(75, 286, 3); set(79, 34, 3); set(80, 40, 3); set(81, 46, 3); set(82, 52, 3); set(83, 58, 3);
    set(87, 1, 3); set(137, 16, 3);
    // hexahedra
    set(5, 8, 3); set(12, 27, 3); set(17, 20, 3); set(88, 1, 3); set(92, 64, 3); set(93, 125, 3);
    set(94, 216, 3); set(95, 343, 3); set(96, 512, 3); set(97, 729, 3); set(98, 1000, 3);
    set(99, 32, 3); set(100, 44, 3); set(101, 56, 3); set(102, 68, 3); set(103, 80, 3);
    set(104, 92, 3); set(105, 104, 3);
    // prisms
    set(6, 6, 3); set(13, 18, 3); set(18, 15, 3); set(89, 1, 3); set(90, 40, 3); set(91, 75, 3);
    set(106, 126, 3); set(107, 196, 3); set(108, 288, 3); set(109, 405, 3); set(110, 550, 3);
    set(111, 24, 3); set(112, 33, 3); set(113, 42, 3); set(114, 51, 3); set(115, 60, 3);
    set(116, 69, 3); set(117, 78, 3);
    // pyramids
    set(7, 5, 3); set(14, 14, 3); set(19, 13, 3); set(118, 30, 3); set(119, 55, 3); set(120, 91, 3);
    set(121, 140, 3); set(122, 204, 3); set(123, 285, 3); set(124, 385, 3); set(125, 21, 3);
    set(126, 29, 3); set(127, 37, 3); set(128, 45, 3); set(129, 53, 3); set(130, 61, 3);
    set(131, 69, 3); set(132, 1, 3);
  }
};

const TypeTable kTypes;

}  // namespace

int msh_type_nodes(int type) {
  if (type < 0 || type > kMaxType || kTypes.info[type].nodes == 0) return -1;
  return kTypes.info[type].nodes;
}

int msh_type_dim(int type) {
  if (type < 0 || type > kMaxType || kTypes.info[type].nodes == 0) return -1;
  return kTypes.info[type].dim;
}

std::uint64_t MshNodeIndex::build(const std::vector<std::vector<MshNodeBlock>>& sections) {
  std::size_t n = 0;
  std::uint64_t lo = UINT64_MAX, hi = 0;
  for (const auto& sec : sections)
    for (const auto& blk : sec) {
      n += blk.tags.size();
      for (std::uint64_t t : blk.tags) {
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
    }
  built_for_ = n;
  dense_.clear();
  sparse_.clear();
  if (n == 0) return 0;
  min_ = lo;
  use_dense_ = hi - lo < 2 * static_cast<std::uint64_t>(n) + 1024;
  if (use_dense_) dense_.assign(static_cast<std::size_t>(hi - lo + 1), -1);
  else sparse_.reserve(n * 2);
  for (const auto& sec : sections)
    for (const auto& blk : sec)
      for (std::size_t i = 0; i < blk.tags.size(); ++i) {
        const std::uint64_t t = blk.tags[i];
        const int v = blk.index.empty() ? static_cast<int>(blk.first + i) : blk.index[i];
        if (use_dense_) {
          int& slot = dense_[static_cast<std::size_t>(t - lo)];
          if (slot >= 0) return t;
          slot = v;
        } else if (!sparse_.emplace(t, v).second) {
          return t;
        }
      }
  return 0;
}

void msh_load_elements(MshModel& model, const std::string& bytes) {
  for (auto& sec : model.elements)
    for (auto& b : sec) {
      if (!b.in_source) continue;
      const std::size_t nn = static_cast<std::size_t>(b.nnodes);
      HF_ASSERT(b.count == 0 || b.source_at + b.count * (nn + 1) * static_cast<std::size_t>(b.source_width) <= bytes.size());
      reserve_huge(b.tags, b.count);
      reserve_huge(b.nodes, b.count * nn);
      b.tags.resize(b.count);
      b.nodes.resize(b.count * nn);
      std::vector<std::uint64_t> rec(nn + 1);
      for (std::size_t e = 0; e < b.count; ++e) {
        msh_source_record(b, bytes.data(), e, rec.data());
        b.tags[e] = rec[0];
        std::memcpy(b.nodes.data() + e * nn, rec.data() + 1, 8 * nn);
      }
      b.in_source = false;
    }
}

bool msh_elements_in_source(const MshModel& model) {
  for (const auto& sec : model.elements)
    for (const auto& b : sec)
      if (b.in_source) return true;
  return false;
}

}  // namespace hexframe

// read_msh on files Gmsh makes at test time (a transfinite hex box with
// physical groups, periodic, partitioned, second-order, hex-dominant, sparse
// unordered tags, a $NodeData view; MSH 4.1 and 2.2 ASCII and binary, 4.0
// ASCII), on hand-built big- and little-endian binary files, and on malformed
// snippets that must each give a clear hexframe::Error.
#include "hexframe/io/read_msh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>

#include "hexframe/io/msh_emit.h"
#include "hexframe/io/msh_model.h"
#include "hexframe/io/write_msh.h"
#include "hexframe/util/error.h"
#include "support/bad_input.h"
#include "support/msh_samples.h"
#include "support/temp_dir.h"

namespace hexframe {
namespace {

// One directory of Gmsh-made files for the whole suite (support/msh_samples.h).
class ReadMshGmshFiles : public test::MshSampleFiles {
 protected:
  static HexMesh read(const std::string& kind, const std::string& variant) {
    const std::string p = path(kind, variant);
    return read_msh(test::read_text(p), p);
  }
  // The parsed model with every element block decoded (binary files leave
  // them in the source bytes until a writer needs them).
  static MshModel model(const HexMesh& m) {
    MshModel md = *static_cast<const MshModel*>(m.source->model.get());
    msh_load_elements(md, m.source->bytes);
    return md;
  }

};

const char* kVariants[] = {"41_asc", "41_bin", "40_asc", "22_asc", "22_bin"};

TEST_F(ReadMshGmshFiles, BoxCountsInEveryVersionAndMode) {
  for (const char* var : kVariants) {
    SCOPED_TRACE(var);
    HexMesh m = read("box", var);
    EXPECT_EQ(m.nverts(), 64);
    EXPECT_EQ(m.nhexes(), 27);
    EXPECT_EQ(m.quads.size(), 18u);  // the two sides of physical group 8, 3x3 each
    EXPECT_TRUE(m.locked.empty());
    ASSERT_NE(m.source, nullptr);
    const bool v22 = std::string(var).compare(0, 2, "22") == 0;
    EXPECT_EQ(m.source->msh_version_major, v22 ? 2 : 4);
    EXPECT_EQ(m.source->binary, std::string(var).find("bin") != std::string::npos);
    EXPECT_FALSE(m.source->big_endian);
    // 4.x: the volume entity (1); 2.2: the first tag, the physical group (7).
    for (int t : m.hex_tags) EXPECT_EQ(t, v22 ? 7 : 1);
    // every corner of the unit cube appears, on a 1/3 lattice
    for (const auto& p : m.points)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c] * 3, std::round(p[c] * 3), 1e-12);
    validate_mesh(m, var);
  }
}

// Gmsh writes 16 significant digits in text and exact doubles in binary.
std::array<double, 3> rounded(const Eigen::Vector3d& c) {
  return {std::round(c.x() * 1e9) / 1e9, std::round(c.y() * 1e9) / 1e9, std::round(c.z() * 1e9) / 1e9};
}

TEST_F(ReadMshGmshFiles, AllVariantsOfAKindReadToTheSameGeometry) {
  for (const char* kind : {"box", "periodic", "partitioned", "hexdom", "sparse", "view"}) {
    SCOPED_TRACE(kind);
    HexMesh ref = read(kind, "41_asc");
    std::multiset<std::array<double, 3>> ref_centres;
    for (int h = 0; h < ref.nhexes(); ++h) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& p : ref.hex_corners(h)) c += p / 8;
      ref_centres.insert(rounded(c));
    }
    for (const char* var : kVariants) {
      SCOPED_TRACE(var);
      HexMesh m = read(kind, var);
      EXPECT_EQ(m.nverts(), ref.nverts());
      EXPECT_EQ(m.nhexes(), ref.nhexes());
      std::multiset<std::array<double, 3>> centres;
      for (int h = 0; h < m.nhexes(); ++h) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const auto& p : m.hex_corners(h)) c += p / 8;
        centres.insert(rounded(c));
      }
      EXPECT_EQ(centres, ref_centres);
    }
  }
}

TEST_F(ReadMshGmshFiles, CoordSpansHoldExactlyTheCoordinates) {
  for (const char* var : kVariants) {
    SCOPED_TRACE(var);
    HexMesh m = read("periodic", var);
    const SourceFile& s = *m.source;
    ASSERT_EQ(s.coord_spans.size(), m.points.size());
    for (int v = 0; v < m.nverts(); ++v) {
      const CoordSpan& sp = s.coord_spans[v];
      Eigen::Vector3d p;
      if (s.binary) {
        ASSERT_EQ(sp.length, 24u);
        std::memcpy(p.data(), s.bytes.data() + sp.offset, 24);
      } else {
        const std::string text = s.bytes.substr(sp.offset, sp.length);
        ASSERT_EQ(std::sscanf(text.c_str(), "%lf %lf %lf", &p.x(), &p.y(), &p.z()), 3) << text;
        // the span is "x y z" only: no tag before, no u v after
        int words = 0;
        bool in = false;
        for (char c : text) {
          if (!std::isspace(static_cast<unsigned char>(c)) && !in) ++words;
          in = !std::isspace(static_cast<unsigned char>(c));
        }
        EXPECT_EQ(words, 3) << text;
      }
      EXPECT_EQ(p, m.points[v]);
      EXPECT_EQ(s.points[v], m.points[v]);
    }
  }
}

TEST_F(ReadMshGmshFiles, SecondOrderHexesAreNotOptimizedAndLockTheirNodes) {
  for (const char* var : kVariants) {
    SCOPED_TRACE(var);
    HexMesh m = read("order2", var);
    EXPECT_EQ(m.nverts(), 7 * 7 * 7);
    EXPECT_EQ(m.nhexes(), 0);   // all are 27-node hexes (type 12)
    EXPECT_EQ(m.quads.size(), 0u);  // 9-node quads (type 10)
    ASSERT_EQ(m.locked.size(), m.points.size());
    for (int v = 0; v < m.nverts(); ++v) EXPECT_TRUE(m.vert_is_locked(v));
    int hex27 = 0;
    const MshModel md = model(m);
    for (const auto& sec : md.elements)
      for (const auto& b : sec)
        if (b.type == 12) hex27 += static_cast<int>(b.tags.size());
    EXPECT_EQ(hex27, 27);
  }
}

TEST_F(ReadMshGmshFiles, HexDominantLocksExactlyThePrismNodes) {
  for (const char* var : kVariants) {
    SCOPED_TRACE(var);
    HexMesh m = read("hexdom", var);
    EXPECT_GT(m.nhexes(), 0);
    std::set<int> prism_nodes;
    std::map<std::uint64_t, int> index_of;
    const MshModel md = model(m);
    for (const auto& sec : md.nodes)
      for (const auto& b : sec)
        for (std::size_t i = 0; i < b.tags.size(); ++i) index_of[b.tags[i]] = static_cast<int>(b.first + i);
    int nprisms = 0;
    for (const auto& sec : md.elements)
      for (const auto& b : sec)
        if (b.type == 6) {
          nprisms += static_cast<int>(b.tags.size());
          for (auto t : b.nodes) prism_nodes.insert(index_of.at(t));
        }
    EXPECT_GT(nprisms, 0);
    ASSERT_EQ(m.locked.size(), m.points.size());
    for (int v = 0; v < m.nverts(); ++v) EXPECT_EQ(m.vert_is_locked(v), prism_nodes.count(v) == 1) << v;
    validate_mesh(m, var);
  }
}

TEST_F(ReadMshGmshFiles, SparseUnorderedTagsMapToTheRightNodes) {
  for (const char* var : kVariants) {
    SCOPED_TRACE(var);
    HexMesh m = read("sparse", var);
    ASSERT_EQ(m.nverts(), 27);
    ASSERT_EQ(m.nhexes(), 8);
    // each hex is a unit cube in local order 0-3 bottom, 4-7 top
    for (int h = 0; h < 8; ++h) {
      auto c = m.hex_corners(h);
      EXPECT_EQ(c[1] - c[0], Eigen::Vector3d(1, 0, 0));
      EXPECT_EQ(c[3] - c[0], Eigen::Vector3d(0, 1, 0));
      EXPECT_EQ(c[4] - c[0], Eigen::Vector3d(0, 0, 1));
      EXPECT_EQ(c[6] - c[0], Eigen::Vector3d(1, 1, 1));
    }
    // file order is kept: the first node of the file has the largest tag
    EXPECT_EQ(m.points[0], Eigen::Vector3d(0, 0, 0));
    // Gmsh renumbers nodes 1..n when it writes 2.2; 4.x keeps the tags
    if (var[0] == '4') {
      EXPECT_EQ(model(m).nodes[0][0].tags[0], 2700003u);
    }
  }
}

TEST_F(ReadMshGmshFiles, ModelKeepsEntitiesPeriodicPartitionsAndData) {
  {
    HexMesh m = read("periodic", "41_bin");
    const MshModel& md = model(m);
    ASSERT_EQ(md.periodic.size(), 1u);
    EXPECT_FALSE(md.periodic[0].empty());
    bool surface = false;
    for (const auto& l : md.periodic[0])
      if (l.dim == 2 && l.tag == 2 && l.master == 1) {
        surface = true;
        EXPECT_EQ(l.affine.size(), 16u);
      }
    EXPECT_TRUE(surface);
    std::size_t pairs = 0;
    for (const auto& l : md.periodic[0]) pairs += l.nodes.size();
    EXPECT_EQ(pairs, 4u + 4 * 4);  // 4 corner points, 4 edges of 4 nodes
    ASSERT_EQ(md.entities.size(), 1u);
    EXPECT_EQ(md.entities[0].size(), 8u + 12 + 6 + 1);
    ASSERT_EQ(md.physical_names.size(), 1u);
    EXPECT_EQ(md.physical_names[0].size(), 2u);
  }
  {
    HexMesh m = read("periodic", "22_bin");  // 2.2 binary keeps $Periodic as text
    EXPECT_EQ(model(m).periodic.size(), 1u);
  }
  for (const char* var : {"41_asc", "41_bin", "40_asc"}) {
    HexMesh m = read("partitioned", var);
    const MshModel& md = model(m);
    // regions are the model's volume, not the partitions; the 3x3 quads of
    // the partition interface are not boundary quads
    EXPECT_EQ(m.hex_tags, std::vector<int>(27, 1)) << var;
    EXPECT_EQ(m.quads.size(), 6u * 9) << var;
    ASSERT_EQ(md.partitioned.size(), 1u) << var;
    EXPECT_EQ(md.partitioned[0].npartitions, 2u);
    std::set<int> parts;
    for (const auto& e : md.partitioned[0].entities)
      if (e.dim == 3) parts.insert(e.partitions.begin(), e.partitions.end());
    EXPECT_EQ(parts, (std::set<int>{1, 2})) << var;
  }
  for (const char* var : kVariants) {
    HexMesh m = read("view", var);
    const MshModel& md = model(m);
    ASSERT_EQ(md.data.size(), 3u) << var;
    EXPECT_EQ(md.data[1].kind, "ElementData");
    EXPECT_EQ(md.data[1].tags.size(), 27u);
    for (std::size_t i = 0; i < 27; ++i) EXPECT_EQ(md.data[1].values[i], static_cast<double>(md.data[1].tags[i]));
    EXPECT_EQ(md.data[2].kind, "ElementNodeData");
    ASSERT_EQ(md.data[2].nper, std::vector<int>(27, 8));
    for (std::size_t i = 0; i < 27 * 8; ++i)
      EXPECT_EQ(md.data[2].values[i], static_cast<double>(md.data[2].tags[i / 8]) + 0.125 * (i % 8));
    const MshData& d = md.data[0];
    EXPECT_EQ(d.kind, "NodeData");
    EXPECT_EQ(d.string_tags, std::vector<std::string>{"\"x coordinate\""});
    ASSERT_EQ(d.tags.size(), 64u);
    // the value is the node's x coordinate
    std::map<std::uint64_t, int> index_of;
    for (const auto& sec : md.nodes)
      for (const auto& b : sec)
        for (std::size_t i = 0; i < b.tags.size(); ++i) index_of[b.tags[i]] = static_cast<int>(b.first + i);
    for (std::size_t i = 0; i < d.tags.size(); ++i) EXPECT_EQ(d.values[i], m.points[index_of.at(d.tags[i])].x());
    // $InterpolationScheme is not parsed: kept verbatim
    bool raw = false;
    for (const auto& r : md.raw) raw = raw || r.name == "InterpolationScheme";
    EXPECT_TRUE(raw) << var;
  }
  for (const char* var : {"41_asc", "41_bin"}) {
    HexMesh m = read("partitioned", var);
    ASSERT_EQ(model(m).ghosts.size(), 1u) << var;
    EXPECT_GT(model(m).ghosts[0].size(), 0u);
    const MshModel md = model(m);
    for (const auto& g : md.ghosts[0]) EXPECT_EQ(g.ghost_partitions.size(), 1u);
  }
}

// ---- hand-built files -------------------------------------------------------

// A 4.1 binary file with one hex on nodes tagged 10..17, in either byte order.
std::string binary41(bool big_endian) {
  auto put = [&](std::string& s, const void* p, std::size_t n) {
    std::string b(static_cast<const char*>(p), n);
    const std::uint32_t one = 1;
    const bool host_big = *reinterpret_cast<const unsigned char*>(&one) == 0;
    if (host_big != big_endian) std::reverse(b.begin(), b.end());
    s += b;
  };
  auto i32 = [&](std::string& s, std::int32_t v) { put(s, &v, 4); };
  auto u64 = [&](std::string& s, std::uint64_t v) { put(s, &v, 8); };
  auto f64 = [&](std::string& s, double v) { put(s, &v, 8); };
  std::string s = "$MeshFormat\n4.1 1 8\n";
  i32(s, 1);
  s += "\n$EndMeshFormat\n$Nodes\n";
  u64(s, 1), u64(s, 8), u64(s, 10), u64(s, 17);
  i32(s, 3), i32(s, 1), i32(s, 0), u64(s, 8);
  for (int i = 0; i < 8; ++i) u64(s, 10 + i);
  const double xyz[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1.5}};
  for (const auto& p : xyz)
    for (double c : p) f64(s, c);
  s += "\n$EndNodes\n$Elements\n";
  u64(s, 1), u64(s, 1), u64(s, 1), u64(s, 1);
  i32(s, 3), i32(s, 1), i32(s, 5), u64(s, 1);
  u64(s, 1);
  for (int i = 0; i < 8; ++i) u64(s, 10 + i);
  s += "\n$EndElements\n";
  return s;
}

TEST(ReadMsh, ReadsBothByteOrders) {
  for (bool big : {false, true}) {
    HexMesh m = read_msh(binary41(big), "one.msh");
    ASSERT_EQ(m.nverts(), 8);
    ASSERT_EQ(m.nhexes(), 1);
    EXPECT_EQ(m.points[7], Eigen::Vector3d(0, 1, 1.5));
    EXPECT_EQ(m.hexes[0], (std::array<int, 8>{0, 1, 2, 3, 4, 5, 6, 7}));
    EXPECT_EQ(m.source->big_endian, big);
    EXPECT_TRUE(m.source->binary);
  }
}

// MSH 4.0 binary as the 4.0 manual lays it out (counts unsigned long, tags
// int, node tag before its coordinates). Gmsh 4.8 neither writes nor reads
// this mode, so this checks the layout we implement, not Gmsh's.
TEST(ReadMsh, Reads40BinaryLayout) {
  std::string s = "$MeshFormat\n4 1 8\n";
  auto put = [&](const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); };
  auto i32 = [&](std::int32_t v) { put(&v, 4); };
  auto u64 = [&](std::uint64_t v) { put(&v, 8); };
  i32(1);
  s += "\n$EndMeshFormat\n$Nodes\n";
  u64(1), u64(8);
  i32(1), i32(3), i32(0), u64(8);
  const double xyz[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 2}};
  for (int i = 0; i < 8; ++i) {
    i32(100 - i);
    put(xyz[i], 24);
  }
  s += "\n$EndNodes\n$Elements\n";
  u64(1), u64(1);
  i32(1), i32(3), i32(5), u64(1);
  i32(7);
  for (int i = 0; i < 8; ++i) i32(100 - i);
  s += "\n$EndElements\n";
  HexMesh m = read_msh(s, "v40.msh");
  ASSERT_EQ(m.nhexes(), 1);
  EXPECT_EQ(m.points[m.hexes[0][7]], Eigen::Vector3d(0, 1, 2));
  EXPECT_EQ(m.source->msh_version_minor, 0);
  EXPECT_EQ(m.source->coord_spans[3].offset, s.find("$Nodes\n") + 7 + 16 + 20 + 3 * 28 + 4);
  // and it converts to a 4.1 file that reads back the same
  HexMesh back = read_msh(write_msh(m, 41, 0), "v41.msh");
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.hexes, m.hexes);
}

const std::string kHeader41 = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

// One hex, 4.1 ASCII, with sparse unordered node tags.
const std::string kHex41 = kHeader41 + R"($Nodes
1 8 1 80
3 1 0 8
80
10
20
30
40
50
60
70
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
1 0 1
1 1 1
0 1 1
$EndNodes
$Elements
1 1 1 1
3 1 5 1
1 80 10 20 30 40 50 60 70
$EndElements
)";

const std::string kHex22 = R"($MeshFormat
2.2 0 8
$EndMeshFormat
$Nodes
8
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
5 0 0 1
6 1 0 1
7 1 1 1
8 0 1 1
$EndNodes
$Elements
1
1 5 2 4 1 1 2 3 4 5 6 7 8
$EndElements
)";

TEST(ReadMsh, SnippetsRead) {
  HexMesh a = read_msh(kHex41, "a.msh");
  EXPECT_EQ(a.nhexes(), 1);
  EXPECT_EQ(a.points[a.hexes[0][0]], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(a.points[a.hexes[0][6]], Eigen::Vector3d(1, 1, 1));
  HexMesh b = read_msh(kHex22, "b.msh");
  EXPECT_EQ(b.nhexes(), 1);
  EXPECT_EQ(b.hex_tags[0], 4);
  // CRLF line ends and an unknown section are accepted; the section is kept
  std::string crlf;
  for (char c : kHex22 + "$Comments\nmade by hand\n$EndComments\n") {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  HexMesh c = read_msh(crlf, "c.msh");
  EXPECT_EQ(c.nhexes(), 1);
  const auto& md = *static_cast<const MshModel*>(c.source->model.get());
  ASSERT_EQ(md.raw.size(), 1u);
  EXPECT_EQ(md.raw[0].name, "Comments");
  EXPECT_EQ(md.raw[0].body, "made by hand\r\n");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  return test::replace_first(std::move(s), from, to);
}

// Gmsh 2.2 writes an element once per physical group it belongs to: the hex
// is optimized once, both lines stay in the model.
TEST(ReadMsh, RepeatedElementLinesOf22GiveOneHex) {
  const std::string twice =
      replace(kHex22, "$Elements\n1\n1 5 2 4 1 1 2 3 4 5 6 7 8\n",
              "$Elements\n2\n1 5 2 4 1 1 2 3 4 5 6 7 8\n1 5 2 9 1 1 2 3 4 5 6 7 8\n");
  HexMesh m = read_msh(twice, "twice.msh");
  EXPECT_EQ(m.nhexes(), 1);
  EXPECT_EQ(m.hex_tags, std::vector<int>{4});
  const auto& md = *static_cast<const MshModel*>(m.source->model.get());
  EXPECT_EQ(md.elements[0][0].tags.size(), 2u);
  EXPECT_NO_THROW(validate_mesh(m, "twice.msh"));
  // the same with element tags far apart (the reader's and the 2.2 -> 4.1
  // converter's sparse path), and a quad sharing a hex's tag (kept: another type)
  const std::string sparse =
      replace(kHex22, "$Elements\n1\n1 5 2 4 1 1 2 3 4 5 6 7 8\n",
              "$Elements\n4\n7 5 2 4 1 1 2 3 4 5 6 7 8\n1000000000000 3 2 4 1 1 2 3 4\n"
              "7 5 2 9 1 1 2 3 4 5 6 7 8\n1000000000000 3 2 5 1 1 2 3 4\n");
  HexMesh sp = read_msh(sparse, "sparse.msh");
  EXPECT_EQ(sp.nhexes(), 1);
  EXPECT_EQ(sp.quads.size(), 1u);
  HexMesh back = read_msh(write_msh(sp, 41, 0), "back.msh");
  EXPECT_EQ(back.nhexes(), 1);
  EXPECT_EQ(back.quads.size(), 1u);
  std::size_t nelems = 0;
  for (const auto& b : static_cast<const MshModel*>(back.source->model.get())->elements[0]) nelems += b.size();
  EXPECT_EQ(nelems, 2u);  // each repeated line once
}

// Expects read_msh to throw an Error naming the file, the place kind
// ("line" or "byte") and containing `cause`.
void expect_error(const std::string& bytes, const std::string& place, const std::string& cause) {
  try {
    read_msh(bytes, "bad.msh");
    ADD_FAILURE() << "no error; expected: " << cause;
  } catch (const Error& e) {
    const std::string what = e.what();
    const bool numbered = place.find_first_of("0123456789") != std::string::npos;
    EXPECT_EQ(what.rfind("bad.msh:" + place + (numbered ? ":" : " "), 0), 0u) << what;
    EXPECT_NE(what.find(cause), std::string::npos) << what << "\n  expected: " << cause;
  }
}

TEST(ReadMsh, MalformedTextInputsThrowWithLine) {
  expect_error("", "line", "no $MeshFormat");
  expect_error("$Nodes\n", "line 1", "missing $MeshFormat");
  expect_error("$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", "line 2", "unsupported MSH version");
  expect_error(kHeader41, "line", "missing $Nodes");
  expect_error(kHex41.substr(0, kHex41.find("$Elements")), "line", "missing $Elements");
  // truncated inside the coordinates
  expect_error(kHex41.substr(0, kHex41.find("1 0 1\n")), "line 6", "declared node count 8 exceeds");
  expect_error(kHex41.substr(0, kHex41.find("60 70\n")), "line 27",
               "expected an integer (element node tag), found end of file");
  // wrong counts
  expect_error(replace(kHex41, "1 8 1 80\n3 1 0 8", "1 9 1 80\n3 1 0 8"), "line", "declared 9 nodes, the blocks hold 8");
  expect_error(replace(kHex41, "1 8 1 80\n3 1 0 8", "1 8 1 80\n3 1 0 9"), "line 6", "more nodes than the declared 8");
  // bad numbers, NaN
  expect_error(replace(kHex41, "1 1 0\n0 1 0", "1 1 0\n0 x1 0"), "line 18", "expected a number (y coordinate), found 'x1'");
  expect_error(replace(kHex41, "1 1 0\n0 1 0", "1 1 0\n0 nan 0"), "line 18", "non-finite node coordinate");
  expect_error(replace(kHex41, "1 80 10 20", "1 80 1o 20"), "line 27", "expected an integer");
  // unknown element type, missing node, absurd counts, missing $End
  expect_error(replace(kHex41, "3 1 5 1\n", "3 1 77 1\n"), "line 26", "unknown element type 77");
  expect_error(replace(kHex41, "1 80 10 20", "1 80 11 20"), "line 27", "element 1 refers to node tag 11 that does not exist");
  expect_error(replace(kHex41, "1 8 1 80\n", "1 1000000000000000000 1 80\n"), "line", "node count 1000000000000000000 exceeds");
  expect_error(replace(kHex41, "3 1 5 1\n", "3 1 5 1000000000000000000\n"), "line", "exceeds");
  expect_error(replace(kHex41, "$EndNodes", "$EndNode"), "line 23", "expected '$EndNodes', found '$EndNode'");
  expect_error(kHex41 + "$Comments\nno end\n", "line 29", "section $Comments has no $EndComments");
  expect_error(replace(kHex41, "70\n0 0 0", "40\n0 0 0"), "line 4", "duplicate node tag 40");
  // 2.2
  expect_error(replace(kHex22, "1 5 2 4 1", "1 199 2 4 1"), "line 17", "unknown element type 199");
  expect_error(replace(kHex22, "1 5 2 4 1 1 2", "1 5 2 4 1 9 2"), "line 17", "refers to node tag 9");
  expect_error(replace(kHex22, "$Nodes\n8\n", "$Nodes\n800000000000\n"), "line", "exceeds");
  expect_error(replace(kHex22, "7 1 1 1", "7 1 1 inf"), "line 12", "non-finite");
  expect_error(replace(kHex22, "$Elements\n1\n", "$Elements\n2\n"), "line", "expected an integer");
  expect_error(replace(kHex22, "2.2 0 8", "2.2 0 4"), "line 2", "data size must be 8");
}

TEST(ReadMsh, MalformedBinaryInputsThrowWithByte) {
  const std::string good = binary41(false);
  ASSERT_NO_THROW(read_msh(good, "good.msh"));
  // truncated anywhere inside the binary data
  for (std::size_t cut : {good.size() - 20, good.size() / 2, good.find("$Nodes") + 12}) {
    SCOPED_TRACE(cut);
    expect_error(good.substr(0, cut), "byte", "");
  }
  // a node count of 10^18 must be refused before allocating
  std::string huge = good;
  const std::size_t nodes_at = huge.find("$Nodes\n") + 7;
  const std::uint64_t big = 1000000000000000000ull;
  std::memcpy(&huge[nodes_at + 8], &big, 8);
  expect_error(huge, "byte", "node count 1000000000000000000 exceeds");
  // an element type that does not exist
  std::string type = good;
  const std::size_t el_at = type.find("$Elements\n") + 10 + 32 + 8;
  const std::int32_t t77 = 77;
  std::memcpy(&type[el_at], &t77, 4);
  expect_error(type, "byte " + std::to_string(el_at - 8), "unknown element type 77");
  // a hex node tag that does not exist
  std::string tag = good;
  const std::uint64_t t99 = 99;
  std::memcpy(&tag[el_at + 4 + 8 + 8], &t99, 8);
  expect_error(tag, "byte " + std::to_string(el_at + 12), "refers to node tag 99");
  // NaN coordinate
  std::string nan = good;
  const double q = std::nan("");
  const std::size_t xyz_at = nodes_at + 32 + 20 + 64;
  std::memcpy(&nan[xyz_at + 8], &q, 8);
  expect_error(nan, "byte " + std::to_string(xyz_at), "non-finite node coordinate");
  // bad endianness marker
  std::string marker = good;
  marker[good.find("4.1 1 8\n") + 8] = 7;
  expect_error(marker, "byte", "endianness marker");
  // missing $EndElements
  expect_error(good.substr(0, good.rfind("$EndElements")), "byte", "expected '$EndElements'");
}

// Two hexes sharing a face, binary, in either byte order: 4.1 with the 12
// nodes in two blocks (tags 101..112) and both hexes in one block, or 2.2
// with one node record (tag, x, y, z) each. `at` receives the offsets of the
// first coordinate of the first node block (4.1) or the first node record
// (2.2), and of the first element record.
struct BinaryTwoHexes {
  std::string bytes;
  std::size_t nodes_at = 0, elements_at = 0;
};

BinaryTwoHexes binary_two_hexes(bool v22, bool big_endian) {
  BinaryTwoHexes f;
  std::string& s = f.bytes;
  auto put = [&](const void* p, std::size_t n) {
    std::string b(static_cast<const char*>(p), n);
    const std::uint32_t one = 1;
    const bool host_big = *reinterpret_cast<const unsigned char*>(&one) == 0;
    if (host_big != big_endian) std::reverse(b.begin(), b.end());
    s += b;
  };
  auto i32 = [&](std::int32_t v) { put(&v, 4); };
  auto u64 = [&](std::uint64_t v) { put(&v, 8); };
  auto f64 = [&](double v) { put(&v, 8); };
  double xyz[12][3];
  for (int i = 0; i < 12; ++i) {
    xyz[i][0] = i % 2 + (i >= 8 ? 0.0 : 0.0);
    xyz[i][1] = (i / 2) % 2;
    xyz[i][2] = i / 4;
  }
  const int hexes[2][8] = {{0, 1, 3, 2, 4, 5, 7, 6}, {4, 5, 7, 6, 8, 9, 11, 10}};
  s = v22 ? "$MeshFormat\n2.2 1 8\n" : "$MeshFormat\n4.1 1 8\n";
  i32(1);
  s += "\n$EndMeshFormat\n$Nodes\n";
  if (v22) {
    s += "12\n";
    f.nodes_at = s.size();
    for (int i = 0; i < 12; ++i) {
      i32(101 + i);
      for (double c : xyz[i]) f64(c);
    }
    s += "\n$EndNodes\n$Elements\n2\n";
    i32(5), i32(2), i32(2);
    f.elements_at = s.size();
    for (int h = 0; h < 2; ++h) {
      i32(h + 1), i32(7), i32(1);
      for (int lv : hexes[h]) i32(101 + lv);
    }
  } else {
    u64(2), u64(12), u64(101), u64(112);
    i32(3), i32(1), i32(0), u64(8);
    for (int i = 0; i < 8; ++i) u64(101 + i);
    f.nodes_at = s.size();
    for (int i = 0; i < 8; ++i)
      for (double c : xyz[i]) f64(c);
    i32(3), i32(1), i32(0), u64(4);
    for (int i = 8; i < 12; ++i) u64(101 + i);
    for (int i = 8; i < 12; ++i)
      for (double c : xyz[i]) f64(c);
    s += "\n$EndNodes\n$Elements\n";
    u64(1), u64(2), u64(1), u64(2);
    i32(3), i32(1), i32(5), u64(2);
    f.elements_at = s.size();
    for (int h = 0; h < 2; ++h) {
      u64(h + 1);
      for (int lv : hexes[h]) u64(101 + lv);
    }
  }
  s += "\n$EndElements\n";
  return f;
}

// The binary reader takes whole blocks of fixed-width records at once; its
// errors must still name the byte of the offending value, and a file cut
// anywhere must give an Error, never a crash or a mesh.
TEST(ReadMsh, BinaryBlocksNameTheOffendingByte) {
  for (bool v22 : {false, true})
    for (bool big : {false, true}) {
      SCOPED_TRACE(std::string(v22 ? "2.2" : "4.1") + (big ? " big-endian" : " little-endian"));
      const BinaryTwoHexes f = binary_two_hexes(v22, big);
      HexMesh m = read_msh(f.bytes, "two.msh");
      ASSERT_EQ(m.nverts(), 12);
      ASSERT_EQ(m.nhexes(), 2);
      EXPECT_EQ(m.hexes[1], (std::array<int, 8>{4, 5, 7, 6, 8, 9, 11, 10}));
      for (int v = 0; v < 12; ++v) {
        const std::size_t at = v22 ? f.nodes_at + 28 * v + 4 : f.nodes_at + 24 * v + (v >= 8 ? 20 + 32 : 0);
        EXPECT_EQ(m.source->coord_spans[v].offset, at) << v;
        EXPECT_EQ(m.points[v], Eigen::Vector3d(v % 2, (v / 2) % 2, v / 4)) << v;
      }
      // a NaN in the third node's z: the error names that node's first byte
      std::string nan = f.bytes;
      const std::size_t node2 = m.source->coord_spans[2].offset;
      nan[node2 + 16 + (big ? 0 : 7)] = 0x7f;
      nan[node2 + 16 + (big ? 1 : 6)] = static_cast<char>(0xf8);
      expect_error(nan, "byte " + std::to_string(node2), "non-finite node coordinate");
      // the second hex's fourth node tag unknown: the error names the element
      std::string missing = f.bytes;
      const std::size_t rec = v22 ? 4 * (3 + 8) : 8 * 9;
      const std::size_t tag_at = f.elements_at + rec + (v22 ? 4 * (3 + 3) : 8 * 4);
      missing[tag_at + (big ? (v22 ? 3 : 7) : 0)] = 99;
      expect_error(missing, "byte " + std::to_string(f.elements_at + rec), "refers to node tag 99");
      if (v22) {
        // a negative node tag in the second element's record
        std::string eneg = f.bytes;
        const std::size_t etag_at = f.elements_at + rec + 4 * (3 + 5);
        for (int k = 0; k < 4; ++k) eneg[etag_at + k] = static_cast<char>(0xff);
        expect_error(eneg, "byte " + std::to_string(etag_at), "element node tag is negative: -1");
        // a negative node tag in the fifth record
        std::string neg = f.bytes;
        const std::size_t tag4 = f.nodes_at + 28 * 4;
        for (int k = 0; k < 4; ++k) neg[tag4 + k] = static_cast<char>(0xff);
        expect_error(neg, "byte " + std::to_string(tag4), "node tag is negative: -1");
      }
      for (std::size_t cut = f.bytes.find("$Nodes"); cut < f.bytes.size() - 1; ++cut) {
        SCOPED_TRACE(cut);
        EXPECT_THROW(read_msh(f.bytes.substr(0, cut), "cut.msh"), Error);
      }
    }
}

// Binary 4.x element records stay in the file's bytes; msh_load_elements
// decodes them (either byte order) to what a text file of the same mesh
// gives, and a conversion (which loads them) reads back to the same mesh.
TEST(ReadMsh, BinaryElementRecordsStayInTheSourceUntilLoaded) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big-endian" : "little-endian");
    const BinaryTwoHexes f = binary_two_hexes(false, big);
    HexMesh m = read_msh(f.bytes, "two.msh");
    const MshModel& md = *static_cast<const MshModel*>(m.source->model.get());
    ASSERT_TRUE(msh_elements_in_source(md));
    const MshElementBlock& b = md.elements[0][0];
    EXPECT_TRUE(b.tags.empty());
    EXPECT_TRUE(b.nodes.empty());
    EXPECT_EQ(b.size(), 2u);
    EXPECT_EQ(b.source_at, f.elements_at);
    MshModel full = md;
    msh_load_elements(full, m.source->bytes);
    EXPECT_FALSE(msh_elements_in_source(full));
    const MshElementBlock& fb = full.elements[0][0];
    EXPECT_EQ(fb.tags, (std::vector<std::uint64_t>{1, 2}));
    ASSERT_EQ(fb.nodes.size(), 16u);
    EXPECT_EQ(fb.nodes[8], 105u);
    EXPECT_EQ(fb.nodes[15], 111u);
    HexMesh text = read_msh(write_msh(m, 41, 0), "text.msh");
    EXPECT_EQ(text.points, m.points);
    EXPECT_EQ(text.hexes, m.hexes);
    const MshModel& tm = *static_cast<const MshModel*>(text.source->model.get());
    EXPECT_FALSE(msh_elements_in_source(tm));
    EXPECT_EQ(tm.elements[0][0].tags, fb.tags);
    EXPECT_EQ(tm.elements[0][0].nodes, fb.nodes);
    // the loaded model emits the bytes the text file's model emits
    EXPECT_TRUE(write_msh(text, 41, 1) == msh_emit(full, m.points, 41, true));
  }
}

// read_msh(std::string&&) keeps the very buffer it was given as the
// source bytes (no copy of the file) and reads the same mesh.
TEST(ReadMsh, TakesOverMovedBytes) {
  for (bool v22 : {false, true}) {
    const std::string copy = binary_two_hexes(v22, false).bytes;
    std::string bytes = copy;
    const char* buffer = bytes.data();
    HexMesh a = read_msh(copy, "a.msh");
    HexMesh b = read_msh(std::move(bytes), "b.msh");
    EXPECT_EQ(b.source->bytes.data(), buffer);
    EXPECT_TRUE(b.source->bytes == copy);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.hexes, b.hexes);
    EXPECT_TRUE(write_msh(b, 41, 0) == write_msh(a, 41, 0));
  }
}

// A moved node of a binary file is written back in the file's byte order,
// in its own 24 bytes only (write_msh patches binary sources itself).
TEST(ReadMsh, MovedNodeIsPatchedInTheSourceByteOrder) {
  for (bool v22 : {false, true})
    for (bool big : {false, true}) {
      SCOPED_TRACE(std::string(v22 ? "2.2" : "4.1") + (big ? " big-endian" : " little-endian"));
      const std::string bytes = binary_two_hexes(v22, big).bytes;
      HexMesh m = read_msh(bytes, "two.msh");
      m.points[9] = Eigen::Vector3d(0.25, -1.5, 1e300);
      const std::string out = write_msh(m);
      ASSERT_EQ(out.size(), bytes.size());
      const std::size_t at = m.source->coord_spans[9].offset;
      EXPECT_EQ(out.compare(0, at, bytes, 0, at), 0);
      EXPECT_EQ(out.compare(at + 24, std::string::npos, bytes, at + 24, std::string::npos), 0);
      HexMesh back = read_msh(out, "back.msh");
      EXPECT_EQ(back.source->big_endian, big);
      EXPECT_EQ(back.points, m.points);
    }
}

TEST(ReadMsh, SharedDataFilesRead) {
  namespace fs = std::filesystem;
  if (!fs::exists(HEXFRAME_SHARED_DATA)) GTEST_SKIP() << "no " << HEXFRAME_SHARED_DATA;
  int n = 0;
  for (const auto& e : fs::directory_iterator(HEXFRAME_SHARED_DATA)) {
    if (e.path().extension() != ".msh") continue;
    SCOPED_TRACE(e.path().string());
    HexMesh m = read_msh(test::read_text(e.path().string()), e.path().string());
    EXPECT_GT(m.nhexes(), 0);
    EXPECT_NO_THROW(validate_mesh(m, e.path().string()));
    ++n;
  }
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace hexframe

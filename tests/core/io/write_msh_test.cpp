// write_msh: unchanged round trips are byte-identical, a moved node changes
// only its own coordinates, version/mode conversions are read by Gmsh to the
// same nodes, elements, physical groups, periodic links and views, and meshes
// with no MSH source come out as a clean 4.1 file Gmsh reads. Files are made
// by Gmsh at test time; Gmsh's own reading is the reference (through
// /usr/bin/python3 and the gmsh module).
#include "hexframe/io/write_msh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hexframe/api.h"
#include "hexframe/io/msh_model.h"
#include "hexframe/io/read_msh.h"
#include "hexframe/util/error.h"
#include "support/mesh_builders.h"
#include "support/msh_samples.h"
#include "support/temp_dir.h"

namespace hexframe {
namespace {

// For each pair of arguments IN OUT: Gmsh opens IN and writes to OUT one line
// per node (N tag x y z, shortest repr), element (E tag type nodes), physical
// group (G dim tag name: elements), periodic link (P dim tag master: node
// pairs) and view (V name: tag values), sorted.
const char* kDump = R"PY(
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.option.setNumber("General.AbortOnError", 0)
args = sys.argv[1:]
for i in range(0, len(args), 2):
    gmsh.clear()
    lines = []
    try:
        gmsh.open(args[i])
    except Exception as e:
        open(args[i + 1], "w").write("ERROR " + str(e) + "\n")
        continue
    tags, coord, _ = gmsh.model.mesh.getNodes()
    for k, t in enumerate(tags):
        lines.append("N %d %r %r %r" % (t, coord[3*k], coord[3*k+1], coord[3*k+2]))
    types, etags, enodes = gmsh.model.mesh.getElements()
    for ty, et, en in zip(types, etags, enodes):
        n = len(en) // len(et) if len(et) else 0
        for k, t in enumerate(et):
            lines.append("E %d %d %s" % (t, ty, " ".join(str(x) for x in en[n*k:n*k+n])))
    for dim, ptag in gmsh.model.getPhysicalGroups():
        s = set()
        for ent in gmsh.model.getEntitiesForPhysicalGroup(dim, ptag):
            _, et, _ = gmsh.model.mesh.getElements(dim, ent)
            for a in et: s.update(int(x) for x in a)
        lines.append("G %d %d %s: %s" % (dim, ptag, gmsh.model.getPhysicalName(dim, ptag), " ".join(str(x) for x in sorted(s))))
    for dim, tag in gmsh.model.getEntities():
        try:
            master, nt, ntm, aff = gmsh.model.mesh.getPeriodicNodes(dim, tag)
        except Exception:
            continue
        if master != tag and len(nt):
            pairs = sorted(zip((int(x) for x in nt), (int(x) for x in ntm)))
            lines.append("P %d %d %d: %s" % (dim, tag, master, " ".join("%d-%d" % p for p in pairs)))
    for k, v in enumerate(gmsh.view.getTags()):
        kind, dtags, data, time, ncomp = gmsh.view.getModelData(v, 0)
        name = gmsh.option.getString("View[%d].Name" % k)
        vals = sorted((int(t), tuple(d)) for t, d in zip(dtags, data))
        lines.append("V %s %s: %s" % (name, kind, " ".join("%d=%r" % (t, d) for t, d in vals)))
    gmsh.view.remove
    for v in gmsh.view.getTags(): gmsh.view.remove(v)
    open(args[i + 1], "w").write("\n".join(sorted(lines)) + "\n")
gmsh.finalize()
)PY";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class WriteMshGmshFiles : public test::MshSampleFiles {
 protected:
  static void SetUpTestSuite() {
    MshSampleFiles::SetUpTestSuite();
    if (dir_) test::write_text(dir_->file("dump.py"), kDump);
  }
  static HexMesh read(const std::string& p) { return read_msh(test::read_text(p), p); }

  // Gmsh's view of each file (one batch run): file -> sorted dump lines.
  // The dumps go to the test's own directory, never beside the files (some
  // are the read-only published meshes of ../shared).
  static std::map<std::string, std::vector<std::string>> dump(const std::vector<std::string>& files) {
    std::string cmd = std::string(test::kPython) + " " + dir_->file("dump.py");
    std::vector<std::string> dumps;
    for (const auto& f : files) {
      dumps.push_back(dir_->file("dump_" + std::to_string(dumps.size()) + ".txt"));
      cmd += " " + f + " " + dumps.back();
    }
    std::string out;
    EXPECT_EQ(test::run(cmd, &out), 0) << out;
    std::map<std::string, std::vector<std::string>> result;
    for (std::size_t i = 0; i < files.size(); ++i) result[files[i]] = lines_of(test::read_text(dumps[i]));
    return result;
  }

};

const std::vector<std::string> kKinds = {"box", "periodic", "partitioned", "order2", "hexdom", "sparse", "view"};
const std::vector<std::string> kVariants = {"41_asc", "41_bin", "40_asc", "22_asc", "22_bin"};

int variant_version(const std::string& v) { return std::stoi(v.substr(0, 2)); }
bool variant_binary(const std::string& v) { return v.find("bin") != std::string::npos; }

TEST_F(WriteMshGmshFiles, UnchangedRoundTripIsByteIdentical) {
  for (const auto& kind : kKinds)
    for (const auto& var : kVariants) {
      SCOPED_TRACE(kind + "_" + var);
      const std::string bytes = test::read_text(path(kind, var));
      HexMesh m = read_msh(bytes, path(kind, var));
      EXPECT_TRUE(write_msh(m) == bytes);
      EXPECT_TRUE(write_msh(m, variant_version(var), variant_binary(var) ? 1 : 0) == bytes);
    }
}

// The index of a vertex of hex 0 that is not on the boundary, else vertex 0.
int some_vertex(const HexMesh& m) { return m.nhexes() > 0 ? m.hexes[m.nhexes() / 2][6] : 0; }

TEST_F(WriteMshGmshFiles, MovedNodeChangesOnlyThatNode) {
  std::vector<std::string> files;
  struct Case {
    std::string src, out, tag;
    Eigen::Vector3d p;
  };
  std::vector<Case> cases;
  for (const std::string kind : {"box", "periodic", "sparse", "hexdom", "view"})
    for (const auto& var : kVariants) {
      SCOPED_TRACE(kind + "_" + var);
      const std::string src = path(kind, var);
      const std::string bytes = test::read_text(src);
      HexMesh m = read_msh(bytes, src);
      const int v = some_vertex(m);
      m.points[v] += Eigen::Vector3d(1.0 / 3, -0.02, 1e-17 + 0.1);
      const std::string out = write_msh(m);
      const CoordSpan sp = m.source->coord_spans[v];
      // every byte outside the node's span is unchanged
      ASSERT_GE(out.size(), sp.offset);
      EXPECT_EQ(out.compare(0, sp.offset, bytes, 0, sp.offset), 0);
      const std::size_t tail = bytes.size() - sp.offset - sp.length;
      ASSERT_GE(out.size(), tail);
      EXPECT_EQ(out.compare(out.size() - tail, tail, bytes, bytes.size() - tail, tail), 0);
      if (m.source->binary) {
        EXPECT_EQ(out.size(), bytes.size());
      }
      // read back: the moved node exactly where it was put, the rest unchanged
      HexMesh back = read_msh(out, "out.msh");
      ASSERT_EQ(back.nverts(), m.nverts());
      for (int w = 0; w < m.nverts(); ++w) ASSERT_EQ(back.points[w], m.points[w]) << w;
      EXPECT_EQ(back.hexes, m.hexes);
      const std::string dst = dir_->file("moved_" + kind + "_" + var + ".msh");
      test::write_text(dst, out);
      // the node's tag, to find its line in Gmsh's dump
      std::uint64_t tag = 0;
      for (const auto& sec : static_cast<const MshModel*>(m.source->model.get())->nodes)
        for (const auto& b : sec)
          if (v >= static_cast<int>(b.first) && v < static_cast<int>(b.first + b.tags.size())) tag = b.tags[v - b.first];
      cases.push_back({src, dst, "N " + std::to_string(tag) + " ", m.points[v]});
      files.push_back(src);
      files.push_back(dst);
    }
  auto dumps = dump(files);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.out);
    const auto& a = dumps[c.src];
    const auto& b = dumps[c.out];
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 0u);
    EXPECT_EQ(a[0].rfind("ERROR", 0), std::string::npos) << a[0];
    int differing = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] == b[i]) continue;
      ++differing;
      EXPECT_EQ(b[i].rfind(c.tag, 0), 0u) << b[i];
      Eigen::Vector3d q;
      ASSERT_EQ(std::sscanf(b[i].c_str() + c.tag.size(), "%lf %lf %lf", &q.x(), &q.y(), &q.z()), 3);
      EXPECT_EQ(q, c.p);
    }
    EXPECT_EQ(differing, 1);
  }
}

// Gmsh reads source and converted file to the same nodes, elements, physical
// groups, periodic links and views.
TEST_F(WriteMshGmshFiles, VersionConversionsReadByGmshToTheSameModel) {
  struct Case {
    std::string src, out;
    int filter;  // 0 compare all, 1 without point periodic links, 2 nodes and hexes
  };
  std::vector<Case> cases;
  std::vector<std::string> files;
  for (const auto& kind : kKinds)
    for (const auto& var : kVariants) {
      const std::string src = path(kind, var);
      HexMesh m = read(src);
      files.push_back(src);
      for (const auto& target : kVariants) {
        if (target == var) continue;
        const int version = variant_version(target);
        const bool binary = variant_binary(target);
        const std::string out = dir_->file("conv_" + kind + "_" + var + "_to_" + target + ".msh");
        test::write_text(out, write_msh(m, version, binary ? 1 : 0));
        // Partitioned meshes across 2.2 <-> 4.x: the nodes and volume
        // elements survive, but reading 2.2 partition tags Gmsh rebuilds
        // partition entities and adds their boundary elements and groups (its
        // own 4.1 -> 2.2 conversion does not keep the groups either), and
        // ghost cells are negative partition tags in 2.2: compare nodes and
        // distinct hexes.
        const bool across = (version == 22) != (var.compare(0, 2, "22") == 0);
        const int filter = kind == "partitioned" && across ? 2 : version == 22 && var[0] == '4' ? 1 : 0;
        cases.push_back({src, out, filter});
        files.push_back(out);
      }
    }
  auto dumps = dump(files);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.out);
    auto a = dumps[c.src];
    auto b = dumps[c.out];
    auto drop = [](std::vector<std::string>& v, bool (*bad)(const std::string&)) {
      v.erase(std::remove_if(v.begin(), v.end(), bad), v.end());
    };
    if (c.filter == 1) {
      // 4.x -> 2.2: the file keeps every periodic link (read_msh reads them
      // back, see ConversionKeepsTheParsedModel), but Gmsh's 2.2 reader keeps
      // links only on entities that own elements, and with SaveAll=0 the
      // points and curves own none: it drops the point and curve links.
      auto bad = [](const std::string& l) { return l.rfind("P 0 ", 0) == 0 || l.rfind("P 1 ", 0) == 0; };
      drop(a, bad);
      drop(b, bad);
    } else if (c.filter == 2) {
      auto bad = [](const std::string& l) {
        if (l[0] == 'N') return false;
        if (l[0] != 'E') return true;
        std::istringstream in(l.substr(2));
        long long tag = 0;
        int type = 0;
        in >> tag >> type;
        return type != 5;
      };
      drop(a, bad);
      drop(b, bad);
      // ghost cells come back as second copies of their hexes in 4.1 only
      a.erase(std::unique(a.begin(), a.end()), a.end());
      b.erase(std::unique(b.begin(), b.end()), b.end());
    }
    ASSERT_GT(a.size(), 0u);
    EXPECT_EQ(a[0].rfind("ERROR", 0), std::string::npos) << a[0];
    if (a != b) {
      std::vector<std::string> only_a, only_b;
      std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(only_a));
      std::set_difference(b.begin(), b.end(), a.begin(), a.end(), std::back_inserter(only_b));
      ADD_FAILURE() << only_a.size() << " lines only in the source, e.g. "
                    << (only_a.empty() ? "" : only_a[0].substr(0, 200)) << "\n"
                    << only_b.size() << " only in the output, e.g. " << (only_b.empty() ? "" : only_b[0].substr(0, 200));
    }
  }
}

// The small published meshes, converted to every other version and mode,
// read by Gmsh to the same model as the original.
TEST_F(WriteMshGmshFiles, SharedDataConversionsReadByGmshToTheSameModel) {
  namespace fs = std::filesystem;
  if (!fs::exists(HEXFRAME_SHARED_DATA)) GTEST_SKIP() << "no " << HEXFRAME_SHARED_DATA;
  std::vector<std::pair<std::string, std::string>> cases;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(HEXFRAME_SHARED_DATA)) {
    if (e.path().extension() != ".msh" || fs::file_size(e.path()) > 2000000) continue;
    const std::string src = e.path().string();
    HexMesh m = read(src);
    files.push_back(src);
    for (const auto& target : kVariants) {
      const std::string out = dir_->file("shared_" + e.path().stem().string() + "_" + target + ".msh");
      test::write_text(out, write_msh(m, variant_version(target), variant_binary(target) ? 1 : 0));
      cases.emplace_back(src, out);
      files.push_back(out);
    }
  }
  if (cases.empty()) GTEST_SKIP() << "no small .msh in " << HEXFRAME_SHARED_DATA;
  auto dumps = dump(files);
  for (const auto& [src, out] : cases) {
    SCOPED_TRACE(out);
    ASSERT_GT(dumps[src].size(), 0u);
    EXPECT_EQ(dumps[src][0].rfind("ERROR", 0), std::string::npos);
    EXPECT_TRUE(dumps[src] == dumps[out]);
  }
}

TEST_F(WriteMshGmshFiles, ConversionKeepsTheParsedModel) {
  // What survives a version change, seen by read_msh itself.
  HexMesh m = read(path("periodic", "41_asc"));
  const MshModel& md = *static_cast<const MshModel*>(m.source->model.get());
  for (const auto& target : kVariants) {
    SCOPED_TRACE(target);
    const std::string out = write_msh(m, variant_version(target), variant_binary(target) ? 1 : 0);
    HexMesh back = read_msh(out, "conv.msh");
    const MshModel& bd = *static_cast<const MshModel*>(back.source->model.get());
    EXPECT_EQ(back.points, m.points);
    EXPECT_EQ(back.hexes, m.hexes);
    EXPECT_EQ(back.quads, m.quads);
    ASSERT_EQ(bd.periodic.size(), 1u);
    EXPECT_EQ(bd.periodic[0].size(), md.periodic[0].size());
    ASSERT_EQ(bd.physical_names.size(), 1u);
    EXPECT_EQ(bd.physical_names[0].size(), 2u);
    if (variant_version(target) == 22) {
      EXPECT_TRUE(bd.entities.empty());  // 2.2 has no $Entities
      for (int t : back.hex_tags) EXPECT_EQ(t, 7);  // the physical group
    } else {
      ASSERT_EQ(bd.entities.size(), 1u);
      EXPECT_EQ(bd.entities[0].size(), md.entities[0].size());
      EXPECT_EQ(back.hex_tags, m.hex_tags);
      // parametric coordinates of curve and surface nodes survive 4.x <-> 4.x
      std::size_t np = 0, bp = 0;
      for (const auto& b : md.nodes[0]) np += b.params.size();
      for (const auto& b : bd.nodes[0]) bp += b.params.size();
      EXPECT_EQ(bp, np);
    }
  }
}

TEST_F(WriteMshGmshFiles, MeshWithoutSourceIsWrittenAsClean41) {
  HexMesh m = test::make_grid(2, 2, 1);
  m.hex_tags = {1, 1, 2, 2};
  m.quads = {{0, 3, 4, 1}, {1, 4, 5, 2}};
  m.quad_tags = {5, 5};
  std::vector<std::string> files;
  for (const auto& target : kVariants) {
    if (target == "40_asc") continue;
    SCOPED_TRACE(target);
    const std::string out = target == "41_asc" ? write_msh(m) : write_msh(m, variant_version(target), variant_binary(target));
    if (target == "41_asc") {
      EXPECT_EQ(out.rfind("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n", 0), 0u);
    }
    HexMesh back = read_msh(out, "clean.msh");
    EXPECT_EQ(back.points, m.points);
    EXPECT_EQ(back.hexes, m.hexes);
    EXPECT_EQ(back.quads, m.quads);
    if (target[0] == '4') {
      EXPECT_EQ(back.hex_tags, m.hex_tags);
      EXPECT_EQ(back.quad_tags, m.quad_tags);
    }
    const std::string f = dir_->file("clean_" + target + ".msh");
    test::write_text(f, out);
    files.push_back(f);
  }
  auto dumps = dump(files);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const auto& d = dumps[f];
    EXPECT_EQ(std::count_if(d.begin(), d.end(), [](const std::string& l) { return l[0] == 'N'; }), 18);
    EXPECT_EQ(std::count_if(d.begin(), d.end(), [](const std::string& l) { return l[0] == 'E'; }), 6);
    std::vector<std::string> groups;
    for (const auto& l : d)
      if (l[0] == 'G') groups.push_back(l);
    EXPECT_EQ(groups, (std::vector<std::string>{"G 2 5 : 5 6", "G 3 1 : 1 2", "G 3 2 : 3 4"}));
    EXPECT_EQ(d, dumps[files[0]]);
  }
}

TEST(WriteMsh, VerbatimSectionsFollowTheirMode) {
  const std::string text = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Nodes
1 1 1 1
0 1 0 1
1
0.5 0 0
$EndNodes
$Elements
1 1 1 1
0 1 15 1
1 1
$EndElements
$Comments
made by hand
$EndComments
$Parametrizations
0 0
$EndParametrizations
)";
  HexMesh m = read_msh(text, "raw.msh");
  EXPECT_EQ(write_msh(m), text);
  for (int version : {41, 22}) {
    const std::string bin = write_msh(m, version, 1);
    EXPECT_NE(bin.find("\n$Comments\nmade by hand\n$EndComments\n"), std::string::npos);
    // $Parametrizations holds mode-dependent numbers: not copied into binary
    EXPECT_EQ(bin.find("Parametrizations"), std::string::npos);
    HexMesh back = read_msh(bin, "raw_bin.msh");
    EXPECT_EQ(back.points, m.points);
  }
  EXPECT_EQ(write_msh(m, 22, 0).find("Parametrizations"), std::string::npos);
}

// 4.1 tags are size_t: a tag above 2^63 reads and survives 4.1 text and
// binary; 2.2 and 4.0 have int tags, so converting it is refused.
TEST(WriteMsh, SixtyFourBitTagsSurvive41AndAreRefusedBy22) {
  std::string text = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Nodes
1 2 1 18446744073709551615
0 1 0 2
1
18446744073709551615
0 0 0
1 0 0
$EndNodes
$Elements
1 1 1 1
1 1 1 1
9223372036854775809 1 18446744073709551615
$EndElements
)";
  HexMesh m = read_msh(text, "big_tags.msh");
  for (int binary : {0, 1}) {
    HexMesh back = read_msh(write_msh(m, 41, binary == 0 ? 1 : 0), "back.msh");
    MshModel md = *static_cast<const MshModel*>(back.source->model.get());
    EXPECT_EQ(msh_elements_in_source(md), binary == 0);  // binary: records left in the file
    msh_load_elements(md, back.source->bytes);
    EXPECT_EQ(md.nodes[0][0].tags[1], 18446744073709551615ull);
    EXPECT_EQ(md.elements[0][0].tags[0], 9223372036854775809ull);
    EXPECT_EQ(md.elements[0][0].nodes[1], 18446744073709551615ull);
  }
  EXPECT_THROW(write_msh(m, 22, 0), Error);
  EXPECT_THROW(write_msh(m, 22, 1), Error);
  EXPECT_THROW(write_msh(m, 40, 0), Error);
  // write_mesh (streamed) refuses it too, leaving neither the file nor a temporary
  test::TempDir dir;
  WriteOptions w;
  w.msh_version = 22;
  EXPECT_THROW(write_mesh(m, dir.file("big.msh"), w), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// write_msh_to hands out the bytes write_msh builds: in pieces of about
// 1 MB for a patched binary source (a moved node never split between two
// pieces), as one piece otherwise; and write_mesh writes them to the file.
TEST(WriteMsh, StreamedWriteGivesTheSameBytes) {
  HexMesh grid = test::make_grid(34, 34, 34);  // 42875 nodes: a 4 MB binary file
  const std::string bin = write_msh(grid, 41, 1);
  HexMesh m = read_msh(bin, "grid.msh");
  ASSERT_GT(bin.size(), 3u << 20);
  for (int step : {0, 1, 7}) {  // no node moved, every node, every 7th
    SCOPED_TRACE(step);
    HexMesh moved = m;
    if (step > 0)
      for (int v = 0; v < moved.nverts(); v += step) moved.points[v] += Eigen::Vector3d(1e-3, -2e-3, 0.5);
    for (const auto& [version, binary] : std::vector<std::pair<int, int>>{{0, -1}, {41, 1}, {41, 0}, {22, 1}}) {
      std::string streamed;
      std::size_t pieces = 0, largest = 0;
      write_msh_to(moved, version, binary, [&](const char* data, std::size_t n) {
        streamed.append(data, n);
        ++pieces;
        largest = std::max(largest, n);
      });
      EXPECT_TRUE(streamed == write_msh(moved, version, binary)) << version << " " << binary;
      if (binary != 0 && version != 22) {
        EXPECT_GT(pieces, 3u);
        EXPECT_LE(largest, (1u << 20) + 24);
      } else {
        EXPECT_EQ(pieces, 1u);
      }
    }
    test::TempDir dir;
    write_mesh(moved, dir.file("out.msh"));
    EXPECT_TRUE(test::read_text(dir.file("out.msh")) == write_msh(moved));
  }
}

TEST(WriteMsh, RejectsUnsupportedVersionsAndModes) {
  HexMesh m = test::make_grid(1, 1, 1);
  EXPECT_THROW(write_msh(m, 30), Error);
  EXPECT_THROW(write_msh(m, 40, 1), Error);
  EXPECT_NO_THROW(write_msh(m, 40, 0));
}

TEST(WriteMsh, SharedDataRoundTripIsByteIdentical) {
  namespace fs = std::filesystem;
  if (!fs::exists(HEXFRAME_SHARED_DATA)) GTEST_SKIP() << "no " << HEXFRAME_SHARED_DATA;
  int n = 0;
  for (const auto& e : fs::directory_iterator(HEXFRAME_SHARED_DATA)) {
    if (e.path().extension() != ".msh") continue;
    SCOPED_TRACE(e.path().string());
    const std::string bytes = test::read_text(e.path().string());
    HexMesh m = read_msh(bytes, e.path().string());
    EXPECT_TRUE(write_msh(m) == bytes);
    // one moved node comes back where it was put
    m.points[0] += Eigen::Vector3d(0.125, 0, 0);
    HexMesh back = read_msh(write_msh(m), "moved.msh");
    EXPECT_EQ(back.points, m.points);
    ++n;
  }
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace hexframe

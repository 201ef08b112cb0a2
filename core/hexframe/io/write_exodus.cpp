#include "hexframe/io/write_exodus.h"

#include <map>
#include <vector>

#include "hexframe/io/exodus_file.h"
#include "hexframe/util/error.h"

namespace hexframe {

#ifndef HEXFRAME_HAVE_EXODUS

std::string write_exodus(const HexMesh&) { throw Error("Exodus II needs a build with libexodusii"); }

#else

std::string write_exodus(const HexMesh& mesh) {
  const int n = mesh.nverts();
  std::vector<double> x(n), y(n), z(n);
  for (int v = 0; v < n; ++v) {
    x[v] = mesh.points[v].x();
    y[v] = mesh.points[v].y();
    z[v] = mesh.points[v].z();
  }
  // A source whose hexes were relabeled (reorient_hexes) is written anew.
  if (mesh.source && mesh.source->format == Format::Exodus && !mesh.source->hexes_relabeled) {
    const SourceFile& src = *mesh.source;
    bool moved = false;
    for (int v = 0; v < n && !moved; ++v) moved = mesh.points[v] != src.points[v];
    if (!moved) return src.bytes;
    ExodusFile f(src.bytes, src.path, /*write=*/true);
    f.check(ex_put_coord(f.id(), x.data(), y.data(), z.data()), "writing the coordinates");
    return f.bytes();
  }
  const std::string name = mesh.source ? mesh.source->path : std::string("mesh");
  ExodusFile f("", name, /*write=*/true, /*create=*/true);
  const int id = f.id();
  // Blocks by tag, in order of first appearance.
  std::vector<int> tags;
  std::map<int, std::vector<int>> by_tag;
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const int t = mesh.hex_tags.empty() || mesh.hex_tags[h] <= 0 ? 1 : mesh.hex_tags[h];
    if (!by_tag.count(t)) tags.push_back(t);
    by_tag[t].push_back(h);
  }
  std::vector<int> fixed;
  for (int v = 0; v < n; ++v)
    if (mesh.vert_is_locked(v)) fixed.push_back(v + 1);
  f.check(ex_put_init(id, "hexframe", 3, n, mesh.nhexes(), static_cast<int>(tags.size()), fixed.empty() ? 0 : 1, 0),
          "writing the header");
  f.check(ex_put_coord(id, x.data(), y.data(), z.data()), "writing the coordinates");
  for (int t : tags) {
    const std::vector<int>& hs = by_tag[t];
    f.check(ex_put_elem_block(id, t, "HEX8", static_cast<int>(hs.size()), 8, 0), "writing a block");
    std::vector<int> conn;
    conn.reserve(hs.size() * 8);
    for (int h : hs)
      for (int v : mesh.hexes[h]) conn.push_back(v + 1);
    f.check(ex_put_elem_conn(id, t, conn.data()), "writing a block's connectivity");
  }
  if (!fixed.empty()) {
    f.check(ex_put_node_set_param(id, 1, static_cast<int>(fixed.size()), 0), "writing the fixed node set");
    f.check(ex_put_node_set(id, 1, fixed.data()), "writing the fixed node set");
    char set_name[] = "fixed";
    char* names[] = {set_name};
    f.check(ex_put_names(id, EX_NODE_SET, names), "naming the fixed node set");
  }
  return f.bytes();
}

#endif

}  // namespace hexframe

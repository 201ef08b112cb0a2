#include "hexframe/io/patch_coordinates.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <numeric>

#include "hexframe/util/assert.h"
#include "hexframe/util/byte_order.h"

namespace hexframe {

std::string format_point(const Eigen::Vector3d& p, const char* separator) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.17g%s%.17g%s%.17g", p.x(), separator, p.y(), separator, p.z());
  return buf;
}

void append_int(std::string& out, long long value) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void point_bytes(const Eigen::Vector3d& p, bool big_endian, char out[24]) {
  const double xyz[3] = {p.x(), p.y(), p.z()};
  std::memcpy(out, xyz, 24);
  if (big_endian != host_big_endian())
    for (int k = 0; k < 3; ++k) std::reverse(out + 8 * k, out + 8 * k + 8);
}

std::string patch_coordinates(const HexMesh& mesh, const char* separator) {
  HF_ASSERT(mesh.source != nullptr);
  const SourceFile& src = *mesh.source;
  HF_ASSERT(src.coord_spans.size() == mesh.points.size());
  HF_ASSERT(src.points.size() == mesh.points.size());

  std::vector<int> moved;
  for (int v = 0; v < mesh.nverts(); ++v)
    if (mesh.points[v] != src.points[v]) moved.push_back(v);
  if (moved.empty()) return src.bytes;

  if (src.binary) {
    std::string out = src.bytes;
    for (int v : moved) {
      HF_ASSERT(src.coord_spans[v].offset + 24 <= out.size());
      point_bytes(mesh.points[v], src.big_endian, &out[src.coord_spans[v].offset]);
    }
    return out;
  }

  // Text: splice in file order so the output is built in one pass.
  std::sort(moved.begin(), moved.end(), [&](int a, int b) {
    return src.coord_spans[a].offset < src.coord_spans[b].offset;
  });
  std::string out;
  out.reserve(src.bytes.size() + moved.size() * 40);
  std::size_t at = 0;
  for (int v : moved) {
    const CoordSpan& s = src.coord_spans[v];
    HF_ASSERT(s.offset >= at && s.offset + s.length <= src.bytes.size());
    out.append(src.bytes, at, s.offset - at);
    out += format_point(mesh.points[v], separator);
    at = s.offset + s.length;
  }
  out.append(src.bytes, at, std::string::npos);
  return out;
}

}  // namespace hexframe

#include "hexframe/io/read_exodus.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "hexframe/io/check_netcdf.h"
#include "hexframe/io/exodus_file.h"
#include "hexframe/io/element_loss.h"
#include "hexframe/util/error.h"

namespace hexframe {

#ifndef HEXFRAME_HAVE_EXODUS

bool have_exodus() { return false; }

HexMesh read_exodus(const std::string&, const std::string& name) {
  throw Error(name + ": Exodus II needs a build with libexodusii");
}

#else

bool have_exodus() { return true; }

namespace {

std::string upper(std::string s) {
  for (char& c : s)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return s;
}

bool is_hex8(const std::string& type, int npe) {
  return npe == 8 && (type.rfind("HEX", 0) == 0);
}

bool is_3d(const std::string& type) {
  for (const char* p : {"HEX", "TETRA", "TET", "WEDGE", "PYRAMID", "PYRA", "NFACED"})
    if (type.rfind(p, 0) == 0) return true;
  return false;
}

const NetcdfVariable* find_variable(const NetcdfHeader& header, const std::string& var) {
  for (const NetcdfVariable& v : header.variables)
    if (v.name == var) return &v;
  return nullptr;
}

// libexodusii's ex_get_elem_block strcpy()s from an uninitialised buffer
// when block k (not a NULL block: eb_status 0) lacks its "num_el_in_blk<k>"
// dimension, its "connect<k>" variable or that variable's "elem_type" text
// (found by fuzzing, seen by valgrind; under ASan it corrupted the heap):
// all are checked in the header first. Only for netCDF classic (an empty
// header otherwise).
void check_block(const NetcdfHeader& header, const std::string& bytes, int k, int id, const std::string& name) {
  if (header.variables.empty()) return;
  const std::string block = name + ": element block " + std::to_string(id);
  const NetcdfVariable* status = find_variable(header, "eb_status");
  if (!status || status->type != 4 || status->record || status->bytes < 4 * static_cast<std::uint64_t>(k))
    throw Error(block + ": no eb_status entry for it");
  const std::size_t at = static_cast<std::size_t>(status->begin) + 4 * (k - 1);
  if (bytes.compare(at, 4, std::string(4, '\0')) == 0) return;  // a NULL block: the library reads nothing
  const std::string k_text = std::to_string(k);
  if (std::find(header.dimensions.begin(), header.dimensions.end(), "num_el_in_blk" + k_text) ==
      header.dimensions.end())
    throw Error(block + " has no dimension num_el_in_blk" + k_text);
  const std::string conn = "connect" + k_text;
  const NetcdfVariable* v = find_variable(header, conn);
  if (!v) throw Error(block + " has no connectivity variable " + conn);
  for (const NetcdfAttribute& a : v->attributes)
    if (a.name == "elem_type" && a.type == 2 && a.count >= 1 && a.count <= MAX_STR_LENGTH + 1) return;
  throw Error(block + " has no element type (\"elem_type\" of " + conn + ", text of at most " +
              std::to_string(MAX_STR_LENGTH + 1) + " bytes)");
}

// libexodusii reads coordinates, ids, connectivity and node sets with
// nc_get_var (the whole variable) into buffers sized by the dimensions it
// reports: a variable over other dimensions wrote past them (ex_get_coord,
// found by fuzzing). Each must hold exactly what the buffer holds.
void check_values(const NetcdfHeader& header, const std::string& var, std::uint64_t expected,
                  const std::string& name) {
  if (header.variables.empty()) return;
  const NetcdfVariable* v = find_variable(header, var);
  if (v && (v->record || v->values != expected))
    throw Error(name + ": the Exodus II variable " + var + " holds " + std::to_string(v->values) + " values (" +
                std::to_string(expected) + " expected)");
}

// ex_open reads these global attributes into one number on its stack: an
// attribute of several values overwrote it ("stack smashing detected" in
// ex_open_int, found by fuzzing with int64_status of 91 values).
void check_global_attributes(const NetcdfHeader& header, const std::string& name) {
  static const char* const kScalars[] = {"version",
                                         "api_version",
                                         "api version",
                                         "floating_point_word_size",
                                         "floating point word size",
                                         "file_size",
                                         "maximum_name_length",
                                         "int64_status"};
  for (const NetcdfAttribute& a : header.attributes)
    for (const char* s : kScalars)
      if (a.name == s && a.count != 1)
        throw Error(name + ": the Exodus II attribute \"" + a.name + "\" has " + std::to_string(a.count) +
                    " values (1 expected)");
}

// The counts of ex_get_init, checked against the file's size.
struct Counts {
  int ndim = 0, nnodes = 0, nelem = 0, nblk = 0, nns = 0, nss = 0;
};

Counts read_counts(ExodusFile& f, const std::string& bytes, const std::string& name) {
  char title[MAX_LINE_LENGTH + 1] = {0};
  Counts c;
  f.check(ex_get_init(f.id(), title, &c.ndim, &c.nnodes, &c.nelem, &c.nblk, &c.nns, &c.nss), "reading the header");
  if (c.ndim != 3) throw Error(name + ": an Exodus II file of dimension " + std::to_string(c.ndim) + " (3 needed)");
  if (c.nnodes < 0 || c.nblk < 0 || c.nns < 0 || c.nelem < 0)
    throw Error(name + ": negative counts in the Exodus II header");
  if (static_cast<std::size_t>(c.nnodes) > bytes.size())
    throw Error(name + ": more nodes declared than the file can hold");
  // each block and node set has an id in the file (4 bytes at least); a
  // header saying 2e9 made the id buffers 8 GB (found by fuzzing)
  if (static_cast<std::size_t>(c.nblk) > bytes.size() / 4 || static_cast<std::size_t>(c.nns) > bytes.size() / 4)
    throw Error(name + ": more element blocks or node sets declared than the file can hold");
  return c;
}

// One read: the open file, its checked header, and the mesh being filled.
class Reader {
 public:
  Reader(ExodusFile& f, const NetcdfHeader& header, const std::string& bytes, const std::string& name,
         const Counts& counts, SourceFile& src)
      : f_(f), id_(f.id()), header_(header), bytes_(bytes), name_(name), n_(counts), src_(src),
        locked_(counts.nnodes, 0) {}

  void read_nodes(HexMesh& mesh);
  void read_blocks(HexMesh& mesh);
  void read_fixed_node_sets();
  // Nodes of other 3D elements and of a node set named "fixed" (none: empty).
  std::vector<std::uint8_t> locked() { return any_locked_ ? std::move(locked_) : std::vector<std::uint8_t>{}; }

 private:
  void read_block(int b, int block_id, HexMesh& mesh);
  void lock(int v) {
    locked_[v] = 1;
    any_locked_ = true;
  }

  ExodusFile& f_;
  const int id_;
  const NetcdfHeader& header_;
  const std::string& bytes_;
  const std::string& name_;
  const Counts n_;
  SourceFile& src_;
  std::vector<std::uint8_t> locked_;
  bool any_locked_ = false;
};

void Reader::read_nodes(HexMesh& mesh) {
  const int nnodes = n_.nnodes;
  std::vector<double> x(nnodes), y(nnodes), z(nnodes);
  for (const char* c : {"coordx", "coordy", "coordz"})
    check_values(header_, c, static_cast<std::uint64_t>(nnodes), name_);
  f_.check(ex_get_coord(id_, x.data(), y.data(), z.data()), "reading the coordinates");
  for (int v = 0; v < nnodes; ++v) {
    const Eigen::Vector3d p(x[v], y[v], z[v]);
    if (!p.allFinite()) throw Error(name_ + ": node " + std::to_string(v + 1) + " has a non-finite coordinate");
    mesh.points.push_back(p);
    src_.coord_spans.push_back({static_cast<std::size_t>(v), 0});
  }
}

void Reader::read_blocks(HexMesh& mesh) {
  std::vector<int> ids(n_.nblk);
  check_values(header_, "eb_prop1", static_cast<std::uint64_t>(n_.nblk), name_);
  if (n_.nblk > 0) f_.check(ex_get_elem_blk_ids(id_, ids.data()), "reading the element block ids");
  for (int b = 0; b < n_.nblk; ++b) {
    // ex_get_elem_block finds a block by its id: a repeated id would read another block's variables
    if (std::find(ids.begin(), ids.begin() + b, ids[b]) != ids.begin() + b)
      throw Error(name_ + ": element block id " + std::to_string(ids[b]) + " is given twice");
    read_block(b, ids[b], mesh);
  }
}

// Block `b` (0-based) of id `block_id`: its hexes go to `mesh`, tagged with
// the id; other 3D elements lock their nodes.
void Reader::read_block(int b, int block_id, HexMesh& mesh) {
  const std::string id_text = std::to_string(block_id);
  check_block(header_, bytes_, b + 1, block_id, name_);
  char type[MAX_STR_LENGTH + 2] = {0};  // the library writes at most MAX_STR_LENGTH + 1 bytes
  int n = 0, npe = 0, nattr = 0;
  f_.check(ex_get_elem_block(id_, block_id, type, &n, &npe, &nattr), "reading element block " + id_text);
  if (n < 0 || npe < 0 || (npe > 0 && static_cast<std::size_t>(n) > bytes_.size() / npe))
    throw Error(name_ + ": element block " + id_text + " declares more elements than the file can hold");
  const std::string t = upper(type);
  std::vector<int> conn(static_cast<std::size_t>(n) * npe);
  check_values(header_, "connect" + std::to_string(b + 1), conn.size(), name_);
  if (!conn.empty()) f_.check(ex_get_elem_conn(id_, block_id, conn.data()), "reading element block " + id_text);
  for (int c : conn)
    if (c < 1 || c > n_.nnodes)
      throw Error(name_ + ": element block " + id_text + " refers to node " + std::to_string(c) +
                  ", but there are " + std::to_string(n_.nnodes) + " nodes (1-based)");
  const bool hex = is_hex8(t, npe);
  if (!hex && n > 0) note_other_element(src_, "elements of Exodus type " + t, static_cast<std::size_t>(n));
  for (int e = 0; e < n; ++e) {
    if (hex) {
      std::array<int, 8> h;
      for (int lv = 0; lv < 8; ++lv) h[lv] = conn[static_cast<std::size_t>(e) * 8 + lv] - 1;
      mesh.hexes.push_back(h);
      mesh.hex_tags.push_back(block_id);
    } else if (is_3d(t)) {
      for (int k = 0; k < npe; ++k) lock(conn[static_cast<std::size_t>(e) * npe + k] - 1);
    }
  }
}

void Reader::read_fixed_node_sets() {
  const int nns = n_.nns;
  if (nns <= 0) return;
  std::vector<int> ns_ids(nns);
  check_values(header_, "ns_prop1", static_cast<std::uint64_t>(nns), name_);
  f_.check(ex_get_node_set_ids(id_, ns_ids.data()), "reading the node set ids");
  for (int s = 0; s < nns; ++s)
    if (std::find(ns_ids.begin(), ns_ids.begin() + s, ns_ids[s]) != ns_ids.begin() + s)
      throw Error(name_ + ": node set id " + std::to_string(ns_ids[s]) + " is given twice");
  std::vector<std::vector<char>> buf(nns, std::vector<char>(MAX_STR_LENGTH + 1, 0));
  std::vector<char*> names(nns);
  for (int s = 0; s < nns; ++s) names[s] = buf[s].data();
  f_.check(ex_get_names(id_, EX_NODE_SET, names.data()), "reading the node set names");
  for (int s = 0; s < nns; ++s) {
    if (upper(names[s]) != "FIXED") continue;
    int n = 0, ndf = 0;
    f_.check(ex_get_node_set_param(id_, ns_ids[s], &n, &ndf), "reading node set " + std::to_string(ns_ids[s]));
    if (n < 0 || n > n_.nnodes * 4 + 16)
      throw Error(name_ + ": node set \"fixed\" declares " + std::to_string(n) + " nodes");
    std::vector<int> list(n);
    check_values(header_, "node_ns" + std::to_string(s + 1), list.size(), name_);
    if (n > 0) f_.check(ex_get_node_set(id_, ns_ids[s], list.data()), "reading node set \"fixed\"");
    for (int v : list) {
      if (v < 1 || v > n_.nnodes) throw Error(name_ + ": node set \"fixed\" refers to node " + std::to_string(v));
      lock(v - 1);
    }
  }
}

}  // namespace

HexMesh read_exodus(const std::string& bytes, const std::string& name) {
  const NetcdfHeader header = check_netcdf(bytes, name);  // libnetcdf trusts the header's lengths
  check_global_attributes(header, name);
  ExodusFile f(bytes, name, /*write=*/false);
  const Counts counts = read_counts(f, bytes, name);
  HexMesh mesh;
  auto src = std::make_shared<SourceFile>();
  src->path = name;
  src->format = Format::Exodus;
  src->bytes = bytes;
  src->binary = true;
  Reader reader(f, header, bytes, name, counts, *src);
  reader.read_nodes(mesh);
  reader.read_blocks(mesh);
  reader.read_fixed_node_sets();
  mesh.locked = reader.locked();
  src->points = mesh.points;
  mesh.source = std::move(src);
  return mesh;
}

#endif

}  // namespace hexframe

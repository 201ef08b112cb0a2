#include "hexframe/io/check_netcdf.h"

#include <cstdint>
#include <set>
#include <vector>

#include "hexframe/util/error.h"

namespace hexframe {

namespace {

// The netCDF classic layout (big-endian): magic "CDF" + version, numrecs,
// dim_list, gatt_list, var_list, each list ABSENT (two zero words) or a tag
// and a count. CDF-5 widens counts, lengths and sizes to 8 bytes; CDF-2 and
// CDF-5 widen variable offsets to 8 bytes.
constexpr std::uint32_t kDimension = 0x0A, kVariable = 0x0B, kAttribute = 0x0C;

class Header {
 public:
  Header(const std::string& bytes, const std::string& name) : b_(bytes), name_(name) {}

  [[noreturn]] void fail(std::size_t at, const std::string& cause) const { throw error_at_byte(name_, at, cause); }

  std::size_t pos() const { return pos_; }
  std::uint64_t left() const { return b_.size() - pos_; }

  std::uint64_t word(int size, const char* what) {
    if (left() < static_cast<std::uint64_t>(size))
      fail(pos_, std::string("the netCDF header ends inside ") + what);
    std::uint64_t v = 0;
    for (int i = 0; i < size; ++i) v = (v << 8) | static_cast<unsigned char>(b_[pos_ + i]);
    pos_ += size;
    return v;
  }
  // Skips `n` bytes rounded up to a multiple of 4.
  void skip(std::uint64_t n, std::size_t at, const std::string& what) {
    const std::uint64_t padded = n > UINT64_MAX - 3 ? UINT64_MAX : (n + 3) / 4 * 4;
    if (padded > left())
      fail(at, "the netCDF header declares " + what + " of " + std::to_string(n) +
                   " bytes, beyond the end of the file");
    pos_ += padded;
  }

 private:
  const std::string& b_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

int type_size(std::uint64_t type, bool cdf5) {
  switch (type) {
    case 1: case 2: return 1;  // byte, char
    case 3: return 2;          // short
    case 4: case 5: return 4;  // int, float
    case 6: return 8;          // double
    case 7: return cdf5 ? 1 : 0;  // ubyte
    case 8: return cdf5 ? 2 : 0;  // ushort
    case 9: return cdf5 ? 4 : 0;  // uint
    case 10: case 11: return cdf5 ? 8 : 0;  // int64, uint64
    default: return 0;
  }
}

// A list's tag and count; ABSENT gives 0.
std::uint64_t list_count(Header& h, std::uint32_t tag, int count_size, const char* what) {
  const std::size_t at = h.pos();
  const std::uint64_t t = h.word(4, what);
  const std::uint64_t n = h.word(count_size, what);
  if (t == 0 && n == 0) return 0;
  if (t != tag) h.fail(at, std::string("the netCDF header has no valid tag for its ") + what);
  return n;
}

// `what`: "dimension", "attribute" or "variable".
std::string read_name(Header& h, const std::string& bytes, int count_size, const std::string& what) {
  const std::size_t at = h.pos();
  const std::uint64_t n = h.word(count_size, ("a " + what + " name").c_str());
  h.skip(n, at, "a " + what + " name");
  return bytes.substr(at + count_size, n);
}

std::vector<NetcdfAttribute> read_attributes(Header& h, const std::string& bytes, int count_size, bool cdf5) {
  std::vector<NetcdfAttribute> atts;
  const std::uint64_t n = list_count(h, kAttribute, count_size, "attribute list");
  for (std::uint64_t a = 0; a < n; ++a) {
    NetcdfAttribute att;
    att.name = read_name(h, bytes, count_size, "attribute");
    const std::size_t at = h.pos();
    att.type = static_cast<int>(h.word(4, "an attribute"));
    const int size = type_size(att.type, cdf5);
    if (size == 0) h.fail(at, "an attribute of an unknown netCDF type");
    const std::size_t values_at = h.pos();
    const std::uint64_t count = h.word(count_size, "an attribute");
    if (count > h.left() / size)
      h.fail(values_at, "the netCDF header declares an attribute of " + std::to_string(count) +
                            " values, beyond the end of the file");
    h.skip(count * size, values_at, "attribute values");
    att.count = count;
    atts.push_back(std::move(att));
  }
  return atts;
}

// Dimension lengths (0 = the record dimension) and where each was declared.
struct Dimensions {
  std::vector<std::uint64_t> length;
  std::vector<std::size_t> at;
};

Dimensions read_dimensions(Header& h, const std::string& bytes, int count_size, NetcdfHeader& out) {
  Dimensions dims;
  const std::uint64_t ndims = list_count(h, kDimension, count_size, "dimension list");
  for (std::uint64_t d = 0; d < ndims; ++d) {
    dims.at.push_back(h.pos());
    out.dimensions.push_back(read_name(h, bytes, count_size, "dimension"));
    dims.length.push_back(h.word(count_size, "a dimension"));
  }
  return dims;
}

// Where a variable was declared and where its data lies.
struct Var {
  std::size_t at;
  std::uint64_t slice, begin;  // bytes per record (or in all), file offset
  bool record;
};

// One variable's declaration; its data's size saturates at the file's size + 1.
Var read_variable(Header& h, const std::string& bytes, int count_size, int offset_size, bool cdf5,
                  const std::vector<std::uint64_t>& dims, NetcdfVariable& nv) {
  Var var{h.pos(), 1, 0, false};
  nv.name = read_name(h, bytes, count_size, "variable");
  const std::uint64_t rank = h.word(count_size, "a variable");
  if (rank > h.left() / count_size)
    h.fail(var.at, "a variable of rank " + std::to_string(rank) + ", beyond the end of the file");
  std::uint64_t elements = 1;
  for (std::uint64_t k = 0; k < rank; ++k) {
    const std::size_t at = h.pos();
    const std::uint64_t id = h.word(count_size, "a variable");
    if (id >= dims.size())
      h.fail(at, "a variable refers to netCDF dimension " + std::to_string(id) + ", but there are " +
                     std::to_string(dims.size()));
    if (dims[id] == 0) {
      if (k != 0) h.fail(at, "a variable whose record dimension is not its first");
      var.record = true;
      continue;
    }
    elements = elements > bytes.size() / dims[id] ? bytes.size() + 1 : elements * dims[id];
  }
  nv.attributes = read_attributes(h, bytes, count_size, cdf5);
  const std::size_t type_at = h.pos();
  nv.type = static_cast<int>(h.word(4, "a variable"));
  const int size = type_size(nv.type, cdf5);
  if (size == 0) h.fail(type_at, "a variable of an unknown netCDF type");
  h.word(count_size, "a variable");  // vsize: may be capped for huge variables, so recomputed here
  var.begin = h.word(offset_size, "a variable");
  var.slice = elements > bytes.size() / size ? bytes.size() + 1 : elements * size;
  nv.record = var.record;
  nv.begin = var.begin;
  nv.bytes = var.slice;
  nv.values = elements;
  return var;
}

// netCDF names are unique; libnetcdf's lookup of a repeated one found
// another variable than the first (a 64-value "eb_prop1" read into one
// block id, found by fuzzing read_exodus)
void check_unique_names(const Header& h, const NetcdfHeader& out, const std::vector<std::size_t>& dim_at,
                        const std::vector<Var>& vars) {
  std::set<std::string> seen;
  for (std::size_t d = 0; d < out.dimensions.size(); ++d)
    if (!seen.insert(out.dimensions[d]).second)
      h.fail(dim_at[d], "the netCDF dimension name \"" + out.dimensions[d] + "\" is given twice");
  seen.clear();
  for (std::size_t v = 0; v < vars.size(); ++v)
    if (!seen.insert(out.variables[v].name).second)
      h.fail(vars[v].at, "the netCDF variable name \"" + out.variables[v].name + "\" is given twice");
}

// Every variable's data lies after the header and inside the file; a record
// variable's records are `numrecs` (unknown while streaming) apart by the
// record size.
void check_data_extents(const Header& h, std::uint64_t file_size, std::uint64_t header_end,
                        std::uint64_t numrecs, bool streaming, const std::vector<Var>& vars) {
  // The record size: the record variables' slices, each padded to 4 bytes
  // unless there is only one; the unpadded sum bounds it from below.
  std::uint64_t recsize = 0;
  for (const Var& v : vars)
    if (v.record) recsize += v.slice;
  for (const Var& v : vars) {
    if (v.begin < header_end)
      h.fail(v.at, "a variable's data begins at byte " + std::to_string(v.begin) + ", inside the netCDF header");
    // begin <= size and slice <= size + 1 below, so no sum wraps around
    std::uint64_t end = v.begin;
    if (v.begin > file_size) {
      end = UINT64_MAX;
    } else if (!v.record) {
      end = v.begin + v.slice;
    } else if (!streaming && numrecs > 0) {
      end = numrecs - 1 > file_size / (recsize ? recsize : 1) ? UINT64_MAX
                                                              : v.begin + (numrecs - 1) * recsize + v.slice;
    }
    if (end > file_size)
      h.fail(v.at, "a netCDF variable's data runs past the end of the file (" + std::to_string(file_size) +
                       " bytes): the file is cut short or damaged");
  }
}

}  // namespace

NetcdfHeader check_netcdf(const std::string& bytes, const std::string& name) {
  if (bytes.size() >= 4 && bytes.compare(0, 4, "\x89HDF") == 0) return {};  // netCDF-4: the library's own checks
  if (bytes.size() < 4 || bytes.compare(0, 3, "CDF") != 0 || (bytes[3] != 1 && bytes[3] != 2 && bytes[3] != 5))
    throw error_at_byte(name, 0, "not an Exodus II file (neither netCDF classic nor netCDF-4)");
  const bool cdf5 = bytes[3] == 5;
  const int count_size = cdf5 ? 8 : 4, offset_size = bytes[3] == 1 ? 4 : 8;
  Header h(bytes, name);
  h.word(4, "the magic number");
  const std::uint64_t numrecs = h.word(count_size, "the record count");
  const bool streaming = numrecs == (cdf5 ? UINT64_MAX : 0xFFFFFFFFu);

  NetcdfHeader out;
  const Dimensions dims = read_dimensions(h, bytes, count_size, out);
  out.attributes = read_attributes(h, bytes, count_size, cdf5);
  std::vector<Var> vars;
  const std::uint64_t nvars = list_count(h, kVariable, count_size, "variable list");
  for (std::uint64_t v = 0; v < nvars; ++v) {
    NetcdfVariable nv;
    vars.push_back(read_variable(h, bytes, count_size, offset_size, cdf5, dims.length, nv));
    out.variables.push_back(std::move(nv));
  }
  const std::uint64_t header_end = h.pos();
  check_unique_names(h, out, dims.at, vars);
  check_data_extents(h, bytes.size(), header_end, numrecs, streaming, vars);
  return out;
}

}  // namespace hexframe

// check_netcdf: the header of a netCDF classic file (CDF-1, CDF-2 64-bit
// offset, CDF-5), checked against the file's size before libnetcdf sees it.
//
// Why: libnetcdf trusts the counts and lengths of the header it parses, so
// a damaged file makes it allocate what a name length or an attribute count
// says (gigabytes, found by fuzzing read_exodus), and it reads the data of a
// file cut short as zeros. Every name, attribute and dimension list must fit
// in the bytes that follow it; every dimension id must exist; every
// variable's data (its records, for a record variable) must lie inside the
// file. Only the header's layout is checked, not what Exodus II puts in it.
//
// Input : the file's bytes and its name (for messages).
// Output: the dimensions' names, the global attributes (name, netCDF type,
//         value count), the variables (name, attributes, type,
//         where their data lies: inside the file, checked), in file order;
//         empty for netCDF-4.
// Throws hexframe::Error "name:byte N: cause" at the first violation.
// Files that are not netCDF classic are left to the library: an HDF5-based
// netCDF-4 file ("\x89HDF" at byte 0) passes unchecked, anything else is
// refused as not an Exodus II file. Cost O(header size + number of variables).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hexframe {

struct NetcdfAttribute {
  std::string name;
  int type = 0;  // NC_BYTE 1, NC_CHAR 2, ... NC_UINT64 11
  std::uint64_t count = 0;
};

struct NetcdfVariable {
  std::string name;
  std::vector<NetcdfAttribute> attributes;
  int type = 0;
  bool record = false;        // along the record dimension
  std::uint64_t begin = 0;    // file offset of its data
  std::uint64_t bytes = 0;    // its data's size (one record's, for a record variable)
  std::uint64_t values = 0;   // its number of values (one record's)
};

struct NetcdfHeader {
  std::vector<std::string> dimensions;
  std::vector<NetcdfAttribute> attributes;  // the global ones
  std::vector<NetcdfVariable> variables;
};

NetcdfHeader check_netcdf(const std::string& bytes, const std::string& name);

}  // namespace hexframe

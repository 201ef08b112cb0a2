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
// Throws hexframe::Error "name:byte N: cause" at the first violation.
// Files that are not netCDF classic are left to the library: an HDF5-based
// netCDF-4 file ("\x89HDF" at byte 0) passes unchecked, anything else is
// refused as not an Exodus II file. Cost O(header size + number of variables).
#pragma once

#include <string>

namespace hexframe {

void check_netcdf(const std::string& bytes, const std::string& name);

}  // namespace hexframe

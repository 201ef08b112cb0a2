// read_file / write_file_atomic: whole-file I/O with clear errors.
//
// read_file throws hexframe::Error naming the path when it does not exist, is
// a directory, or cannot be read. It reads the size stat reports in one call
// (then any bytes beyond it), so cost is one copy from the page cache. write_file_atomic writes to a temporary file
// in the same directory, flushes it, and renames it over `path`, so readers
// see either the old file or the complete new one, never a partial one; on
// failure the temporary is removed and Error is thrown.
#pragma once

#include <string>

namespace hexframe {

std::string read_file(const std::string& path);
void write_file_atomic(const std::string& path, const std::string& bytes);

// Lower-case extension without the dot ("msh", "mesh", "vtk"), "" if none.
std::string file_extension(const std::string& path);

}  // namespace hexframe

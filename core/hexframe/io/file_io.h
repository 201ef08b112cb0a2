// read_file / write_file_atomic: whole-file I/O with clear errors.
//
// read_file throws hexframe::Error naming the path when it does not exist, is
// a directory, or cannot be read. It reads the size stat reports in one call
// (then any bytes beyond it) into a buffer advised to use huge pages (see
// util/huge_pages.h), so cost is one copy from the page cache, about disk
// speed when the file is cached. write_file_atomic writes to a temporary file
// in the same directory, flushes it, and renames it over `path`, so readers
// see either the old file or the complete new one, never a partial one; on
// failure the temporary is removed and Error is thrown.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace hexframe {

std::string read_file(const std::string& path);
void write_file_atomic(const std::string& path, const std::string& bytes);

// A consumer of output bytes, called with consecutive pieces of a file.
using ByteSink = std::function<void(const char* data, std::size_t n)>;

// write_file_atomic_from(path, produce): the same, for content that produce
// hands to its sink piece by piece (so a big file need not be built in
// memory first). An exception from produce removes the temporary and is
// rethrown; `path` is then untouched.
void write_file_atomic_from(const std::string& path, const std::function<void(const ByteSink&)>& produce);

// Lower-case extension without the dot ("msh", "mesh", "vtk"), "" if none.
std::string file_extension(const std::string& path);

}  // namespace hexframe

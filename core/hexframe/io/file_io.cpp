#include "hexframe/io/file_io.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "hexframe/io/atomic_file.h"
#include "hexframe/util/error.h"
#include "hexframe/util/huge_pages.h"

#ifndef _WIN32
#include <unistd.h>
#endif

namespace hexframe {

std::string read_file(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    throw Error(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a mesh file");
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
  // One read of the size stat reports (no doubling reallocations, each page
  // touched once), then whatever is left if the file grew meanwhile.
  std::string bytes;
  const size_t expect = st.st_size > 0 ? static_cast<size_t>(st.st_size) : 0;
  reserve_huge(bytes, expect);
  bytes.resize(expect);
  size_t got = expect > 0 ? std::fread(&bytes[0], 1, expect, f) : 0;
  bytes.resize(got);
  if (got == expect) {
    char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.append(buf, n);
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw Error(path + ": read error");
  return bytes;
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
  write_file_atomic_from(path, [&](const ByteSink& sink) { sink(bytes.data(), bytes.size()); });
}

void write_file_atomic_from(const std::string& path, const std::function<void(const ByteSink&)>& produce) {
  AtomicFile file(path);  // removes its temporary on any exception before commit
  produce([&](const char* data, std::size_t n) { file.write(data, n); });
  file.commit();
}

std::string file_extension(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace hexframe

#include "hexframe/io/file_io.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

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
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw Error(path + ": is a directory");
  std::random_device rd;
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".hexframe-" + std::to_string(rd()) + ".tmp");
  FILE* f = std::fopen(tmp.string().c_str(), "wb");
  if (!f) throw Error(path + ": cannot write: " + std::strerror(errno));
  bool ok = true;
  try {
    produce([&](const char* data, std::size_t n) { ok = ok && std::fwrite(data, 1, n, f) == n; });
  } catch (...) {
    std::fclose(f);
    fs::remove(tmp, ec);
    throw;
  }
  ok = (std::fflush(f) == 0) && ok;
#ifndef _WIN32
  ok = (fsync(fileno(f)) == 0 || errno == EINVAL) && ok;
#endif
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    const int err = errno;
    fs::remove(tmp, ec);
    throw Error(path + ": write failed: " + std::strerror(err));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path + ": cannot rename the temporary file into place");
  }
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

#include "hexframe/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>

#include "hexframe/util/error.h"

namespace hexframe {

namespace {

// The registry a signal handler reads: a slot is claimed (1) while its path
// is being copied in, live (2) while its temporary may exist, free (0). The
// handler only reads live slots' paths, which are not written while live.
constexpr std::size_t kPathMax = 4096;
struct PendingSlot {
  std::atomic<int> state{0};
  char path[kPathMax];
};
PendingSlot g_pending[AtomicFile::kMaxPending];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

int claim_slot(const std::string& tmp) {
  if (tmp.size() + 1 > kPathMax) return -1;
  for (int s = 0; s < AtomicFile::kMaxPending; ++s) {
    int expected = 0;
    if (g_pending[s].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_pending[s].path, tmp.c_str(), tmp.size() + 1);
      g_pending[s].state.store(2);
      return s;
    }
  }
  return -1;
}

std::string temporary_beside(const std::filesystem::path& target, bool probe) {
  std::random_device rd;
  const std::uint64_t r = (std::uint64_t{rd()} << 32) ^ rd();
  return (target.parent_path() / ("." + target.filename().string() + (probe ? ".hexframe-probe-" : ".hexframe-") +
                                     std::to_string(r) + ".tmp"))
      .string();
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path, bool probe) : path_(path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(fs::path(path), ec)) throw Error(path + ": is a directory");
  tmp_ = temporary_beside(fs::path(path), probe);
  slot_ = claim_slot(tmp_);  // registered before it exists: a signal from now on removes it
  if (slot_ < 0) throw Error(path + ": cannot write: too many outputs open at once");
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0666);
  if (fd < 0) {
    const int err = errno;
    g_pending[slot_].state.store(0);
    throw Error(path + ": cannot write: " + std::strerror(err));
  }
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    ::close(fd);
    discard();
    throw Error(path + ": cannot write: " + std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (slot_ >= 0) {
    ::unlink(tmp_.c_str());
    g_pending[slot_].state.store(0);
    slot_ = -1;
  }
}

void AtomicFile::write(const char* data, std::size_t n) {
  if (!file_) throw Error(path_ + ": write after the file was closed");
  if (n > 0 && std::fwrite(data, 1, n, file_) != n) {
    const int err = errno;
    discard();
    throw Error(path_ + ": write failed: " + std::strerror(err));
  }
}

void AtomicFile::finish() {
  if (!file_) throw Error(path_ + ": finish after the file was closed");
  bool ok = std::fflush(file_) == 0;
  int err = ok ? 0 : errno;
  if (ok && fsync(fileno(file_)) != 0 && errno != EINVAL) {
    ok = false;
    err = errno;
  }
  const bool closed = std::fclose(file_) == 0;
  if (ok && !closed) {
    ok = false;
    err = errno;
  }
  file_ = nullptr;
  if (!ok) {
    discard();
    throw Error(path_ + ": write failed: " + std::strerror(err));
  }
}

void AtomicFile::commit() {
  if (file_) finish();
  if (slot_ < 0) throw Error(path_ + ": commit of a discarded file");
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    discard();
    throw Error(path_ + ": cannot rename the temporary file into place: " + std::strerror(err));
  }
  committed_ = true;
  g_pending[slot_].state.store(0);
  slot_ = -1;
}

void remove_pending_temporaries() noexcept {
  for (PendingSlot& s : g_pending)
    if (s.state.load() == 2) ::unlink(s.path);
}

void check_can_create(const std::string& path) {
  AtomicFile probe(path, true);  // its destructor removes the probe
}

}  // namespace hexframe

// AtomicFile: an output written to a temporary file beside its target and
// renamed onto it, so that the target is always the old file or the complete
// new one.
//
// AtomicFile(path) creates ".NAME.hexframe-N.tmp" in path's directory
// (exclusively; N random) and registers it; write() appends bytes; finish()
// flushes, fsyncs and closes; commit() renames the temporary onto path. The
// destructor removes a temporary that was not committed, so an exception
// anywhere between construction and commit leaves nothing behind. Every
// failure throws hexframe::Error naming `path` and the system's reason
// ("File too large" under ulimit -f once SIGXFSZ is ignored, "No space left
// on device", ...). Cost: the bytes' write and one fsync.
//
// remove_pending_temporaries() unlinks the temporary of every AtomicFile
// alive in the process. It calls only unlink(2) on paths stored before the
// file was created, so it is async-signal-safe: a front end's SIGTERM
// handler calls it before _exit so that a signal leaves no temporary (only
// SIGKILL, which no handler sees, can leave one). At most kMaxPending files
// are registered at once; more throw Error.
//
// check_can_create(path) creates and removes such a temporary, so that a
// missing or read-only directory, a path that is a directory, or a
// read-only file system is reported (hexframe::Error naming path) before a
// long run rather than after it.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

namespace hexframe {

class AtomicFile {
 public:
  static constexpr int kMaxPending = 8;
  // probe: name the temporary ".NAME.hexframe-probe-N.tmp" (check_can_create),
  // so that a watcher can tell the probe from an output being written.
  explicit AtomicFile(const std::string& path, bool probe = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const char* data, std::size_t n);
  void finish();
  void commit();
  const std::string& path() const { return path_; }

 private:
  void discard() noexcept;
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  int slot_ = -1;
  bool committed_ = false;
};

void remove_pending_temporaries() noexcept;
void check_can_create(const std::string& path);

}  // namespace hexframe

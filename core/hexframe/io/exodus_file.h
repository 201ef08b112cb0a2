// ExodusFile: an Exodus II file opened through libexodusii from bytes in
// memory (the library reads and writes only named files): the bytes go to a
// private temporary file, which the destructor removes. With `write`, the
// file is opened for update, and bytes() returns it after closing. Library
// messages are turned off (ex_opts(0)) so that a bad file gives one Error.
// Only compiled with HEXFRAME_HAVE_EXODUS.
#pragma once

#ifdef HEXFRAME_HAVE_EXODUS

#include <exodusII.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "hexframe/util/error.h"

namespace hexframe {

class ExodusFile {
 public:
  // Opens `bytes` (empty with `create`: a new file).
  ExodusFile(const std::string& bytes, const std::string& name, bool write, bool create = false) : name_(name) {
    char tmpl[] = "/tmp/hexframe-exodus-XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) throw Error(name + ": cannot create a temporary file for the Exodus II library");
    path_ = tmpl;
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n <= 0) {
        ::close(fd);
        std::remove(path_.c_str());
        throw Error(name + ": cannot write a temporary file for the Exodus II library");
      }
      done += static_cast<std::size_t>(n);
    }
    ::close(fd);
    ex_opts(0);
    int comp_ws = 8, io_ws = create ? 8 : 0;
    float version = 0;
    id_ = create ? ex_create(path_.c_str(), EX_CLOBBER, &comp_ws, &io_ws)
                 : ex_open(path_.c_str(), write ? EX_WRITE : EX_READ, &comp_ws, &io_ws, &version);
    if (id_ < 0) {
      std::remove(path_.c_str());
      throw Error(name + ": not a readable Exodus II file (the netCDF library cannot open it)");
    }
    // The 32-bit API whatever the file's int64_status says: ex_open ORs
    // that attribute into the API mode, so a file claiming 64-bit API ids
    // made ex_get_elem_blk_ids write 8-byte ids into int buffers (fuzzing).
    ex_set_int64_status(id_, 0);
  }
  ~ExodusFile() {
    if (id_ >= 0) ex_close(id_);
    std::remove(path_.c_str());
  }
  ExodusFile(const ExodusFile&) = delete;
  ExodusFile& operator=(const ExodusFile&) = delete;

  int id() const { return id_; }
  void check(int rc, const std::string& what) const {
    if (rc < 0) throw Error(name_ + ": Exodus II error " + std::to_string(rc) + " " + what);
  }
  // Closes the file and returns its bytes.
  std::string bytes() {
    if (id_ >= 0) {
      check(ex_close(id_), "closing the file");
      id_ = -1;
    }
    std::ifstream in(path_, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string name_, path_;
  int id_ = -1;
};

}  // namespace hexframe

#endif

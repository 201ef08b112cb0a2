// python_check: run a short script under /usr/bin/python3 with meshio or vtk,
// to check that files hexframe writes are read by other tools (and to have
// them write files for hexframe to read). Tests skip when the module is absent.
#pragma once

#include <string>

#include "support/temp_dir.h"

namespace hexframe::test {

// True if /usr/bin/python3 can import `module`.
inline bool have_python_module(const std::string& module) {
  return run("/usr/bin/python3 -c 'import " + module + "' >/dev/null") == 0;
}

// Runs `script` (written to dir/name.py); returns its exit code, output in *out.
inline int run_python(const TempDir& dir, const std::string& name, const std::string& script,
                      std::string* out = nullptr) {
  const std::string path = dir.file(name + ".py");
  write_text(path, script);
  return run("cd '" + dir.path().string() + "' && /usr/bin/python3 '" + path + "'", out);
}

}  // namespace hexframe::test

// MshSampleFiles: a GoogleTest fixture whose suite shares one directory of
// Gmsh-made MSH files, written once by make_msh_samples.py (beside this
// header) for every kind and version/mode (KIND_VER_MODE.msh). Tests skip
// when /usr/bin/python3 has no gmsh module; a failing generator is a test
// failure.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "support/temp_dir.h"

namespace hexframe::test {

inline const char* kPython = "/usr/bin/python3";

inline bool have_gmsh_python() {
  static const bool ok = run(std::string(kPython) + " -c 'import gmsh'") == 0;
  return ok;
}

class MshSampleFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!have_gmsh_python()) return;
    dir_ = new TempDir();
    const std::string script = std::string(HEXFRAME_SOURCE_DIR) + "/tests/support/make_msh_samples.py";
    std::string out;
    const int rc = run(std::string(kPython) + " " + script + " " + dir_->path().string() +
                           " box periodic partitioned order2 hexdom sparse view",
                       &out);
    if (rc != 0) ADD_FAILURE() << "gmsh generator failed: " << out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!have_gmsh_python()) GTEST_SKIP() << "no gmsh Python module at " << kPython;
  }
  static std::string path(const std::string& kind, const std::string& variant) {
    return dir_->file(kind + "_" + variant + ".msh");
  }

  inline static TempDir* dir_ = nullptr;
};

}  // namespace hexframe::test

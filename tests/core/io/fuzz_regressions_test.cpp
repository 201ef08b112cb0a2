// Fuzzer regressions: every input a libFuzzer harness once crashed on
// (tests/fuzz/regressions/<format>/*, the format being the reader's file
// extension: msh, mesh, vtk, vtu, inp, exo) goes through
// hexframe::read_mesh_bytes under that extension (in a build without
// libexodusii an .exo input is refused, which also passes). Each must give a
// mesh (which then writes and reads back, as the harness checks) or a
// hexframe::Error; any other exception or a crash fails. Skipped only when no
// regression file exists at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "hexframe/api.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> regression_files(const std::string& format) {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(HEXFRAME_SOURCE_DIR) / "tests/fuzz/regressions" / format;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(FuzzRegressions, EveryCrashInputGivesAMeshOrAnError) {
  int total = 0;
  for (const std::string format : {"msh", "mesh", "vtk", "vtu", "inp", "exo"}) {
    for (const fs::path& file : regression_files(format)) {
      SCOPED_TRACE(file.string());
      ++total;
      const std::string bytes = hexframe::test::read_text(file.string());
      const std::string name = "regression." + format;
      try {
        const hexframe::HexMesh mesh = hexframe::read_mesh_bytes(bytes, name);
        const std::string out = hexframe::write_mesh_bytes(mesh, name);
        const hexframe::HexMesh again = hexframe::read_mesh_bytes(out, name);
        EXPECT_EQ(again.nhexes(), mesh.nhexes());
        EXPECT_EQ(again.nverts(), mesh.nverts());
      } catch (const hexframe::Error& e) {
        // a refusal must name the file
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
    }
  }
  if (total == 0) GTEST_SKIP() << "no regression files under tests/fuzz/regressions";
}

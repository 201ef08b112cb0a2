// libFuzzer harness: one reader on arbitrary bytes.
//
// HEXFRAME_FUZZ_NAME is the file name handed to read_mesh_bytes, which picks
// the reader by extension ("fuzz.msh", "fuzz.mesh", "fuzz.vtk", "fuzz.vtu",
// "fuzz.inp"). A reader may
// throw hexframe::Error; anything else (a crash, a sanitizer report, another
// exception, an allocation beyond the fuzzer's limit) is a bug. A mesh that
// reads is also written back and read again, which must succeed.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hexframe/api.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hexframe::HexMesh mesh;
  try {
    mesh = hexframe::read_mesh_bytes(bytes, HEXFRAME_FUZZ_NAME);
  } catch (const hexframe::Error&) {
    return 0;
  }
  const std::string out = hexframe::write_mesh_bytes(mesh, HEXFRAME_FUZZ_NAME);
  hexframe::read_mesh_bytes(out, HEXFRAME_FUZZ_NAME);
  return 0;
}

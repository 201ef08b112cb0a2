// libFuzzer harness: one reader on arbitrary bytes.
//
// HEXFRAME_FUZZ_NAME is the file name handed to read_mesh_bytes, which picks
// the reader by extension ("fuzz.msh", "fuzz.mesh", "fuzz.vtk", "fuzz.vtu",
// "fuzz.inp", "fuzz.exo": the Exodus II reader writes the bytes to a
// temporary file for libexodusii, so that harness is slower). A reader may
// throw hexframe::Error; anything else (a crash, a sanitizer report, another
// exception, an allocation beyond the fuzzer's limit) is a bug. A mesh that
// reads is also written back and read again, which must succeed, and so
// must its conversions to the other formats when they lose nothing, and a
// reoriented copy when it is mirrored.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hexframe/analysis/mirrored_hexes.h"
#include "hexframe/api.h"
#include "hexframe/io/by_extension.h"
#include "hexframe/io/element_loss.h"
#include "hexframe/io/reorient_hexes.h"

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
  // Conversions the CLI allows (nothing lost, io/element_loss.h) must read
  // back with the same hexes; so must a reoriented mirrored mesh.
  for (const char* other : {"fuzz.msh", "fuzz.mesh", "fuzz.vtk", "fuzz.vtu", "fuzz.inp"}) {
    if (!hexframe::elements_lost(mesh, hexframe::format_of_name(other)).empty()) continue;
    const hexframe::HexMesh back = hexframe::read_mesh_bytes(hexframe::write_mesh_bytes(mesh, other), other);
    if (back.nhexes() != mesh.nhexes() || back.quads.size() != mesh.quads.size()) __builtin_trap();
  }
  if (hexframe::mesh_is_mirrored(mesh)) {
    hexframe::reorient_hexes(mesh);
    // A relabeled source is written anew, without its other elements (what
    // convert --reorient --drop-unsupported does).
    hexframe::WriteOptions drop;
    drop.drop_unsupported = true;
    const hexframe::HexMesh back =
        hexframe::read_mesh_bytes(hexframe::write_mesh_bytes(mesh, HEXFRAME_FUZZ_NAME, drop), HEXFRAME_FUZZ_NAME);
    if (back.hexes != mesh.hexes) __builtin_trap();
  }
  return 0;
}

// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/io/write_vtk.h"
#include "hexframe/util/error.h"
namespace hexframe {
std::string write_vtk(const HexMesh&) { throw Error("VTK writer not built yet"); }
}

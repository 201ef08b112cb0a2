// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/io/read_vtk.h"
#include "hexframe/util/error.h"
namespace hexframe {
HexMesh read_vtk(const std::string&, const std::string& name) { throw Error(name + ": VTK reader not built yet"); }
}

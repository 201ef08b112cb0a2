// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/io/write_msh.h"
#include "hexframe/util/error.h"
namespace hexframe {
std::string write_msh(const HexMesh&, int, int) { throw Error("MSH writer not built yet"); }
}

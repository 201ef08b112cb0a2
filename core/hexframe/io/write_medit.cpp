// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/io/write_medit.h"
#include "hexframe/util/error.h"
namespace hexframe {
std::string write_medit(const HexMesh&) { throw Error("MEDIT writer not built yet"); }
}

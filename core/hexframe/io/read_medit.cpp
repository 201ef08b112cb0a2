// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/io/read_medit.h"
#include "hexframe/util/error.h"
namespace hexframe {
HexMesh read_medit(const std::string&, const std::string& name) { throw Error(name + ": MEDIT reader not built yet"); }
}

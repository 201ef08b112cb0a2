// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/io/read_msh.h"
#include "hexframe/util/error.h"
namespace hexframe {
HexMesh read_msh(const std::string&, const std::string& name) { throw Error(name + ": MSH reader not built yet"); }
}

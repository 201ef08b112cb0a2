#include "hexframe_gmsh/gmsh_call.h"

#include <gmsh.h>

#include <cmath>
#include <limits>

namespace hexframe::gmsh {

std::mutex& gmsh_mutex() {
  static std::mutex m;
  return m;
}

std::string gmsh_last_error() {
  std::string error;
  try {
    ::gmsh::logger::getLastError(error);
  } catch (...) {
    return "";
  }
  return error;
}

void require_gmsh_initialized() {
  // Gmsh 4.8.4 has no isInitialized(); before initialize() every call is a
  // silent no-op, so an option read that leaves its output untouched tells.
  double value = std::numeric_limits<double>::quiet_NaN();
  try {
    ::gmsh::option::getNumber("General.Terminal", value);
  } catch (...) {
  }
  if (std::isnan(value))
    throw Error("gmsh: the Gmsh API is not initialized (call gmsh::initialize() first)");
}

}  // namespace hexframe::gmsh

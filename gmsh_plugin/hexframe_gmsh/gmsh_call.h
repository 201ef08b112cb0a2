// gmsh_call: run one Gmsh API call and turn its failures into hexframe::Error.
//
// Gmsh 4.8.4's C++ API throws a bare std::string on error (General.AbortOnError
// = 2, set by gmsh::initialize); other builds may throw std::exception. Every
// call of the Gmsh layer goes through gmsh_call so that callers only ever see
// hexframe::Error("gmsh: WHAT: message"). Query calls that fail do not leave
// Gmsh busy; open/generate failures can, so front ends set
// General.AbortOnError=0 and check gmsh_last_error() after them.
//
// gmsh_mutex(): the one lock around every Gmsh call made while the optimizer
// runs (the Gmsh API is not thread-safe, the optimizer's workers are threads).
// Cost: that of the wrapped call.
#pragma once

#include <exception>
#include <mutex>
#include <string>
#include <utility>

#include "hexframe/util/error.h"

namespace hexframe::gmsh {

std::mutex& gmsh_mutex();

// The last error message Gmsh logged ("" when none), without throwing.
std::string gmsh_last_error();

// Throws hexframe::Error unless the Gmsh API is initialized.
void require_gmsh_initialized();

template <class F>
auto gmsh_call(const char* what, F&& f) -> decltype(f()) {
  try {
    return std::forward<F>(f)();
  } catch (const std::string& message) {
    throw Error(std::string("gmsh: ") + what + ": " + message);
  } catch (const hexframe::Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("gmsh: ") + what + ": " + e.what());
  } catch (const char* message) {
    throw Error(std::string("gmsh: ") + what + ": " + (message ? message : "error"));
  } catch (...) {
    const std::string last = gmsh_last_error();
    throw Error(std::string("gmsh: ") + what + ": " + (last.empty() ? "unknown error" : last));
  }
}

}  // namespace hexframe::gmsh

# hexframe_core: the dependency-light library (C++17, Eigen only), and the CLI.
file(GLOB_RECURSE HEXFRAME_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hexframe/*.cpp)
add_library(hexframe_core STATIC ${HEXFRAME_CORE_SOURCES})
target_include_directories(hexframe_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexframe_core PUBLIC Eigen3::Eigen)
target_compile_definitions(hexframe_core PUBLIC HEXFRAME_VERSION="${PROJECT_VERSION}")
# The same numerics natively and in wasm (issue 5: the same output bitwise):
# Eigen's SSE/AVX kernels sum dot products and reductions in another order
# than the scalar code that wasm gets (Eigen has no wasm SIMD path), and on
# tangled meshes those last-bit differences grew into different untangle
# iteration counts. Scalar Eigen everywhere; the speed cost natively is in
# docs/BENCHMARKS.md. No -ffp-contract needed: neither build enables FMA.
target_compile_definitions(hexframe_core PUBLIC EIGEN_DONT_VECTORIZE)

if(NOT EMSCRIPTEN)
  find_package(Threads REQUIRED)
  target_link_libraries(hexframe_core PUBLIC Threads::Threads)
  file(GLOB HEXFRAME_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
  add_executable(hexframe ${HEXFRAME_CLI_SOURCES})
  target_link_libraries(hexframe PRIVATE hexframe_core)
endif()

# zlib, the one dependency beside Eigen: compressed VTU arrays. Optional, so
# that a build without it (wasm: the frozen Emscripten cache has no zlib port)
# still reads every uncompressed VTU and says so for a compressed one.
if(NOT EMSCRIPTEN)
  find_package(ZLIB)
endif()
# The static libhexframe's consumers link these too: what the installed
# package config and hexframe.pc add for them (cmake/hexframe_install.cmake).
set(HEXFRAME_CONFIG_DEPENDENCIES "")
set(HEXFRAME_PC_EXTRA_LIBS "")
if(ZLIB_FOUND)
  target_link_libraries(hexframe_core PUBLIC ZLIB::ZLIB)
  string(APPEND HEXFRAME_CONFIG_DEPENDENCIES "find_dependency(ZLIB)\n")
  string(APPEND HEXFRAME_PC_EXTRA_LIBS " -lz")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/hexframe/io/vtu_data.cpp
                              PROPERTIES COMPILE_DEFINITIONS HEXFRAME_HAVE_ZLIB=1)
endif()

# Exodus II (.exo, .e) through Debian's libexodusii-dev: optional, built when
# found; without it those files are refused with a message saying so.
if(NOT EMSCRIPTEN)
  find_path(EXODUS_INCLUDE_DIR exodusII.h)
  find_library(EXODUS_LIBRARY NAMES exoIIv2c exodus)
endif()
if(EXODUS_INCLUDE_DIR AND EXODUS_LIBRARY)
  message(STATUS "hexframe: Exodus II support with ${EXODUS_LIBRARY}")
  target_link_libraries(hexframe_core PUBLIC ${EXODUS_LIBRARY})
  string(APPEND HEXFRAME_PC_EXTRA_LIBS " ${EXODUS_LIBRARY}")
  target_include_directories(hexframe_core PRIVATE ${EXODUS_INCLUDE_DIR})
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/hexframe/io/read_exodus.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/hexframe/io/write_exodus.cpp
                              PROPERTIES COMPILE_DEFINITIONS HEXFRAME_HAVE_EXODUS=1)
endif()

set(HEXFRAME_CONFIG_DEPENDENCIES "${HEXFRAME_CONFIG_DEPENDENCIES}" PARENT_SCOPE)
set(HEXFRAME_PC_EXTRA_LIBS "${HEXFRAME_PC_EXTRA_LIBS}" PARENT_SCOPE)

# hexframe: a local-frame optimizer for hexahedral meshes.
#
# Builds core/ always (library hexframe_core and the CLI build/bin/hexframe),
# gmsh_plugin/ when the Gmsh SDK is found, wasm/ under Emscripten (emcmake),
# and the GoogleTest suites in tests/ through CTest.
cmake_minimum_required(VERSION 3.16)
project(hexframe VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(HEXFRAME_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(HEXFRAME_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(core)

if(EMSCRIPTEN)
  add_subdirectory(wasm)
  return()
endif()

find_path(GMSH_INCLUDE_DIR gmsh.h)
find_library(GMSH_LIBRARY gmsh)
if(GMSH_INCLUDE_DIR AND GMSH_LIBRARY AND EXISTS ${CMAKE_SOURCE_DIR}/gmsh_plugin/CMakeLists.txt)
  set(HEXFRAME_HAVE_GMSH ON)
  add_subdirectory(gmsh_plugin)
else()
  message(STATUS "Gmsh SDK not found: gmsh_plugin is not built")
endif()

include(cmake/hexframe_install.cmake)
add_subdirectory(python)

option(HEXFRAME_BUILD_TESTS "Build the GoogleTest suites" ON)
if(HEXFRAME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

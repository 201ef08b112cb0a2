# One GoogleTest executable per *_test.cpp, so a suite builds and fails alone.
# tests/core/** test the core library; tests/gmsh_plugin/** also link the Gmsh
# layer and are built only when it is. HEXFRAME_SHARED_DATA points tests that
# read the published meshes at ../shared/data/hex (they skip when absent).
find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(HEXFRAME_SHARED_DATA ${CMAKE_SOURCE_DIR}/../shared/data/hex ABSOLUTE)

function(hexframe_add_test source)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE hexframe_core GTest::gtest GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    HEXFRAME_SHARED_DATA="${HEXFRAME_SHARED_DATA}"
    HEXFRAME_CLI="$<TARGET_FILE:hexframe>"
    HEXFRAME_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(${name} hexframe)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

file(GLOB_RECURSE CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
foreach(t ${CORE_TESTS})
  hexframe_add_test(${t})
endforeach()

if(HEXFRAME_HAVE_GMSH)
  file(GLOB_RECURSE GMSH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gmsh_plugin/*_test.cpp)
  foreach(t ${GMSH_TESTS})
    hexframe_add_test(${t} hexframe_gmsh)
  endforeach()
endif()

option(HEXFRAME_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(HEXFRAME_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(install)

# gmsh_plugin: hexframe on the public Gmsh C++ API (Gmsh 4.8.4).
#   hexframe_gmsh     static library: hexframe::gmsh::optimize on the current model
#   hexframe_gmsh_c   shared library: the extern "C" entry for ctypes (Python)
#   hexframe-gmsh     the command line (build/bin)
#   python/hexframe_gmsh.py is copied to build/python
# Added by the top CMakeLists.txt when gmsh.h and libgmsh are found
# (GMSH_INCLUDE_DIR, GMSH_LIBRARY).
file(GLOB HEXFRAME_GMSH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hexframe_gmsh/*.cpp)
add_library(hexframe_gmsh STATIC ${HEXFRAME_GMSH_SOURCES})
target_include_directories(hexframe_gmsh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${GMSH_INCLUDE_DIR})
target_link_libraries(hexframe_gmsh PUBLIC hexframe_core ${GMSH_LIBRARY})

add_library(hexframe_gmsh_c SHARED ${CMAKE_CURRENT_SOURCE_DIR}/c_api/hexframe_gmsh_c.cpp)
target_include_directories(hexframe_gmsh_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/c_api)
target_link_libraries(hexframe_gmsh_c PRIVATE hexframe_gmsh)
# Export only the C entry points, not the static libraries' C++ symbols.
set_target_properties(hexframe_gmsh_c PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_link_options(hexframe_gmsh_c PRIVATE -Wl,--exclude-libs,ALL)

add_executable(hexframe-gmsh ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
target_link_libraries(hexframe-gmsh PRIVATE hexframe_gmsh)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/python/hexframe_gmsh.py
               ${CMAKE_BINARY_DIR}/python/hexframe_gmsh.py COPYONLY)

# Python-side tests: the module test, the README example and the demo, all
# with Debian's /usr/bin/python3 (the one that sees python3-gmsh).
if(NOT DEFINED HEXFRAME_BUILD_TESTS OR HEXFRAME_BUILD_TESTS)
  enable_testing()
  set(HEXFRAME_PYTHON /usr/bin/python3)
  set(HEXFRAME_PY_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
  add_test(NAME gmsh_python_module
           COMMAND ${HEXFRAME_PYTHON} ${CMAKE_SOURCE_DIR}/tests/gmsh_plugin/test_python.py)
  add_test(NAME gmsh_readme_example
           COMMAND ${HEXFRAME_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/examples/optimize_in_place.py)
  add_test(NAME gmsh_demo_part
           COMMAND ${HEXFRAME_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/examples/demo_part.py
                   --size 16 --out ${CMAKE_CURRENT_BINARY_DIR}/demo_part_test.msh --max_iter 3)
  set_tests_properties(gmsh_python_module gmsh_readme_example gmsh_demo_part PROPERTIES
                       ENVIRONMENT "${HEXFRAME_PY_ENV}" TIMEOUT 900 LABELS python)
endif()

# The hexframe Python package (pybind11), built when pybind11 is found:
#   build/python/hexframe/__init__.py   the public functions (numpy, meshio)
#   build/python/hexframe/_core*.so     the binding (hexframe_module.cpp)
#   build/python/hexframe/gmsh.py       hexframe_gmsh (gmsh_plugin) by this name
# `import hexframe` with PYTHONPATH=build/python; cmake --install puts the
# package in HEXFRAME_PYTHON_INSTALL_DIR (cmake/hexframe_install.cmake).
# The interpreter is Debian's /usr/bin/python3 (the one with numpy and
# meshio) unless Python_EXECUTABLE says otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the hexframe Python module is not built")
  return()
endif()

# Under the sanitizers, no link-time optimization (pybind11's default in
# Release): the instrumented static core is linked as it was compiled.
set(HEXFRAME_PYBIND11_EXTRAS)
if(HEXFRAME_SANITIZE)
  set(HEXFRAME_PYBIND11_EXTRAS NO_EXTRAS)
endif()
pybind11_add_module(hexframe_python MODULE ${HEXFRAME_PYBIND11_EXTRAS}
                    ${CMAKE_CURRENT_SOURCE_DIR}/hexframe_module.cpp)
target_link_libraries(hexframe_python PRIVATE hexframe_core)
set_target_properties(hexframe_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/hexframe)
foreach(f __init__.py gmsh.py)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/hexframe/${f} ${CMAKE_BINARY_DIR}/python/hexframe/${f}
                 COPYONLY)
endforeach()

install(TARGETS hexframe_python LIBRARY DESTINATION ${HEXFRAME_PYTHON_INSTALL_DIR}/hexframe)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/hexframe/__init__.py
              ${CMAKE_CURRENT_SOURCE_DIR}/hexframe/gmsh.py
        DESTINATION ${HEXFRAME_PYTHON_INSTALL_DIR}/hexframe)

if(NOT DEFINED HEXFRAME_BUILD_TESTS OR HEXFRAME_BUILD_TESTS)
  enable_testing()
  add_test(NAME python_hexframe_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_hexframe_module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
                       TIMEOUT 600 LABELS python)
endif()

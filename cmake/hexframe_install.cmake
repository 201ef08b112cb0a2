# `cmake --install build --prefix P`: what a user of the installed tree gets.
#   bin/hexframe, bin/hexframe-gmsh (when Gmsh is built)
#   lib/libhexframe.a             the core (target hexframe_core), static, PIC
#   include/hexframe/**.h         the core's headers, paths as in core/hexframe/
#   lib/cmake/hexframe/           find_package(hexframe CONFIG): hexframe::hexframe
#   lib/pkgconfig/hexframe.pc     pkg-config --cflags --libs hexframe
#   lib/libhexframe_gmsh_c.so     the Gmsh plugin's C entry (when Gmsh is built)
#   HEXFRAME_PYTHON_INSTALL_DIR   the Python modules (python/CMakeLists.txt, and
#                                 hexframe_gmsh.py with its library beside it)
# Included from the top CMakeLists.txt after core/ and gmsh_plugin/.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The installed library is libhexframe; inside the build it stays
# hexframe_core. Its include directory is the source tree when building and
# <prefix>/include when installed.
set_target_properties(hexframe_core PROPERTIES OUTPUT_NAME hexframe EXPORT_NAME hexframe)
set_property(TARGET hexframe_core PROPERTY INTERFACE_INCLUDE_DIRECTORIES
             "$<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/core>"
             "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")

install(TARGETS hexframe_core EXPORT hexframeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/core/hexframe DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
if(TARGET hexframe)
  install(TARGETS hexframe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(EXPORT hexframeTargets NAMESPACE hexframe::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexframe)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/hexframeConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/cmake/hexframeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexframe)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/hexframeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/hexframeConfig.cmake
              ${CMAKE_BINARY_DIR}/cmake/hexframeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexframe)

# pkg-config: the same flags as hexframe::hexframe's interface (Eigen through
# eigen3.pc, the scalar-Eigen define that keeps results identical to the
# build's own, threads). HEXFRAME_VERSION is not passed: only api.cpp uses it.
# The prefix is found from the .pc file's own place, so the file stays right
# under `cmake --install --prefix P` and when the tree is moved.
file(RELATIVE_PATH HEXFRAME_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${CMAKE_SOURCE_DIR}/cmake/hexframe.pc.in ${CMAKE_BINARY_DIR}/cmake/hexframe.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/cmake/hexframe.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Python modules go to <prefix>/lib/pythonX.Y/site-packages unless told
# otherwise (e.g. -DHEXFRAME_PYTHON_INSTALL_DIR=lib/python3/dist-packages).
if(NOT DEFINED HEXFRAME_PYTHON_INSTALL_DIR)
  execute_process(COMMAND /usr/bin/python3 -c "import sys; print('%d.%d' % sys.version_info[:2])"
                  OUTPUT_VARIABLE _hexframe_pyver OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT _hexframe_pyver)
    set(_hexframe_pyver 3)
  endif()
  set(HEXFRAME_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${_hexframe_pyver}/site-packages
      CACHE STRING "Where cmake --install puts the Python modules, relative to the prefix")
endif()

if(HEXFRAME_HAVE_GMSH)
  install(TARGETS hexframe-gmsh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS hexframe_gmsh_c LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  # hexframe_gmsh.py loads libhexframe_gmsh_c.so from its own directory first,
  # so the library goes beside it too.
  install(FILES ${CMAKE_SOURCE_DIR}/gmsh_plugin/python/hexframe_gmsh.py
          DESTINATION ${HEXFRAME_PYTHON_INSTALL_DIR})
  install(TARGETS hexframe_gmsh_c LIBRARY DESTINATION ${HEXFRAME_PYTHON_INSTALL_DIR})
endif()

# libFuzzer harnesses (clang only): configure with
#   CXX=clang++ cmake -S . -B build-fuzz -DHEXFRAME_FUZZ=ON -DHEXFRAME_SANITIZE=ON
# and run them with scripts/fuzz.sh.
# The library itself must carry the coverage instrumentation, or libFuzzer sees
# only the harness's few edges and mutates blind (fuzzer-no-link: counters
# without libFuzzer's main, so the CLI and tests built here still link).
target_compile_options(hexframe_core PRIVATE -fsanitize=fuzzer-no-link)
set(fuzz_formats msh mesh vtk vtu inp)
# Exodus II only when the core is built with libexodusii (core/CMakeLists.txt).
# The library is not instrumented: libFuzzer sees hexframe's edges only.
if(EXODUS_INCLUDE_DIR AND EXODUS_LIBRARY)
  list(APPEND fuzz_formats exo)
endif()
foreach(fmt ${fuzz_formats})
  add_executable(fuzz_read_${fmt} read_mesh_fuzz.cpp)
  target_compile_definitions(fuzz_read_${fmt} PRIVATE HEXFRAME_FUZZ_NAME="fuzz.${fmt}")
  target_compile_options(fuzz_read_${fmt} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_read_${fmt} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_read_${fmt} PRIVATE hexframe_core)
endforeach()
add_executable(fuzz_optimize optimize_fuzz.cpp)
target_include_directories(fuzz_optimize PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(fuzz_optimize PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_optimize PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_optimize PRIVATE hexframe_core)

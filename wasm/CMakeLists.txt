# wasm/: the Emscripten module hexframe.mjs + hexframe.wasm (embind API of
# hexframe_wasm.cpp) for the browser page and Node. Included by the top
# CMakeLists.txt under emcmake, after core/ (so hexframe_core exists).
#
# Output: ${CMAKE_BINARY_DIR}/bin/hexframe.mjs and hexframe.wasm, an ES6
# module factory `export default createHexframe(moduleArgs) -> Promise<Module>`.
# Exceptions are on for the core too: without -fexceptions C++ catch does not
# work in wasm and the optimizer ran 1.5-1.8x slower (TOOLCHAIN.md).

target_compile_options(hexframe_core PUBLIC -fexceptions)
target_link_options(hexframe_core PUBLIC -fexceptions)
# Emscripten 3.1.6's libc++ has no from_chars/to_chars for double (see the header).
target_compile_options(hexframe_core PRIVATE
  "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/compat_charconv.h")

add_executable(hexframe_wasm hexframe_wasm.cpp)
target_link_libraries(hexframe_wasm PRIVATE hexframe_core)
set_target_properties(hexframe_wasm PROPERTIES OUTPUT_NAME hexframe SUFFIX ".mjs")
target_link_options(hexframe_wasm PRIVATE
  -O3
  --bind
  -sMODULARIZE=1
  -sEXPORT_ES6=1
  -sEXPORT_NAME=createHexframe
  -sALLOW_MEMORY_GROWTH=1
  -sINITIAL_MEMORY=64MB
  -sMAXIMUM_MEMORY=4GB
  -sENVIRONMENT=web,worker,node)

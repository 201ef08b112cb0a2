#!/bin/sh
# Builds the WebAssembly module with Debian's Emscripten (emcmake) into
# build/wasm: build/wasm/bin/hexframe.mjs + hexframe.wasm.
# Usage: scripts/build_wasm.sh [build-dir]   (default: <repo>/build/wasm)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/build/wasm}
# Every emcc call needs acorn from Debian's node modules (TOOLCHAIN.md).
export NODE_PATH=/usr/share/nodejs
emcmake cmake -S "$root" -B "$out" \
  -DEigen3_DIR=/usr/share/eigen3/cmake \
  "-DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node;--no-experimental-fetch" \
  -DCMAKE_BUILD_TYPE=Release -DHEXFRAME_BUILD_TESTS=OFF
cmake --build "$out" -j2 --target hexframe_wasm
ls -l "$out/bin/hexframe.mjs" "$out/bin/hexframe.wasm"

#!/usr/bin/env bash
# Builds everything and runs every test: the README's test command (scripts/test.sh)
# and CI's (.ci/run). Steps, each fatal on failure:
#   1. native build (build/) and the GoogleTest + Python suites through ctest
#   2. the same suites under AddressSanitizer + UBSan (build-asan/)
#   3. checks on the published meshes in ../shared/data/hex, when present: SJ
#      against VTK's Verdict, and hexframe against the edge-cone outputs
#   4. the wasm build (build/wasm) and its node tests
#   5. the browser page (build/web) and its end-to-end test in Chromium
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
step() { printf '\n== %s\n' "$*"; }

step "native build"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$jobs"
step "native tests"
(cd build && ctest --output-on-failure -j "$jobs")

if [ "${HEXFRAME_SKIP_ASAN:-0}" != 1 ]; then
  step "native tests under ASan + UBSan"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEXFRAME_SANITIZE=ON > /dev/null
  cmake --build build-asan -j "$jobs"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    LSAN_OPTIONS="suppressions=$PWD/../tests/sanitizer/lsan.supp:print_suppressions=0" \
    ctest --output-on-failure -j "$jobs" -LE "python|install")
  # (The Python tests load the sanitized library into an uninstrumented
  # interpreter, which ASan refuses, and the install test builds a consumer
  # without the sanitizer flags; both run in the native step above.)
fi

shared=../shared/data/hex
if [ -d "$shared" ]; then
  step "published meshes: quality against VTK's Verdict"
  /usr/bin/python3 scripts/verdict_crosscheck.py --cli build/bin/hexframe "$shared"
  step "published meshes: hexframe against the edge-cone outputs"
  /usr/bin/python3 scripts/edge_cone_check.py --cli build/bin/hexframe "$shared"
fi

if [ -f scripts/build_wasm.sh ]; then
  step "wasm build and node tests"
  bash scripts/build_wasm.sh
  node --test tests/wasm/
fi

if [ -f scripts/build_web.sh ]; then
  step "browser page and end-to-end test"
  bash scripts/build_web.sh
  node --test tests/web/
fi
step "all tests passed"

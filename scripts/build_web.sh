#!/bin/sh
# Assembles the static site in build/web/: the page (web/*), the wasm module
# (build/wasm/bin/hexframe.mjs + .wasm, built first by build_wasm.sh unless
# --no-wasm) and three.js vendored from tests/web/node_modules (npm ci there
# when missing). Any static server can serve the result; see serve_web.sh.
# Usage: scripts/build_web.sh [--no-wasm]
# HEXFRAME_WASM_BUILD=dir takes the module from another emcmake build dir.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
wasm=${HEXFRAME_WASM_BUILD:-$root/build/wasm}
out=$root/build/web
if [ "${1:-}" != "--no-wasm" ]; then
  "$root/scripts/build_wasm.sh" "$wasm"
fi
three=$root/tests/web/node_modules/three
if [ ! -f "$three/build/three.module.js" ]; then
  (cd "$root/tests/web" && npm ci --no-audit --no-fund)
fi
rm -rf "$out"
mkdir -p "$out/vendor/three/addons/controls"
cp "$root"/web/*.html "$root"/web/*.js "$root"/web/*.css "$out/"
cp "$wasm/bin/hexframe.mjs" "$wasm/bin/hexframe.wasm" "$out/"
# three.module.js imports ./three.core.js: both are needed.
cp "$three/build/three.module.js" "$three/build/three.core.js" "$out/vendor/three/"
cp "$three/examples/jsm/controls/OrbitControls.js" "$out/vendor/three/addons/controls/"
cp "$three/LICENSE" "$out/vendor/three/LICENSE"
echo "site in $out:"
ls -l "$out"

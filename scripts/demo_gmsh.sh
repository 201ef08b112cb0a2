#!/bin/sh
# The README's main job: build a CAD bracket with Gmsh/OpenCASCADE, mesh it
# all-hex by subdivision, optimize it in place with hexframe, print the
# before/after quality table and write bracket.msh. No input needed.
#
#   scripts/demo_gmsh.sh [BUILD_DIR] [demo options: --size H --out F.msh ...]
#
# BUILD_DIR defaults to ./build (configured with the Gmsh SDK present); the
# targets needed are built first.
set -e
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[ $# -gt 0 ] && shift
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j2 --target hexframe_gmsh_c
PYTHONPATH="$build/python" exec /usr/bin/python3 "$here/gmsh_plugin/examples/demo_part.py" "$@"

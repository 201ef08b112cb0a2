#!/usr/bin/env bash
# `make bench`: every benchmark behind docs/BENCHMARKS.md, one after the
# other, each rewriting its own section of the doc (and bench/results/).
# Long (about an hour on a 2-core machine); each step can also be run alone:
#   1. bench/dataset_bench.py     the published meshes of ../shared/data/hex
#   2. bench/gmsh_compare.py      Gmsh's Relocate3D against hexframe, 10k-500k hexes
#   3. bench/make_scale_meshes.py + bench/scale_bench.py   100k, 300k, 1M hexes
#   4. bench/wasm_bench.mjs       wasm (Node, Chromium) against native
# Expects the Release build in build/ (make bench builds it first).
set -euo pipefail
cd "$(dirname "$0")/.."
step() { printf '\n== %s\n' "$*"; }
load() { cut -d' ' -f1 /proc/loadavg; }

if [ -d ../shared/data/hex ]; then
  step "dataset"
  /usr/bin/python3 bench/dataset_bench.py --cli build/bin/hexframe --note "load average $(load) at start"
else
  step "dataset: skipped (no ../shared/data/hex)"
fi
step "Gmsh comparison"
PYTHONPATH=build/python /usr/bin/python3 bench/gmsh_compare.py --build build --update-docs
step "scale"
[ -f bench/work/flange_1M.msh ] || /usr/bin/python3 bench/make_scale_meshes.py
/usr/bin/python3 bench/scale_bench.py --build build --update-docs
step "wasm"
bash scripts/build_wasm.sh
bash scripts/build_web.sh
node bench/wasm_bench.mjs --native build --wasm build/wasm --web build/web --update-docs

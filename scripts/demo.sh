#!/usr/bin/env bash
# The README's first command: on Debian 12, as root (or with sudo), install
# what is missing (scripts/setup.sh), build hexframe (Release, build/), and
# run the main job: a CAD bracket made with Gmsh/OpenCASCADE, meshed all-hex
# by subdivision, optimized in place, with a before/after quality table and
# bracket.msh written (scripts/demo_gmsh.sh). Needs only bash beforehand:
# make, cmake and the compilers come from setup.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$(nproc)"
sh scripts/demo_gmsh.sh build "$@"

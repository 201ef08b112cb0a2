#!/usr/bin/env bash
# cmake --install of the build tree BUILD into a temporary prefix, then a
# project outside the tree (tests/install/consumer) built against it twice:
# with find_package(hexframe CONFIG) and with pkg-config. Both programs must
# run and improve the min scaled Jacobian. Usage: install_test.sh BUILD
set -euo pipefail
build=$1
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/hexframe lib/libhexframe.a include/hexframe/api.h \
         include/hexframe/optimize/option_registry.h \
         lib/cmake/hexframe/hexframeConfig.cmake lib/pkgconfig/hexframe.pc; do
  [ -e "$prefix/$f" ] || { echo "missing after install: $f"; exit 1; }
done
"$prefix/bin/hexframe" --version

# 1. find_package(hexframe CONFIG REQUIRED), target hexframe::hexframe.
cmake -S "$here/consumer" -B "$work/cmake-build" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/cmake-build" > "$work/build.log"
out=$("$work/cmake-build/consumer")
echo "find_package consumer: $out"

# 2. pkg-config --cflags --libs hexframe (eigen3 comes through Requires).
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
# shellcheck disable=SC2046
${CXX:-c++} -std=c++17 -O1 "$here/consumer/main.cpp" -o "$work/consumer-pc" \
    $(pkg-config --cflags --libs hexframe)
out_pc=$("$work/consumer-pc")
echo "pkg-config consumer: $out_pc"
[ "$out" = "$out_pc" ] || { echo "the two consumers disagree"; exit 1; }

# 3. The Python package and the Gmsh module, when built, import from the
# installed site-packages directory alone and find their libraries there.
pydir=$(cmake -L -N "$build" | sed -n 's/^HEXFRAME_PYTHON_INSTALL_DIR:STRING=//p')
if [ -d "$build/python/hexframe" ]; then
  (cd "$work" && PYTHONPATH="$prefix/$pydir" /usr/bin/python3 - "$prefix" <<'PY'
import sys
import numpy as np
import hexframe
assert hexframe.__file__.startswith(sys.argv[1]), hexframe.__file__
pts = np.array([(i, j, k) for k in (0, 1) for j in (0, 1) for i in (0, 1)], float)
new, report = hexframe.optimize(pts, [[0, 1, 3, 2, 4, 5, 7, 6]])
assert report["hexes"] == 1, report
print("installed hexframe:", hexframe.__file__)
PY
  )
fi
if [ -f "$build/python/hexframe_gmsh.py" ]; then
  (cd "$work" && PYTHONPATH="$prefix/$pydir" /usr/bin/python3 -c \
    'import sys, hexframe.gmsh, hexframe_gmsh; assert hexframe.gmsh.optimize is hexframe_gmsh.optimize; p = hexframe_gmsh.library_path(); assert p.startswith(sys.argv[1]), p; print("installed hexframe_gmsh:", p)' "$prefix")
fi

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

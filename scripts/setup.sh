#!/usr/bin/env bash
# Installs what hexframe needs, on Debian 12, as root (or with sudo), once.
#
# Idempotent: asks apt only for packages that are missing (one apt-get update
# first), and runs `npm ci` for the browser tests only when their lock file
# changed since the last install. Safe to run before every build.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make ccache pkg-config          # native build
  libeigen3-dev libgtest-dev                # core and its tests
  zlib1g-dev                                # compressed VTU (optional in the build)
  libexodusii-dev                           # Exodus II .exo/.e (optional in the build)
  libgmsh-dev gmsh python3-gmsh             # gmsh_plugin, test meshes
  emscripten node-acorn                     # wasm/
  chromium                                  # the browser end-to-end test
  python3-vtk9 python3-meshio python3-numpy # independent cross-checks
  python3-matplotlib                        # benchmark plots
  pybind11-dev python3-pybind11 python3-pytest # the hexframe Python module
  clang libclang-rt-14-dev                  # fuzzing and sanitizers
)
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# The browser tests' npm packages (playwright-core drives Debian's chromium;
# it never downloads a browser).
if [ -f tests/web/package-lock.json ]; then
  stamp=tests/web/node_modules/.hexframe-lock
  if ! cmp -s tests/web/package-lock.json "$stamp" 2>/dev/null; then
    echo "setup: npm ci in tests/web"
    (cd tests/web && npm ci --no-audit --no-fund --loglevel=error)
    cp tests/web/package-lock.json "$stamp"
  fi
fi
echo "setup: all dependencies present"

#!/bin/sh
# Serves build/web/ (made by build_web.sh) on http://127.0.0.1:8080/ only.
# Usage: scripts/serve_web.sh [port]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
if [ ! -f "$root/build/web/index.html" ]; then
  echo "build/web/ is missing: run scripts/build_web.sh first" >&2
  exit 1
fi
cd "$root/build/web"
echo "hexframe page: http://127.0.0.1:${1:-8080}/"
exec /usr/bin/python3 -m http.server "${1:-8080}" --bind 127.0.0.1

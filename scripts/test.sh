#!/usr/bin/env bash
# The README's second command and CI's (.ci/run): on Debian 12, as root (or
# with sudo), install what is missing (scripts/setup.sh), then build
# everything and run every test (scripts/test_all.sh). Needs only bash
# beforehand.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/test_all.sh

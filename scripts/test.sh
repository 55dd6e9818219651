#!/usr/bin/env bash
# The README's second command: install what is missing, build, run the whole test suite.
# Tests on the real PicoFlexx recordings use $CREASE_DATA or ../shared/data and skip if absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"

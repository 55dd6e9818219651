#!/usr/bin/env bash
# The README's first command: install, build, run the main job (bin picking on the built-in
# procedural scene) and write its result and pictures to out/bin_picking/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build/bin/crease run pipelines/bin_picking.yaml --output out/bin_picking
echo "result: out/bin_picking/result.json; pictures: out/bin_picking/*.png"

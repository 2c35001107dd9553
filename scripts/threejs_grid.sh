#!/usr/bin/env bash
# Eight ARKit shapes as three.js draws them (headless Chromium, .ci/threejs/run.mjs) on the generic and on
# one adapted synthetic scan (synth seed 1, refined), in one labelled grid: docs/images/arkit-threejs.png.
#
#   bash scripts/threejs_grid.sh [FACEFIT_BINARY] [WORK_DIR]
set -euo pipefail
[ -d "$(dirname "$0")/../.ci/threejs/node_modules" ] || npm ci --prefix "$(dirname "$0")/../.ci/threejs" --no-audit --no-fund --silent
FACEFIT=${1:-target/release/facefit}
WORK=${2:-$(mktemp -d)}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHAPES=(eyeBlinkLeft mouthSmileLeft jawOpen mouthPucker browInnerUp mouthFrownRight noseSneerLeft eyeWideRight)
mkdir -p "$WORK"
"$FACEFIT" synth --out "$WORK/synth1" --seed 1 --quiet --force
"$FACEFIT" adapt --scan "$WORK/synth1/scan.obj" --landmarks "$WORK/synth1/landmarks.json" \
    --method refined --out "$WORK/adapted1" --quiet --force
"$FACEFIT" export --quiet --model "$ROOT/assets/generic" --out "$WORK/generic.glb" --morph-targets arkit
"$FACEFIT" export --quiet --model "$WORK/adapted1" --out "$WORK/adapted.glb" --morph-targets arkit
for set in generic adapted; do
    for name in "${SHAPES[@]}"; do
        node "$ROOT/.ci/threejs/run.mjs" "$WORK/$set.glb" "$WORK/$set-$name.png" "{\"$name\": 1}" >/dev/null
    done
done
python3 "$ROOT/scripts/shape_grid.py" "$WORK" "$ROOT/docs/images/arkit-threejs.png" '{set}-{shape}.png' 120,100,520,620 "${SHAPES[@]}"

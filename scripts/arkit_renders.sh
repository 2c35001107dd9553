#!/usr/bin/env bash
# Renders eight ARKit shapes (`facefit animate --arkit`) on the generic and on one adapted synthetic scan
# (synth seed 1, refined), front view, and puts them in one labelled grid: docs/images/arkit-grid.png.
#
#   bash scripts/arkit_renders.sh [FACEFIT_BINARY] [WORK_DIR]
#
# PYTHON (default python3) needs Pillow.
set -euo pipefail

FACEFIT=${1:-target/release/facefit}
WORK=${2:-$(mktemp -d)}
PYTHON=${PYTHON:-python3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHAPES=(neutral eyeBlinkLeft mouthSmileLeft jawOpen mouthPucker browInnerUp mouthFrownRight noseSneerLeft cheekSquintLeft)

mkdir -p "$WORK"
"$FACEFIT" synth --out "$WORK/synth1" --seed 1 --quiet --force
"$FACEFIT" adapt --scan "$WORK/synth1/scan.obj" --landmarks "$WORK/synth1/landmarks.json" \
    --method refined --out "$WORK/adapted1" --quiet --force
for set in generic adapted; do
    model=$ROOT/assets/generic
    [ "$set" = adapted ] && model=$WORK/adapted1
    mkdir -p "$WORK/$set"
    for name in "${SHAPES[@]}"; do
        if [ "$name" = neutral ]; then
            "$FACEFIT" animate --quiet --model "$model" --expression neutral --out "$WORK/$set/$name.obj"
        else
            "$FACEFIT" animate --quiet --model "$model" --arkit "$name" --out "$WORK/$set/$name.obj"
        fi
        rm -rf "$WORK/$set/posed-$name"
        "$PYTHON" "$ROOT/scripts/posed_model_folder.py" "$WORK/$set/$name.obj" "$model" "$WORK/$set/posed-$name"
        "$FACEFIT" render --quiet --model "$WORK/$set/posed-$name" --view front --size 320x400 \
            --out "$WORK/$set/$name.png"
    done
done
"$PYTHON" "$ROOT/scripts/shape_grid.py" "$WORK" "$ROOT/docs/images/arkit-grid.png" '{set}/{shape}.png' none "${SHAPES[@]}"

#!/usr/bin/env bash
# Renders the seven expressions on the generic model and on one adapted synthetic scan (synth seed 1,
# refined), front view at 512x640, into docs/images/, and the generic-vs-adapted montage.
#
#   bash scripts/expression_renders.sh [FACEFIT_BINARY] [WORK_DIR]
#
# FACEFIT_BINARY defaults to target/release/facefit; WORK_DIR (scratch: scan, adapted model, posed OBJs)
# to a fresh temporary folder. PYTHON (default python3) needs Pillow.
#
# Each expression: `facefit animate` writes the posed OBJ (skin, eyes, teeth); posed_model_folder.py
# puts its parts into a copy of the model folder, and `facefit render --model` draws it, so the eyes
# show their colours and the teeth their enamel (`render --scan` on the OBJ would texture the eyeballs
# with the skin's albedo).
set -euo pipefail

FACEFIT=${1:-target/release/facefit}
WORK=${2:-$(mktemp -d)}
PYTHON=${PYTHON:-python3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
IMAGES=$ROOT/docs/images
EXPRESSIONS=(happiness anger surprise sadness disgust shouting fear)
VIEW=(--view front --size 512x640)

mkdir -p "$WORK"
"$FACEFIT" synth --out "$WORK/synth1" --seed 1 --quiet
"$FACEFIT" adapt --scan "$WORK/synth1/scan.obj" --landmarks "$WORK/synth1/landmarks.json" \
    --method refined --out "$WORK/adapted1"

render_set() { # MODEL_DIR SET PREFIX: writes docs/images/expression-PREFIXNAME.png
    local model=$1 set=$2 prefix=$3 name
    mkdir -p "$WORK/anim-$set"
    for name in "${EXPRESSIONS[@]}"; do
        "$FACEFIT" animate --model "$model" --expression "$name" --out "$WORK/anim-$set/$name.obj"
        rm -rf "$WORK/posed-$set/$name"
        "$PYTHON" "$ROOT/scripts/posed_model_folder.py" "$WORK/anim-$set/$name.obj" "$model" \
            "$WORK/posed-$set/$name"
        "$FACEFIT" render --model "$WORK/posed-$set/$name" "${VIEW[@]}" \
            --out "$IMAGES/expression-$prefix$name.png"
    done
}
render_set "$ROOT/assets/generic" generic ""
render_set "$WORK/adapted1" adapted adapted-
"$PYTHON" "$ROOT/scripts/expression_montage.py" "$IMAGES" "$IMAGES/expressions-generic-vs-adapted.png"
echo "wrote $IMAGES/expression-*.png and $IMAGES/expressions-generic-vs-adapted.png (scratch in $WORK)"

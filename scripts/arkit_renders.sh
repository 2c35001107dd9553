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
"$PYTHON" - "$WORK" "$ROOT/docs/images/arkit-grid.png" "${SHAPES[@]}" <<'PY'
import sys
from PIL import Image, ImageDraw, ImageFont
work, out, names = sys.argv[1], sys.argv[2], sys.argv[3:]
tiles = {(s, n): Image.open(f"{work}/{s}/{n}.png").convert("RGB") for s in ("generic", "adapted") for n in names}
w, h = tiles[("generic", names[0])].size
label = 28
grid = Image.new("RGB", (w * len(names), 2 * (h + label)), "white")
draw = ImageDraw.Draw(grid)
try:
    font = ImageFont.truetype("DejaVuSans.ttf", 18)
except OSError:
    font = ImageFont.load_default()
for row, s in enumerate(("generic", "adapted")):
    for col, n in enumerate(names):
        x, y = col * w, row * (h + label)
        draw.text((x + 8, y + 4), f"{n} ({s})" if col == 0 else n, fill="black", font=font)
        grid.paste(tiles[(s, n)], (x, y + label))
grid.save(out)
print(out)
PY

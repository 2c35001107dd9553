#!/usr/bin/env bash
# The texture before/after renders in docs/images/: the Lee Perry-Smith scan and a two-view atlas
# synthetic scan (synth seed 4, --atlas two-view), each adapted in paper and refined mode, drawn as
# facefit wrote them before the bake (Eq. 20's per-vertex scan UVs into the scan's atlas, written by
# `examples/eq20_model.rs`) and as `facefit adapt` writes them now (the bake), plus one 2 x 2 montage
# per scan.
#
#   bash scripts/texture_renders.sh [FACEFIT_BINARY] [WORK_DIR]
#
# FACEFIT_BINARY defaults to target/release/facefit; WORK_DIR (scratch) to a fresh temporary folder.
# Needs ../shared/data/lee-perry-smith beside the checkout; PYTHON (default python3) needs Pillow.
set -euo pipefail

FACEFIT=${1:-target/release/facefit}
WORK=${2:-$(mktemp -d)}
PYTHON=${PYTHON:-python3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
IMAGES=$ROOT/docs/images
VIEW=(--view front --size 512x640)

mkdir -p "$WORK"
(cd "$ROOT" && cargo build --release --example eq20_model)
EQ20=$ROOT/target/release/examples/eq20_model

"$FACEFIT" synth --quiet --out "$WORK/two-view" --seed 4 --triangles 60000 --atlas two-view

render_scan() { # NAME SCAN LANDMARKS
    local name=$1 scan=$2 landmarks=$3 method
    for method in paper refined; do
        "$EQ20" "$scan" "$landmarks" "$method" "$WORK/$name-$method-eq20"
        "$FACEFIT" render --quiet --model "$WORK/$name-$method-eq20" "${VIEW[@]}" \
            --out "$IMAGES/texture-$name-$method-before.png"
        "$FACEFIT" adapt --quiet --scan "$scan" --landmarks "$landmarks" --method "$method" \
            --out "$WORK/$name-$method-baked"
        "$FACEFIT" render --quiet --model "$WORK/$name-$method-baked" "${VIEW[@]}" \
            --out "$IMAGES/texture-$name-$method-after.png"
    done
    "$PYTHON" - "$IMAGES" "$name" <<'PY'
import sys
from pathlib import Path
from PIL import Image, ImageDraw, ImageFont

images, name = Path(sys.argv[1]), sys.argv[2]
cols = [("before: Eq. 20 scan UVs", "before"), ("after: the bake", "after")]
rows = ["paper", "refined"]
tiles = [[Image.open(images / f"texture-{name}-{r}-{c}.png").convert("RGB") for _, c in cols] for r in rows]
w, h = tiles[0][0].size
tw, th = w // 2, h // 2
label_w, header_h = 90, 34
try:
    f = ImageFont.truetype("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", 17)
except OSError:
    f = ImageFont.load_default(17)
sheet = Image.new("RGB", (label_w + 2 * tw, header_h + 2 * th), (58, 60, 66))
draw = ImageDraw.Draw(sheet)
for c, (label, _) in enumerate(cols):
    draw.text((label_w + c * tw + tw // 2, header_h // 2), label, fill=(235, 235, 235), font=f, anchor="mm")
for r, row in enumerate(rows):
    draw.text((label_w // 2, header_h + r * th + th // 2), row, fill=(235, 235, 235), font=f, anchor="mm")
    for c in range(2):
        sheet.paste(tiles[r][c].resize((tw, th), Image.LANCZOS), (label_w + c * tw, header_h + r * th))
sheet.save(images / f"texture-{name}.png")
PY
}
render_scan lee-perry-smith "$ROOT/../shared/data/lee-perry-smith/head.obj" \
    "$ROOT/assets/real/lee-perry-smith.landmarks.json"
render_scan two-view "$WORK/two-view/scan.obj" "$WORK/two-view/landmarks.json"
echo "wrote $IMAGES/texture-*.png (scratch in $WORK)"

#!/usr/bin/env python3
"""The generic-vs-adapted expression montage: 2 rows (generic, adapted) x 7 columns, labelled.

Usage: expression_montage.py IMAGES_DIR OUT.png [TILE_SCALE]
Reads IMAGES_DIR/expression-NAME.png and IMAGES_DIR/expression-adapted-NAME.png.
"""

import sys
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

NAMES = ["happiness", "anger", "surprise", "sadness", "disgust", "shouting", "fear"]
ROWS = [("generic", "expression-{}.png"), ("adapted\n(synth seed 1)", "expression-adapted-{}.png")]
BACKGROUND = (58, 60, 66)
TEXT = (235, 235, 235)


def font(size):
    for path in ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "DejaVuSans.ttf"]:
        try:
            return ImageFont.truetype(path, size)
        except OSError:
            pass
    return ImageFont.load_default(size)


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    images, out = Path(sys.argv[1]), Path(sys.argv[2])
    scale = float(sys.argv[3]) if len(sys.argv) == 4 else 0.5
    tiles = [[Image.open(images / pattern.format(n)).convert("RGB") for n in NAMES] for _, pattern in ROWS]
    w, h = tiles[0][0].size
    tw, th = round(w * scale), round(h * scale)
    label_w, header_h = round(th * 0.5), round(th * 0.14)
    sheet = Image.new("RGB", (label_w + tw * len(NAMES), header_h + th * len(ROWS)), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    head_font, row_font = font(round(header_h * 0.55)), font(round(header_h * 0.45))
    for c, name in enumerate(NAMES):
        x = label_w + c * tw + tw // 2
        draw.text((x, header_h // 2), name, fill=TEXT, font=head_font, anchor="mm")
    for r, (label, _) in enumerate(ROWS):
        y = header_h + r * th
        draw.multiline_text((label_w // 2, y + th // 2), label, fill=TEXT, font=row_font,
                            anchor="mm", align="center")
        for c, tile in enumerate(tiles[r]):
            if tile.size != (w, h):
                sys.exit(f"{NAMES[c]} ({label}): {tile.size}, expected {(w, h)}")
            sheet.paste(tile.resize((tw, th), Image.LANCZOS), (label_w + c * tw, y))
    sheet.save(out, optimize=True)


if __name__ == "__main__":
    main()

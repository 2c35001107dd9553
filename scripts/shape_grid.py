#!/usr/bin/env python3
"""A labelled grid of face renders: one row per model set, one column per shape.

Usage: shape_grid.py DIR OUT.png SUFFIX_FORMAT CROP SHAPE...

DIR holds one PNG per (set, shape), named by SUFFIX_FORMAT ("{set}/{shape}.png" or "{set}-{shape}.png");
the sets are generic and adapted. CROP is "left,top,right,bottom" or "none". Needs Pillow.
"""
import sys

from PIL import Image, ImageDraw, ImageFont


def main():
    work, out, pattern, crop, names = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
    box = None if crop == "none" else tuple(int(v) for v in crop.split(","))
    sets = ("generic", "adapted")
    tiles = {}
    for s in sets:
        for n in names:
            tile = Image.open(f"{work}/" + pattern.format(set=s, shape=n)).convert("RGB")
            tiles[(s, n)] = tile.crop(box) if box else tile
    w, h = tiles[(sets[0], names[0])].size
    label = 28
    grid = Image.new("RGB", (w * len(names), len(sets) * (h + label)), "white")
    draw = ImageDraw.Draw(grid)
    try:
        font = ImageFont.truetype("DejaVuSans.ttf", 18)
    except OSError:
        font = ImageFont.load_default()
    for row, s in enumerate(sets):
        for col, n in enumerate(names):
            x, y = col * w, row * (h + label)
            draw.text((x + 8, y + 4), f"{n} ({s})" if col == 0 else n, fill="black", font=font)
            grid.paste(tiles[(s, n)], (x, y + label))
    grid.save(out)
    print(out)


if __name__ == "__main__":
    main()

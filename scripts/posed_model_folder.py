#!/usr/bin/env python3
"""Turns the OBJ that `facefit animate` writes into a model folder `facefit render --model` can draw.

`facefit animate --out F.obj` writes one OBJ with the parts `o skin`, `o eyes`, `o teeth_upper` and
`o teeth_lower` (global vertex indices, the skin textured through F.mtl). `facefit render --scan F.obj`
draws all of it as one textured mesh, so the eyes (which have vertex colours, no UVs) come out skin
coloured and look closed. `render --model` draws the eyes in their colours and the teeth in enamel, so
this script splits the posed OBJ into skin.obj / eyes.obj / teeth.obj and puts them in a copy of the
model folder the expression was posed on (rig.json, skull, jaw, albedo, skin.mtl from there).

Usage: posed_model_folder.py POSED.obj BASE_MODEL_DIR OUT_DIR
"""

import shutil
import sys
from pathlib import Path


def split_parts(path):
    """The parts of an OBJ in file order: name -> (v lines, vt lines, f lines), indices 1-based global."""
    parts = {}
    order = []
    current = None
    for line in Path(path).read_text().splitlines():
        if line.startswith("o "):
            current = line[2:].strip()
            parts[current] = ([], [], [])
            order.append(current)
        elif current is None:
            continue
        elif line.startswith("v "):
            parts[current][0].append(line)
        elif line.startswith("vt "):
            parts[current][1].append(line)
        elif line.startswith("f "):
            parts[current][2].append(line)
    return order, parts


def reindex(face, v_off, vt_off):
    out = []
    for corner in face.split()[1:]:
        fields = corner.split("/")
        fields[0] = str(int(fields[0]) - v_off)
        if len(fields) > 1 and fields[1]:
            fields[1] = str(int(fields[1]) - vt_off)
        out.append("/".join(fields))
    return "f " + " ".join(out)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    posed, base, out = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
    order, parts = split_parts(posed)
    expected = ["skin", "eyes", "teeth_upper", "teeth_lower"]
    if order != expected:
        sys.exit(f"{posed}: expected the parts {expected}, found {order}")
    out.mkdir(parents=True, exist_ok=True)
    for name in ["rig.json", "skull.obj", "jaw.obj", "skin.mtl", "albedo.png"]:
        shutil.copy(base / name, out / name)

    # Offsets of each part's first vertex / texture coordinate in the global numbering.
    offsets = {}
    v_off = vt_off = 0
    for name in order:
        offsets[name] = (v_off, vt_off)
        v_off += len(parts[name][0])
        vt_off += len(parts[name][1])

    def part_lines(name, local_v_off=0, local_vt_off=0):
        v, vt, f = parts[name]
        g_v, g_vt = offsets[name]
        return (
            [f"o {name}"]
            + v
            + vt
            + [reindex(face, g_v - local_v_off, g_vt - local_vt_off) for face in f]
        )

    header = "# written by scripts/posed_model_folder.py from " + posed.name
    skin = [header, "mtllib skin.mtl", "usemtl skin"] + part_lines("skin")
    (out / "skin.obj").write_text("\n".join(skin) + "\n")
    (out / "eyes.obj").write_text("\n".join([header] + part_lines("eyes")) + "\n")
    upper = part_lines("teeth_upper")
    lower = part_lines(
        "teeth_lower",
        local_v_off=len(parts["teeth_upper"][0]),
        local_vt_off=len(parts["teeth_upper"][1]),
    )
    (out / "teeth.obj").write_text("\n".join([header] + upper + lower) + "\n")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Accuracy table of facefit's adaptation (docs/ACCURACY.md).

For seeds 1-5 of each family (`--families`, realistic and uniform): `facefit synth --seed S --triangles 120000
--noise 0.05 --holes --pose random --family F`, then `facefit adapt`
in paper and refined mode with the exact target landmarks of landmarks.json, then `facefit eval` against truth.json.
Prints a Markdown table (seed x mode x eval figures and timings) and a summary. A third row per seed, "truth",
scores the generic skin placed exactly on its truth.json correspondences: the floor of surface_rms_iod that the
generic's resolution allows (its chordal error against the dense truth surface), which no fit of this skin reaches.

    cargo build --release && python3 scripts/accuracy.py [--seeds 1 2 3 4 5] [--families realistic uniform] \
        [--out docs/ACCURACY.md]

A second table, `expression_transfer` (DESIGN §5: each built-in expression on the adapted model against the generic,
relative L2 after the similarity of the rest skins), covers the real scan (Lee Perry-Smith, when ../shared/data holds
it) and synthetic seeds 1-3 with `facefit synth`'s default options, both modes, plus each seed's generic placed on its
truth (the perfect fit: what the person's proportions alone leave). `--transfer-only` writes just that table.
"""
import argparse
import os
import shutil
import statistics
import sys
import tempfile

import facefit_cli


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--triangles", type=int, default=120000)
    ap.add_argument("--out", default=None)
    ap.add_argument("--transfer-only", action="store_true")
    ap.add_argument("--families", nargs="+", default=["realistic", "uniform"],
                    help="synthetic families, each its own table (realistic between <!-- table -->, the others "
                         "between <!-- table FAMILY -->)")
    a = ap.parse_args()
    transfer = transfer_table()
    if a.out:
        replace_between(a.out, "<!-- transfer -->", "<!-- /transfer -->", transfer)
    print(transfer)
    if a.transfer_only:
        return 0
    for family in a.families:
        text = family_table(a, family)
        print(f"{family}:\n{text}")
        if a.out:
            marker = "table" if family == "realistic" else f"table {family}"
            replace_between(a.out, f"<!-- {marker} -->", f"<!-- /{marker} -->", text)
    return 0


def family_table(a, family):
    """The table and summary of seeds A.seeds of FAMILY, both modes and the floor."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in a.seeds:
            scan = os.path.join(tmp, f"scan{seed}")
            facefit_cli.synth(scan, seed, a.triangles, family=family)
            for method in ("paper", "refined"):
                out = os.path.join(tmp, f"fit{seed}-{method}")
                report, _ = facefit_cli.adapt(scan, method, out)
                ev = facefit_cli.evaluate(out, scan)
                rows.append(dict(seed=seed, method=method, report=report, eval=ev))
            floor = os.path.join(tmp, f"fit{seed}-truth")
            place_on_truth(os.path.join(tmp, f"fit{seed}-paper"), os.path.join(scan, "truth.json"), floor)
            rows.append(dict(seed=seed, method="truth", report=None, eval=facefit_cli.evaluate(floor, scan)))
    lines = [
        "| seed | mode | anatomy mean | anatomy max | surface_rms_iod | surface ÷ floor | correspondence_rms_iod | covered | correspondence_max_iod | flipped | unmatched (inconsistent) | total ms |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        rep, ev = r["report"], r["eval"]
        if rep is None:
            lines.append(f"| {r['seed']} | truth (floor) | {ev['evaluation_points_mean_iod']:.4f} | "
                         f"{ev['evaluation_points_max_iod']:.4f} | {ev['surface_rms_iod']:.5f} | {ev['surface_over_floor']:.2f} | "
                         f"{ev['correspondence_rms_iod']:.4f} | {ev['correspondence_rms_iod_covered']:.4f} | "
                         f"{ev['correspondence_max_iod']:.4f} | | | |")
            continue
        lines.append(
            f"| {r['seed']} | {r['method']} | {ev['evaluation_points_mean_iod']:.4f} | {ev['evaluation_points_max_iod']:.4f} | "
            f"{ev['surface_rms_iod']:.5f} | {ev['surface_over_floor']:.2f} | {ev['correspondence_rms_iod']:.4f} | "
            f"{ev['correspondence_rms_iod_covered']:.4f} | {ev['correspondence_max_iod']:.4f} | {rep['flipped_triangles']} | "
            f"{rep['unmatched_vertices']} ({rep.get('inconsistent_matches', 0)}) | {rep['timings_ms']['total']:.1f} |")
    summary = []
    for method in ("paper", "refined"):
        sel = [r for r in rows if r["method"] == method]
        summary.append(
            f"- {method}: anatomy mean {statistics.mean(r['eval']['evaluation_points_mean_iod'] for r in sel):.4f} "
            f"(worst point {max(r['eval']['evaluation_points_max_iod'] for r in sel):.4f}), surface ÷ floor max "
            f"{max(r['eval']['surface_over_floor'] for r in sel):.2f}, surface_rms_iod mean {statistics.mean(r['eval']['surface_rms_iod'] for r in sel):.5f} "
            f"(max {max(r['eval']['surface_rms_iod'] for r in sel):.5f}), correspondence_rms_iod mean "
            f"{statistics.mean(r['eval']['correspondence_rms_iod'] for r in sel):.4f} "
            f"(max {max(r['eval']['correspondence_rms_iod'] for r in sel):.4f}), flipped total "
            f"{sum(r['report']['flipped_triangles'] for r in sel)}, total time median "
            f"{statistics.median(r['report']['timings_ms']['total'] for r in sel):.1f} ms")
    floors = [r["eval"]["surface_rms_iod"] for r in rows if r["method"] == "truth"]
    summary.append(f"- truth (floor): surface_rms_iod mean {statistics.mean(floors):.5f} (min {min(floors):.5f})")
    return "\n".join(lines) + "\n\nSummary:\n" + "\n".join(summary) + "\n"


def replace_between(path, start, end, text):
    """Puts TEXT between the markers START and END of the file PATH (appending them when absent)."""
    old = open(path).read() if os.path.exists(path) else ""
    if start in old and end in old:
        header, rest = old.split(start, 1)
        footer = rest.split(end, 1)[1]
    else:
        header, footer = old.rstrip("\n") + "\n\n", "\n"
    with open(path, "w") as f:
        f.write(header + start + "\n" + text + end + footer)


EXPRESSIONS = ("happiness", "anger", "surprise", "sadness", "disgust", "shouting", "fear")
REAL_SCAN = os.path.join(facefit_cli.ROOT, "..", "shared", "data", "lee-perry-smith", "head.obj")
REAL_LANDMARKS = os.path.join(facefit_cli.ROOT, "assets", "real", "lee-perry-smith.landmarks.json")


def transfer_table():
    """The `expression_transfer` table: one row per scan and mode, one column per expression."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        if os.path.exists(REAL_SCAN):
            for method in ("paper", "refined"):
                out = os.path.join(tmp, f"lps-{method}")
                facefit_cli.run("adapt", "--scan", REAL_SCAN, "--landmarks", REAL_LANDMARKS, "--method", method,
                                "--out", out)
                rows.append(("Lee Perry-Smith", method, facefit_cli.transfer(out)))
        for seed in (1, 2, 3):
            scan = os.path.join(tmp, f"scan{seed}")
            facefit_cli.run("synth", "--out", scan, "--seed", seed)
            for method in ("paper", "refined"):
                out = os.path.join(tmp, f"fit{seed}-{method}")
                facefit_cli.adapt(scan, method, out)
                rows.append((f"synthetic {seed}", method, facefit_cli.transfer(out)))
            floor = os.path.join(tmp, f"fit{seed}-truth")
            place_on_truth(os.path.join(tmp, f"fit{seed}-paper"), os.path.join(scan, "truth.json"), floor)
            rows.append((f"synthetic {seed}", "truth (perfect fit)", facefit_cli.transfer(floor)))
    lines = ["| scan | mode | " + " | ".join(EXPRESSIONS) + " | worst |",
             "| --- | --- | " + " | ".join("---:" for _ in EXPRESSIONS) + " | ---: |"]
    for scan, method, t in rows:
        lines.append(f"| {scan} | {method} | " + " | ".join(f"{t[e]:.3f}" for e in EXPRESSIONS) +
                     f" | {max(t.values()):.3f} |")
    fits = [t for _, method, t in rows if not method.startswith("truth")]
    worst = ", ".join(f"{e} {max(t[e] for t in fits):.3f}" for e in EXPRESSIONS)
    return "\n".join(lines) + f"\n\nWorst over the fits, per expression: {worst}.\n"


def place_on_truth(fit_dir, truth_json, out):
    """Copies the model folder FIT_DIR to OUT with skin.obj's vertices moved onto their truth correspondences."""
    import json
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(fit_dir, out)
    with open(truth_json) as f:
        truth = json.load(f)["correspondence"]
    skin = os.path.join(out, "skin.obj")
    with open(skin) as f:
        lines = f.readlines()
    i = 0
    for k, line in enumerate(lines):
        if line.startswith("v "):
            lines[k] = "v %.6f %.6f %.6f\n" % tuple(truth[i])
            i += 1
    with open(skin, "w") as f:
        f.writelines(lines)


if __name__ == "__main__":
    sys.exit(main())

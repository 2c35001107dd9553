#!/usr/bin/env python3
"""Accuracy table of facefit's adaptation (docs/ACCURACY.md).

For seeds 1-5: `facefit synth --seed S --triangles 120000 --noise 0.05 --holes --pose random`, then `facefit adapt`
in paper and refined mode with the exact target landmarks of landmarks.json, then `facefit eval` against truth.json.
Prints a Markdown table (seed x mode x eval figures and timings) and a summary.

    cargo build --release && python3 scripts/accuracy.py [--seeds 1 2 3 4 5] [--out docs/ACCURACY.md]
"""
import argparse
import os
import statistics
import sys
import tempfile

import facefit_cli


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--triangles", type=int, default=120000)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in a.seeds:
            scan = os.path.join(tmp, f"scan{seed}")
            facefit_cli.synth(scan, seed, a.triangles)
            for method in ("paper", "refined"):
                out = os.path.join(tmp, f"fit{seed}-{method}")
                report, _ = facefit_cli.adapt(scan, method, out)
                ev = facefit_cli.evaluate(out, scan)
                rows.append(dict(seed=seed, method=method, report=report, eval=ev))
    lines = [
        "| seed | mode | surface_rms_iod | correspondence_rms_iod | correspondence_max_iod | flipped | unmatched | insertion off skin (× IOD) | total ms |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        rep, ev = r["report"], r["eval"]
        lines.append(
            f"| {r['seed']} | {r['method']} | {ev['surface_rms_iod']:.5f} | {ev['correspondence_rms_iod']:.4f} | "
            f"{ev['correspondence_max_iod']:.4f} | {rep['flipped_triangles']} | {rep['unmatched_vertices']} | "
            f"{rep['insertion_off_skin_max_iod']:.2e} | {rep['timings_ms']['total']:.1f} |")
    summary = []
    for method in ("paper", "refined"):
        sel = [r for r in rows if r["method"] == method]
        summary.append(
            f"- {method}: surface_rms_iod mean {statistics.mean(r['eval']['surface_rms_iod'] for r in sel):.5f} "
            f"(max {max(r['eval']['surface_rms_iod'] for r in sel):.5f}), correspondence_rms_iod mean "
            f"{statistics.mean(r['eval']['correspondence_rms_iod'] for r in sel):.4f} "
            f"(max {max(r['eval']['correspondence_rms_iod'] for r in sel):.4f}), flipped total "
            f"{sum(r['report']['flipped_triangles'] for r in sel)}, total time median "
            f"{statistics.median(r['report']['timings_ms']['total'] for r in sel):.1f} ms")
    text = "\n".join(lines) + "\n\nSummary:\n" + "\n".join(summary) + "\n"
    print(text)
    if a.out:
        header = open(a.out).read().split("<!-- table -->")[0] if os.path.exists(a.out) else ""
        with open(a.out, "w") as f:
            f.write(header + "<!-- table -->\n" + text)


if __name__ == "__main__":
    sys.exit(main())

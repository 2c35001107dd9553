#!/usr/bin/env python3
"""facefit against trimesh's non-rigid ICP on the same synthetic scans (issue 10).

For each size and seed: `facefit synth --seed S --triangles N --noise 0.05 --holes --pose random` (the issue 4
benchmark scan), then
- facefit paper mode and refined mode (`facefit adapt` with the scan's landmarks.json: the exact target pixels);
- trimesh `registration.nricp_amberg` and `registration.nricp_sumner` with their default steps, and amberg with the
  "fast" setting of SETTINGS below. Template: the generic skin (assets/generic/skin.obj, vertex order kept).
  Constraints: the generic's six landmarks (rig.json, triangle + barycentric) paired with the truth's `landmarks3d` (the 3D points the pixels of
  landmarks.json denote). Pre-alignment: a similarity (rotation, uniform scale, translation) fitted to those six
  pairs in the least-squares sense (Umeyama 1991), applied to the template before the call.
All results are written as adapted model folders and scored by `facefit eval` against truth.json.

Timing:
- facefit: `total` of its report.json (prepare + landmarks + global + local [+ refine] + muscles: loaded meshes in,
  adapted model out) and the wall time of the whole `facefit adapt` process (start, reading the generic and the
  scan's OBJ, the pipeline, the report's metrics, writing the folder);
- trimesh: time.perf_counter around the pre-alignment plus the registration call (which builds trimesh's proximity
  structures for the scan inside it); reading the OBJ files and writing the folder are outside it.
Both run on one core (run.sh pins the BLAS thread pools to 1 thread; facefit's pipeline is single-threaded).
Flipped triangles are counted the same way for all methods: a triangle whose normal after fitting makes an angle over
90 degrees with its normal in the pre-aligned template (facefit's own report counts against its global stage).

    benches/compare/run.sh [--quick] [--sizes 15000 60000 120000] [--seeds 1 2 3]
"""
import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import facefit_cli  # noqa: E402

GENERIC = os.path.join(ROOT, "assets", "generic")

# trimesh's nricp settings. "default" is the installed package's own schedule (steps=None): amberg runs 4 steps of up
# to 10 iterations (each a closest-point query and a sparse solve of 4 x 3,214 unknowns), sumner 4 solves.
# "fast": amberg's default schedule cut to at most 3 iterations per step. Chosen on seed 1 at 15k triangles, where it
# took 45 % of the default's time at the same accuracy (surface_rms_iod 0.020 vs 0.019, correspondence_rms_iod 0.086
# vs 0.086); fewer steps for sumner (3) cost flipped triangles and correspondence without a clear saving in time,
# since its time is the sparse LU factorisation of each step.
SETTINGS = {
    ("amberg", "default"): {},
    ("amberg", "fast"): dict(steps=[[0.01, 10, 0.5, 3], [0.02, 5, 0.5, 3], [0.03, 2.5, 0.5, 3], [0.01, 0, 0.0, 3]]),
    ("sumner", "default"): {},
}


def read_obj(path):
    """Positions (n, 3) float64 and triangles (m, 3) int64 of an OBJ file, in file order (no merging, unlike
    trimesh.load, so the template keeps the generic's vertex numbering that rig.json and truth.json use)."""
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                v.append(line.split()[1:4])
            elif line.startswith("f "):
                idx = [int(t.split("/")[0]) for t in line.split()[1:]]
                for k in range(1, len(idx) - 1):
                    f.append((idx[0], idx[k], idx[k + 1]))
    faces = np.asarray(f, dtype=np.int64)
    faces = np.where(faces > 0, faces - 1, faces + len(v))
    return np.asarray(v, dtype=np.float64), faces


def write_skin(template_obj, positions, out_path):
    """skin.obj of TEMPLATE_OBJ with its `v` lines replaced by POSITIONS (texture coordinates, faces and groups
    kept)."""
    it = iter(positions)
    lines = []
    with open(template_obj) as fh:
        for line in fh:
            if line.startswith("v "):
                x, y, z = next(it)
                line = f"v {x:.6f} {y:.6f} {z:.6f}\n"
            lines.append(line)
    with open(out_path, "w") as fh:
        fh.writelines(lines)


def surface_points(vertices, faces, points):
    """3D positions of rig.json surface points ({triangle, bary})."""
    tri = np.array([p["triangle"] for p in points])
    bary = np.array([p["bary"] for p in points], dtype=np.float64)
    return np.einsum("ij,ijk->ik", bary, vertices[faces[tri]])


def similarity(src, dst):
    """The least-squares similarity dst ~ s R src + t of point pairs (Umeyama 1991), as a function."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    a, b = src - mu_s, dst - mu_d
    u, sig, vt = np.linalg.svd(b.T @ a / len(src))
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    r = u @ d @ vt
    s = np.trace(np.diag(sig) @ d) / (a ** 2).sum(1).mean()
    return lambda p: s * p @ r.T + (mu_d - s * r @ mu_s)


def face_normals(vertices, faces):
    n = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)


def flipped(reference, fitted, faces):
    """Triangles whose normal turned by more than 90 degrees from REFERENCE to FITTED."""
    return int((np.einsum("ij,ij->i", face_normals(reference, faces), face_normals(fitted, faces)) < 0).sum())


class Generic:
    """The template: generic skin, its faces and its six landmarks as (triangles, barycentrics)."""

    def __init__(self):
        self.obj = os.path.join(GENERIC, "skin.obj")
        self.vertices, self.faces = read_obj(self.obj)
        with open(os.path.join(GENERIC, "rig.json")) as fh:
            self.rig = json.load(fh)
        self.names = sorted(self.rig["landmarks"])
        marks = [self.rig["landmarks"][n] for n in self.names]
        self.landmark_points = surface_points(self.vertices, self.faces, marks)
        self.landmarks = (np.array([m["triangle"] for m in marks]), np.array([m["bary"] for m in marks]))

    def targets(self, scan_dir):
        """The truth's landmarks3d of SCAN_DIR, in the order of self.names."""
        with open(os.path.join(scan_dir, "truth.json")) as fh:
            marks = json.load(fh)["landmarks3d"]
        return np.array([marks[n] for n in self.names], dtype=np.float64)

    def write_model(self, positions, out):
        """An adapted model folder `facefit eval` accepts: the generic's files with skin.obj's positions replaced."""
        shutil.copytree(GENERIC, out)
        write_skin(self.obj, positions, os.path.join(out, "skin.obj"))


def run_trimesh(generic, scan_dir, variant, out):
    """One trimesh registration (variant: a key of SETTINGS) onto SCAN_DIR's scan; writes the model
    folder OUT and returns (seconds, fitted positions, pre-aligned template)."""
    import trimesh
    from trimesh import registration

    method, setting = variant
    sv, sf = read_obj(os.path.join(scan_dir, "scan.obj"))
    scan = trimesh.Trimesh(sv, sf, process=False)
    targets = generic.targets(scan_dir)
    kwargs = SETTINGS[variant]
    fn = registration.nricp_amberg if method == "amberg" else registration.nricp_sumner

    start = time.perf_counter()
    aligned = similarity(generic.landmark_points, targets)(generic.vertices)
    template = trimesh.Trimesh(aligned, generic.faces, process=False)
    fitted = fn(template, scan, source_landmarks=generic.landmarks, target_positions=targets, **kwargs)
    seconds = time.perf_counter() - start

    generic.write_model(fitted, out)
    return seconds, np.asarray(fitted), aligned


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[15000, 60000, 120000])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--quick", action="store_true", help="seed 1 only, at 15k and 60k triangles")
    ap.add_argument("--methods", nargs="+", default=None, help="subset of the method names")
    ap.add_argument("--results", default=os.path.join(HERE, "results"), help="folder for results.json/.md")
    ap.add_argument("--doc", default=None, help="Markdown file whose <!-- compare --> section gets the table")
    ap.add_argument("--plot", default=None, help="PNG of time against triangles (log-log)")
    ap.add_argument("--bench", default=None,
                    help="`facefit bench --json` output to add to the plot (paper and refined totals up to 1.9M)")
    ap.add_argument("--keep", default=None, help="keep scans and fitted models in this folder")
    ap.add_argument("--from-results", default=None, help="render the tables and plot of a results.json, run nothing")
    a = ap.parse_args()
    if a.quick:
        a.sizes, a.seeds = [15000, 60000], [1]
    if a.from_results:
        with open(a.from_results) as fh:
            saved = json.load(fh)
        rows = saved["rows"]
        sizes = list(dict.fromkeys(r["size"] for r in rows))
        methods = list(dict.fromkeys(r["method"] for r in rows))
        publish(a, rows, methods, sizes, saved["machine"])
        return

    methods = ["facefit paper", "facefit refined"] + [f"trimesh {m} ({s})" for m, s in SETTINGS]
    if a.methods:
        methods = [m for m in methods if any(s in m for s in a.methods)]
    generic = Generic()
    rows = []
    work = a.keep or tempfile.mkdtemp(prefix="facefit-compare-")
    try:
        for size in a.sizes:
            for seed in a.seeds:
                scan = facefit_cli.synth(os.path.join(work, f"scan-{size}-{seed}"), seed, size)
                aligned = similarity(generic.landmark_points, generic.targets(scan))(generic.vertices)
                triangles = len(read_obj(os.path.join(scan, "scan.obj"))[1])
                for m in methods:
                    out = os.path.join(work, f"fit-{size}-{seed}-{m.replace(' ', '_').replace('(', '').replace(')', '')}")
                    row = dict(method=m, size=size, triangles=triangles, seed=seed)
                    if m.startswith("facefit"):
                        report, wall = facefit_cli.adapt(scan, m.split()[1], out)
                        fitted = read_obj(os.path.join(out, "skin.obj"))[0]
                        row.update(seconds=report["timings_ms"]["total"] / 1000.0, wall_seconds=wall,
                                   report_flipped=report["flipped_triangles"], timings_ms=report["timings_ms"])
                    else:
                        variant = (m.split()[1], m.split("(")[1].rstrip(")"))
                        seconds, fitted, _ = run_trimesh(generic, scan, variant, out)
                        row.update(seconds=seconds, wall_seconds=seconds)
                    ev = facefit_cli.evaluate(out, scan)
                    row.update(flipped=flipped(aligned, fitted, generic.faces),
                               surface_rms_iod=ev["surface_rms_iod"],
                               correspondence_rms_iod=ev["correspondence_rms_iod"],
                               correspondence_max_iod=ev["correspondence_max_iod"])
                    rows.append(row)
                    print(f"{size:>8} seed {seed} {m:<26} {row['seconds'] * 1000:10.1f} ms  surface "
                          f"{row['surface_rms_iod']:.4f}  corr {row['correspondence_rms_iod']:.4f}  "
                          f"flipped {row['flipped']}", file=sys.stderr, flush=True)
                if not a.keep:
                    for d in os.listdir(work):
                        shutil.rmtree(os.path.join(work, d))
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)

    publish(a, rows, methods, a.sizes, machine())


def publish(a, rows, methods, sizes, machine_info):
    """Prints the tables and writes results.json/.md, the document section and the plot as asked."""
    summary = summarise(rows, methods, sizes)
    text = markdown(summary) + "\n" + per_seed(rows, methods, max(sizes))
    print(text)
    os.makedirs(a.results, exist_ok=True)
    with open(os.path.join(a.results, "results.json"), "w") as fh:
        json.dump(dict(machine=machine_info, rows=rows, summary=summary), fh, indent=1)
    with open(os.path.join(a.results, "results.md"), "w") as fh:
        fh.write(text)
    if a.doc:
        write_section(a.doc, text)
    if a.plot:
        bench = None
        if a.bench:
            with open(a.bench) as fh:
                bench = json.load(fh)
        plot(summary, a.plot, bench)


def summarise(rows, methods, sizes):
    """One entry per method x size: median times, mean accuracy over the seeds, and the ratio to paper mode."""
    out = []
    for size in sizes:
        base = [r["seconds"] for r in rows if r["size"] == size and r["method"] == "facefit paper"]
        for m in methods:
            sel = [r for r in rows if r["size"] == size and r["method"] == m]
            if not sel:
                continue
            t = statistics.median(r["seconds"] for r in sel)
            out.append(dict(
                method=m, size=size, triangles=round(statistics.mean(r["triangles"] for r in sel)), seeds=len(sel),
                seconds=t, wall_seconds=statistics.median(r["wall_seconds"] for r in sel),
                surface_rms_iod=statistics.mean(r["surface_rms_iod"] for r in sel),
                correspondence_rms_iod=statistics.mean(r["correspondence_rms_iod"] for r in sel),
                flipped=statistics.mean(r["flipped"] for r in sel),
                ratio_to_paper=t / statistics.median(base) if base else None))
    return out


def markdown(summary):
    lines = ["| method | triangles | time (median) | process wall (median) | × facefit paper | surface_rms_iod | "
             "correspondence_rms_iod | flipped |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for s in summary:
        ratio = f"{s['ratio_to_paper']:.1f}" if s["ratio_to_paper"] is not None else "–"
        lines.append(f"| {s['method']} | {s['triangles']:,} | {fmt_time(s['seconds'])} | {fmt_time(s['wall_seconds'])} "
                     f"| {ratio} | {s['surface_rms_iod']:.4f} | {s['correspondence_rms_iod']:.4f} | "
                     f"{s['flipped']:.1f} |")
    seeds = "/".join(str(n) for n in sorted({s["seeds"] for s in summary}))
    return "\n".join(lines) + f"\n\nMedians of the times and means of the figures over the {seeds} seed(s) of each size.\n"


def per_seed(rows, methods, size):
    """surface_rms_iod / correspondence_rms_iod of every method on every seed at SIZE: the spread the means hide."""
    sel = [r for r in rows if r["size"] == size]
    seeds = sorted({r["seed"] for r in sel})
    lines = [f"Per seed at {size:,} requested triangles (surface_rms_iod / correspondence_rms_iod):", "",
             "| method | " + " | ".join(f"seed {s}" for s in seeds) + " |",
             "| --- |" + " ---: |" * len(seeds)]
    for m in methods:
        cells = []
        for s in seeds:
            r = next((r for r in sel if r["method"] == m and r["seed"] == s), None)
            cells.append(f"{r['surface_rms_iod']:.4f} / {r['correspondence_rms_iod']:.3f}" if r else "–")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def fmt_time(seconds):
    return f"{seconds * 1000:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def machine():
    info = dict(cpus=os.cpu_count())
    try:
        with open("/proc/cpuinfo") as fh:
            info["cpu"] = next(l.split(":", 1)[1].strip() for l in fh if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import trimesh
    import scipy
    info.update(trimesh=trimesh.__version__, scipy=scipy.__version__, numpy=np.__version__,
                python=sys.version.split()[0])
    return info


def write_section(path, text):
    """Replaces what lies between <!-- compare --> and <!-- /compare --> in PATH by TEXT."""
    doc = open(path).read()
    head, rest = doc.split("<!-- compare -->", 1)
    tail = rest.split("<!-- /compare -->", 1)[1]
    with open(path, "w") as fh:
        fh.write(head + "<!-- compare -->\n" + text + "<!-- /compare -->" + tail)


def plot(summary, path, bench=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4.5), dpi=120)
    colours = {}
    for i, m in enumerate(dict.fromkeys(s["method"] for s in summary)):
        pts = sorted((s["triangles"], s["seconds"]) for s in summary if s["method"] == m)
        colours[m] = f"C{i}"
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=m, color=colours[m])
    if bench:
        # facefit bench: the same pipeline in one process (seed 1, medians of its repeats), up to 1.9M triangles.
        tri = [b["triangles"] for b in bench]
        for key, m in (("paper_total", "facefit paper"), ("refined_total", "facefit refined")):
            ax.plot(tri, [b[key] / 1000 for b in bench], linestyle="--", marker=".", label=f"{m} (facefit bench, seed 1)",
                    color=colours.get(m))
        # A line of slope 1 through the first paper-mode point: linear growth in the scan's size.
        t0, y0 = tri[0], bench[0]["paper_total"] / 1000
        ax.plot([t0, tri[-1]], [y0, y0 * tri[-1] / t0], color="grey", linestyle=":", label="∝ triangles")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("scan triangles")
    ax.set_ylabel("time (s, median over seeds)")
    ax.set_title("Fitting the generic face to a synthetic scan, one core")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path)


if __name__ == "__main__":
    sys.exit(main())

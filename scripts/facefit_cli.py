"""Running the facefit CLI from Python: the synth -> adapt -> eval steps shared by scripts/accuracy.py and
benches/compare/compare.py (DESIGN §5 contract and report keys).

The binary is $FACEFIT, or target/release/facefit of this checkout.
"""
import json
import os
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FACEFIT = os.environ.get("FACEFIT", os.path.join(ROOT, "target", "release", "facefit"))


def run(*args):
    """Runs `facefit --quiet ARGS...` and returns its stdout; raises with facefit's stderr on failure."""
    out = subprocess.run([FACEFIT, "--quiet", *map(str, args)], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"facefit {' '.join(map(str, args))} failed: {out.stderr.strip()}")
    return out.stdout


def synth(out, seed, triangles, noise=0.05, holes=True, pose="random", family="realistic"):
    """`facefit synth` into folder OUT (the benchmark scan by default) with a person of FAMILY
    (realistic|uniform); returns OUT."""
    args = ["synth", "--out", out, "--seed", seed, "--triangles", triangles, "--noise", noise, "--pose", pose,
            "--family", family]
    if holes:
        args.append("--holes")
    run(*args)
    return out


def adapt(scan_dir, method, out):
    """`facefit adapt` of SCAN_DIR's scan.obj with its landmarks.json (the exact target pixels) in METHOD
    (paper|refined) into OUT. Returns (report.json as a dict, wall seconds of the whole process: start, loading
    the generic and the scan, the pipeline, writing the folder)."""
    start = time.perf_counter()
    run("adapt", "--scan", os.path.join(scan_dir, "scan.obj"), "--landmarks",
        os.path.join(scan_dir, "landmarks.json"), "--method", method, "--out", out)
    wall = time.perf_counter() - start
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f), wall


def evaluate(adapted, scan_dir):
    """`facefit eval` of the model folder ADAPTED against SCAN_DIR's truth.json, as a dict."""
    return json.loads(run("eval", "--adapted", adapted, "--truth", os.path.join(scan_dir, "truth.json")))


def transfer(adapted):
    """`expression_transfer` of `facefit eval` for the model folder ADAPTED, as {expression: relative L2}."""
    return json.loads(run("eval", "--adapted", adapted))["expression_transfer"]

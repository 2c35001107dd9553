#!/usr/bin/env python3
"""Compares bench binaries run in turn on this noisy machine.

    python3 scripts/bench_compare.py ROUNDS BINARY [BINARY ...]

Copy each version's bench binary aside first (`cargo bench --bench geom --no-run`, then
`target/release/deps/geom-<hash>`), then run them interleaved, ROUNDS times each. Prints, for every
row a bench reports in milliseconds, the minimum and the median over the rounds per binary. The
speed of this 2-core VM drifts by up to 1.5x between runs of the same binary, so a change is judged
on the minimum of interleaved rounds (what the machine can do when nothing else runs), never on one
run against another.
"""

import re
import subprocess
import sys
from collections import defaultdict

ROW = re.compile(r"^(\S.*?)\s+([0-9.]+) ms cpu")


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    rounds = int(sys.argv[1])
    binaries = sys.argv[2:]
    times = defaultdict(list)
    rows = []
    for _ in range(rounds):
        for binary in binaries:
            out = subprocess.run([binary, "--bench"], capture_output=True, text=True, check=True)
            for line in out.stdout.splitlines():
                m = ROW.match(line)
                if m:
                    row = m.group(1).strip()
                    times[(binary, row)].append(float(m.group(2)))
                    if row not in rows:
                        rows.append(row)
    names = [b.rsplit("/", 1)[-1] for b in binaries]
    width = max(len(r) for r in rows)
    print(" " * width + "".join(f"{n[-20:]:>24}" for n in names))
    print(" " * width + "".join(f"{'min (median) ms':>24}" for _ in names))
    for row in rows:
        cells = []
        for binary in binaries:
            t = sorted(times[(binary, row)])
            cells.append(f"{t[0]:>12.2f} ({t[len(t) // 2]:>7.2f})" if t else f"{'-':>24}")
        print(f"{row:<{width}}" + "".join(f"{c:>24}" for c in cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())

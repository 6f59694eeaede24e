"""Peak resident memory against input size: knot1 (6,400 faces) refined by
2, 3 and 4 Loop levels (about 100k, 400k and 1.6M faces), each parameterized to
0.2% of its faces and then remeshed at 3 levels, each in a fresh process so
that the peaks do not mix. Writes the table to docs/BENCHMARKS.md with
--update-docs.

    PYTHONPATH=build .venv/bin/python scripts/bench_memory.py [--update-docs]
"""
import argparse
import datetime
import json
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from bench_compare import machine, update_docs  # noqa: E402

CHILD = r"""
import json, os, resource, sys, time
import numpy as np
import ecmaps
from ecmaps import _core, meshio
V, F = meshio.read_mesh(sys.argv[1])
V, F = _core.loop_subdivide(V, F.astype(np.int32), int(sys.argv[2]))
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t = time.perf_counter()
p = ecmaps.parameterize(V, F, ratio=0.002)
seconds = time.perf_counter() - t
after_map = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
r = ecmaps.remesh(p, levels=3)
after_remesh = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"faces": len(F), "input_mb": (V.nbytes + F.nbytes) / 2**20, "before_mb": before / 1024,
                  "map_mb": after_map / 1024, "remesh_mb": after_remesh / 1024, "seconds": seconds,
                  "base_faces": len(p.base_faces)}))
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args()
    mesh = os.path.join(ROOT, "data", "knot1.off")
    rows = []
    for levels in (2, 3, 4):
        out = subprocess.run([sys.executable, "-c", CHILD, mesh, str(levels)], capture_output=True, text=True,
                             env=dict(os.environ), check=True)
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    lines = ["| faces | input arrays (MB) | peak after loading (MB) | peak after parameterize (MB) | "
             "peak after remesh (MB) | parameterize (s) | MB per 1000 faces (parameterize - loading) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %d | %.0f | %.0f | %.0f | %.0f | %.1f | %.2f |" % (
            r["faces"], r["input_mb"], r["before_mb"], r["map_mb"], r["remesh_mb"], r["seconds"],
            1000 * (r["map_mb"] - r["before_mb"]) / r["faces"]))
    # Issue 16's measure of growth: the log-log slope of parameterize time
    # against faces, per 4x step and fitted over all sizes (1: linear).
    logf = np.log([r["faces"] for r in rows])
    logt = np.log([r["seconds"] for r in rows])
    steps = ", ".join("x%.1f" % (rows[i + 1]["seconds"] / rows[i]["seconds"]) for i in range(len(rows) - 1))
    slope = np.polyfit(logf, logt, 1)[0]
    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_memory.py "
              "--update-docs`\n\nknot1 refined by 2, 3 and 4 Loop levels, parameterized to 0.2%% of its faces, "
              "then remeshed at 3 levels, each size in a fresh process (peak resident set, `ru_maxrss`):\n\n%s\n\n"
              "Parameterize time per 4x faces: %s; log-log slope fitted over the three sizes: %.2f.\n"
              % (machine(), datetime.date.today().isoformat(), "\n".join(lines), steps, slope))
    print(report)
    if args.update_docs:
        update_docs("bench_memory", report)


if __name__ == "__main__":
    main()

"""What mending a remesh's folds costs (untangle.h), against the same remesh
unmended in the same run, on the shared meshes at 300 base faces and 3
levels: plain, Loop limit and Loop refine at 1 and 2 levels (cow also at 3),
with the folds found before and left after by the core's own judge (a face
whose normal opposes the closest original triangle's).

    PYTHONPATH=build .venv/bin/python scripts/bench_untangle.py [--meshes cow,elephant] [--update-docs]
"""
import argparse
import datetime
import os
import sys
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.dirname(__file__))

import ecmaps  # noqa: E402
from ecmaps import meshio  # noqa: E402
from bench_compare import machine, update_docs  # noqa: E402

BASE_FACES, LEVELS = 300, 3
# (label, remesh keywords); cow alone also at 3 refine levels (1.2M faces, minutes).
ROWS = [("plain", dict(smooth="none")), ("Loop limit", dict(smooth="limit")),
        ("refine 1", dict(smooth="refine", smooth_levels=1)), ("refine 2", dict(smooth="refine", smooth_levels=2))]
EXTRA = {"cow": [("refine 3", dict(smooth="refine", smooth_levels=3))]}


def timed(p, **kw):
    t = time.perf_counter()
    r = ecmaps.remesh(p, levels=LEVELS, **kw)
    return r, time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", default="cow,elephant,fandisk")
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args()
    lines = ["| mesh | remesh | faces | unmended (s) | mended (s) | x unmended | folds before | folds after |",
             "|---|---|---|---|---|---|---|---|"]
    for name in args.meshes.split(","):
        V, F = meshio.read_mesh(os.path.join(ROOT, "data", name + ".off"))
        p = ecmaps.parameterize(V, F.astype(np.int32), target_faces=BASE_FACES,
                                feature_angle=40.0 if name == "fandisk" else None)
        timed(p, untangle=False)  # the inverse map and the search tree are built once, outside the timings
        timed(p)
        for label, kw in ROWS + EXTRA.get(name, []):
            _, plain = timed(p, untangle=False, **kw)
            r, mended = timed(p, **kw)
            line = "| %s | %s | %d | %.2f | %.2f | %.0f | %d | %d |" % (
                name, label, len(r.faces), plain, mended, mended / plain, r.folds["folded_before"],
                r.folds["folded_after"])
            print(line, flush=True)
            lines.append(line)
    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_untangle.py "
              "--update-docs` (%d base faces, %d levels; fandisk with 40 degree features; one run each, after a "
              "first remesh that builds the inverse map and the search tree)\n\n%s"
              % (machine(), datetime.date.today().isoformat(), BASE_FACES, LEVELS, "\n".join(lines)))
    print(report)
    if args.update_docs:
        update_docs("bench_untangle", report)


if __name__ == "__main__":
    main()

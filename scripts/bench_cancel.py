"""Cancellation latency: how long parameterize() takes to stop after the
progress callback starts answering False, cancelled at moments spread over
every stage of a run on fandisk refined by Loop subdivision (828,544 faces by
default); then the same for a level-5 remesh of its base (the inverse map
built first). Also the longest gap between two progress calls, which bounds
how late a cancel can be seen. Writes the figures to docs/BENCHMARKS.md with
--update-docs.

    PYTHONPATH=build .venv/bin/python scripts/bench_cancel.py [--levels 3] [--update-docs]
"""
import argparse
import datetime
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

import ecmaps  # noqa: E402
from ecmaps import _core, meshio  # noqa: E402
from bench_compare import machine, update_docs  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=3, help="Loop levels applied to data/fandisk.off")
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args()
    V, F = meshio.read_mesh(os.path.join(ROOT, "data", "fandisk.off"))
    V, F = _core.loop_subdivide(V, F.astype(np.int32), args.levels)

    p = None

    def run(progress):
        nonlocal p
        p = ecmaps.parameterize(V, F, target_faces=1000, progress=progress)

    total, gaps, lat, unwind, by_stage = latencies(run, 25)
    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_cancel.py "
              "--update-docs`\n\nCancelling `parameterize` (%d faces to 1000, %.1f s uncancelled) at 25 moments "
              "spread over the run: the callback answers False from then on.\n\n"
              % (machine(), datetime.date.today().isoformat(), len(F), total)) + lines(lat, unwind, by_stage, gaps)
    p._inverse_map()
    total, gaps, lat, unwind, by_stage = latencies(lambda progress: ecmaps.remesh(p, levels=5, progress=progress), 10)
    report += ("\nCancelling `remesh(p, levels=5)` of that base (%d faces, %.1f s uncancelled, the inverse map "
               "built before) at 10 moments spread over the run:\n\n" % (len(p.base_faces) * 4 ** 5, total)
               + lines(lat, unwind, by_stage, gaps))
    print(report)
    if args.update_docs:
        update_docs("bench_cancel", report)


def latencies(run, moments):
    """run(progress) uncancelled, then cancelled at `moments` moments spread
    over its time: (its time, the gaps between progress calls, each cancel's
    latency and unwinding, the largest latency per stage)."""
    calls = []
    t0 = time.perf_counter()
    run(lambda s, f: calls.append((time.perf_counter(), s)) or True)
    total = time.perf_counter() - t0
    marks = [(t0, "start")] + calls + [(time.perf_counter(), "return")]
    gaps = sorted(((b[0] - a[0], a[1], b[1]) for a, b in zip(marks[:-1], marks[1:])), reverse=True)
    rows = []
    for when in np.linspace(0.02, 0.98, moments) * total:
        state = {}

        def progress(stage, fraction):
            now = time.perf_counter()
            if now - state["start"] >= when:
                state.setdefault("asked", now)
                state.setdefault("stage", stage)
                return False
            return True

        state["start"] = time.perf_counter()
        try:
            run(progress)
            rows.append((when, "finished first", float("nan"), float("nan")))
            continue
        except ecmaps.CancelledError:
            stopped = time.perf_counter()
        # From the moment the cancel was due to the moment the call returned, and
        # from the first False answer to the return (the unwinding alone).
        rows.append((when, state["stage"], stopped - (state["start"] + when), stopped - state["asked"]))
    lat = np.array([r[2] for r in rows if r[2] == r[2]])
    unwind = np.array([r[3] for r in rows if r[3] == r[3]])
    by_stage = {}
    for r in rows:
        if r[2] == r[2]:
            by_stage[r[1]] = max(by_stage.get(r[1], 0.0), r[2])
    return total, gaps, lat, unwind, by_stage


def lines(lat, unwind, by_stage, gaps):
    return ("- from the moment the cancel is due to the return of `CancelledError`: median %.0f ms, max %.0f ms "
            "(goal: 100 ms)\n- per stage, max: %s\n- unwinding after the first False: max %.1f ms\n"
            "- longest gaps between progress calls (and the return) in an uncancelled run: %s\n"
            % (1e3 * np.median(lat), 1e3 * lat.max(), ", ".join("%s %.0f ms" % (k, 1e3 * v) for k, v in sorted(by_stage.items())),
               1e3 * unwind.max(), ", ".join("%.0f ms (%s to %s)" % (1e3 * g, a, b) for g, a, b in gaps[:3])))


if __name__ == "__main__":
    main()

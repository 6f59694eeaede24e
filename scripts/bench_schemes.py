"""The paper's claims, measured (§1, §4.1): edge collapse (the paper) against
vertex removal (the MAPS/GSP baseline, scheme="vertex_removal", the same
framework), on the six shared meshes and a 1M-face mesh (mesh_with_border
refined by 5 Loop levels), at 1% and 0.2% of the faces, in one process.

Writes to docs/BENCHMARKS.md (--update-docs): a table with total and
per-level time, edges or triangulations rated, every distortion and quality
metric, and the remesh Hausdorff at 3 levels; and two plots:
docs/schemes_time.png (time against faces, log-log, fitted slopes over the
refinement series of mesh_with_border) and docs/schemes_angles.png (the base
triangles' smallest angles).

    PYTHONPATH=build .venv/bin/python scripts/bench_schemes.py [--update-docs] [--quick]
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
from bench_remesh import hausdorff  # noqa: E402

SCHEMES = ("edge_collapse", "vertex_removal")
SHARED = (("fandisk", 40.0), ("elephant", None), ("knot1", None), ("cow", None), ("mesh_with_border", None),
          ("blobby_3cc", None))
SEED = 2026


def smallest_angles(V, F):
    P = V[F]
    out = np.full(len(F), 180.0)
    for k in range(3):
        u, w = P[:, (k + 1) % 3] - P[:, k], P[:, (k + 2) % 3] - P[:, k]
        a = np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w)))
        out = np.minimum(out, a)
    return out


# A run this short is repeated and its least time taken: one timing of a
# 10-100 ms run measures page faults and this machine's moods more than the
# scheme (the same for both schemes).
SHORT_RUN = 1.0
REPEATS = 5


def run(V, F, scheme, ratio, angle, rng, hausdorff_points):
    times = []
    while not times or (len(times) < REPEATS and max(times) < SHORT_RUN):
        t = time.perf_counter()
        p = ecmaps.parameterize(V, F, ratio=ratio, feature_angle=angle, scheme=scheme, relax=0)  # the schemes alone
        times.append(time.perf_counter() - t)
    seconds = min(times)
    s = p.stats
    rated = sum(l["triangulations_rated"] if scheme == "vertex_removal" else l["candidates"] for l in s["levels"])
    r = ecmaps.remesh(p, levels=3)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    h = hausdorff(V, F, r.vertices, r.faces, rng, hausdorff_points) / diag
    return dict(seconds=seconds, levels=s["num_levels"], per_level=seconds / max(s["num_levels"], 1), rated=rated,
                greedy=sum(l["greedy_holes"] for l in s["levels"]), base=len(p.base_faces),
                target=int(round(ratio * len(F))), d=s["distortion"], q=s["base_quality"], hausdorff=100 * h,
                angles=smallest_angles(p.base_vertices, p.base_faces))


def plot_time(series, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=100)
    slopes = {}
    for scheme, pts in series.items():
        n, t = np.array([x for x, _ in pts], float), np.array([y for _, y in pts], float)
        slope, icpt = np.polyfit(np.log(n), np.log(t), 1)
        slopes[scheme] = slope
        ax.loglog(n, t, "o-", label="%s (slope %.2f)" % (scheme, slope))
    ax.set_xlabel("input faces")
    ax.set_ylabel("seconds to 1% of the faces")
    ax.set_title("mesh_with_border refined by Loop, 1..5 levels", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return slopes


def plot_angles(angles, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4), dpi=100)
    bins = np.linspace(0, 60, 31)
    for scheme, a in angles.items():
        ax.hist(a, bins=bins, histtype="step", lw=1.5, density=True, label="%s (mean %.1f)" % (scheme, a.mean()))
    ax.set_xlabel("smallest angle of a base triangle (deg)")
    ax.set_ylabel("density")
    ax.set_title("six shared meshes at 1%, all base triangles", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    ap.add_argument("--quick", action="store_true", help="no 1M-face mesh; a smaller refinement series")
    args = ap.parse_args()
    rng = np.random.default_rng(SEED)
    meshes = [(name, angle) + meshio.read_mesh(os.path.join(ROOT, "data", name + ".off"))
              for name, angle in SHARED]
    V, F = meshio.read_mesh(os.path.join(ROOT, "data", "mesh_with_border.off"))
    series_levels = (1, 2, 3) if args.quick else (1, 2, 3, 4, 5)
    refined = {k: _core.loop_subdivide(V, F.astype(np.int32), k) for k in series_levels}
    if not args.quick:
        RV, RF = refined[5]
        meshes.append(("mesh_with_border x5 Loop", None, RV, RF))

    rows, angles = [], {s: [] for s in SCHEMES}
    for name, angle, V, F in meshes:
        for ratio in (0.01, 0.002):
            for scheme in SCHEMES:
                r = run(V, F, scheme, ratio, angle, rng, 50000 if len(F) > 100000 else 200000)
                rows.append((name, len(F), ratio, scheme, r))
                if ratio == 0.01 and len(F) < 100000:
                    angles[scheme].append(r["angles"])
                print(name, ratio, scheme, "%.2f s" % r["seconds"], r["base"], flush=True)
    series = {s: [] for s in SCHEMES}
    for k, (RV, RF) in refined.items():
        for scheme in SCHEMES:
            t = time.perf_counter()
            ecmaps.parameterize(RV, RF, ratio=0.01, scheme=scheme, relax=0)
            series[scheme].append((len(RF), time.perf_counter() - t))
    slopes = plot_time(series, os.path.join(ROOT, "docs", "schemes_time.png"))
    angles = {s: np.concatenate(a) for s, a in angles.items()}
    plot_angles(angles, os.path.join(ROOT, "docs", "schemes_angles.png"))

    head = ("| mesh | faces | target | scheme | base faces | time (s), least of up to 5 under 1 s | levels | s / level | rated | "
            "conformal mean / max | area mean / max | L2 stretch | min angle mean / 1st pct | radius ratio | "
            "Hausdorff 3 levels (% diag) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for name, nf, ratio, scheme, r in rows:
        d, q = r["d"], r["q"]
        lines.append("| %s | %d | %d (%.1f%%) | %s | %d | %.3f | %d | %.4f | %d%s | %.2f / %.0f | %.2f / %.0f | %.2f | "
                     "%.1f / %.1f | %.3f | %.3f |" % (
                         name, nf, r["target"], 100 * ratio, scheme.replace("_", " "), r["base"], r["seconds"],
                         r["levels"], r["per_level"], r["rated"], " (%d greedy)" % r["greedy"] if r["greedy"] else "",
                         d["conformal_mean"], d["conformal_max"], d["area_mean"], d["area_max"], d["l2_stretch"],
                         q["min_angle_mean"], q["min_angle_p01"], q["radius_ratio_mean"], r["hausdorff"]))
    by = {(n, ra, s): r for n, _, ra, s, r in rows}
    names = list(dict.fromkeys(n for n, *_ in rows))
    ratio_time = [by[n, ra, "vertex_removal"]["seconds"] / by[n, ra, "edge_collapse"]["seconds"]
                  for n in names for ra in (0.01, 0.002)]
    reached = {s: sum(by[n, ra, s]["base"] <= by[n, ra, s]["target"] for n in names for ra in (0.01, 0.002))
               for s in SCHEMES}
    stretch_better = sum(by[n, ra, "edge_collapse"]["d"]["l2_stretch"] <= by[n, ra, "vertex_removal"]["d"]["l2_stretch"]
                         for n in names for ra in (0.01, 0.002))
    report = ("Machine: %s. Date: %s. Seed %d.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_schemes.py "
              "--update-docs`\n\n%s\n\nTime, vertex removal / edge collapse, per run: median %.2f x (%.2f to %.2f). "
              "Targets reached: edge collapse %d of %d runs, vertex removal %d of %d. Edge collapse has the lower "
              "L2 stretch in %d of %d runs. Fitted time slopes on the refinement series (log-log): edge collapse "
              "%.2f, vertex removal %.2f.\n\n![time against faces](schemes_time.png) "
              "![smallest angles](schemes_angles.png)\n" % (
                  machine(), datetime.date.today().isoformat(), SEED, "\n".join(lines), float(np.median(ratio_time)),
                  min(ratio_time), max(ratio_time), reached["edge_collapse"], len(ratio_time),
                  reached["vertex_removal"], len(ratio_time), stretch_better, len(ratio_time),
                  slopes["edge_collapse"], slopes["vertex_removal"]))
    print(report)
    if args.update_docs:
        update_docs("bench_schemes", report)


if __name__ == "__main__":
    main()

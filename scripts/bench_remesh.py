"""Remesh quality and speed against what a Blender user does today: subdivide
the base (Simple, k levels) and Shrinkwrap it onto the original (nearest
surface point), in the same run.

    PYTHONPATH=build .venv/bin/python scripts/bench_remesh.py [--update-docs]

Quality, on the shared meshes at 3 levels (fandisk with --feature-angle 40):
sampled symmetric Hausdorff distance (% of the bounding-box diagonal), mean
smallest angle, share of triangles under 10 degrees, and folds (adjacent
faces whose normals differ by more than 150 degrees). Speed: a level-5
remesh of a 1000-face base of fandisk refined by 3 Loop levels.
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.spatial import cKDTree

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.dirname(__file__))

import ecmaps  # noqa: E402
from ecmaps import _core, meshio  # noqa: E402
from bench_compare import BLENDER_MAKE_MESH, machine, update_docs  # noqa: E402

MESHES = os.path.abspath(os.path.join(ROOT, "..", "shared", "meshes"))
SHRINKWRAP = BLENDER_MAKE_MESH + r'''
BV, BF, V, F = (np.load(a) for a in sys.argv[-6:-2])
levels, out = int(sys.argv[-2]), sys.argv[-1]
target, ob = make("original", V, F), make("base", BV, BF)
bpy.context.view_layer.objects.active = ob
t = time.perf_counter()
sub = ob.modifiers.new("sub", "SUBSURF"); sub.subdivision_type = "SIMPLE"; sub.levels = levels
sw = ob.modifiers.new("sw", "SHRINKWRAP"); sw.target = target; sw.wrap_method = "NEAREST_SURFACEPOINT"
dg = bpy.context.evaluated_depsgraph_get()
me = ob.evaluated_get(dg).to_mesh()
me.calc_loop_triangles()
seconds = time.perf_counter() - t
RV = np.empty(3 * len(me.vertices)); me.vertices.foreach_get("co", RV)
RF = np.empty(3 * len(me.loop_triangles), np.int32); me.loop_triangles.foreach_get("vertices", RF)
np.save(out + "_V.npy", RV.reshape(-1, 3)); np.save(out + "_F.npy", RF.reshape(-1, 3))
print("BENCH " + json.dumps({"seconds": seconds}))
'''


def sample(V, F, count, rng):
    A = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    f = rng.choice(len(F), size=count, p=A / A.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    return V[F[f, 0]] * (1 - u - v)[:, None] + V[F[f, 1]] * u[:, None] + V[F[f, 2]] * v[:, None]


def hausdorff(V1, F1, V2, F2, rng, count=200000):
    a, b = sample(V1, F1, count, rng), sample(V2, F2, count, rng)
    return max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max())


def angles(V, F):
    out = []
    for k in range(3):
        u = V[F[:, (k + 1) % 3]] - V[F[:, k]]
        w = V[F[:, (k + 2) % 3]] - V[F[:, k]]
        out.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))))
    return np.min(out, axis=0)


def folds(V, F):
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None] + 1e-300
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    owner = np.tile(np.arange(len(F)), 3)
    order = np.lexsort((e[:, 1], e[:, 0]))
    e, owner = e[order], owner[order]
    same = (e[1:] == e[:-1]).all(axis=1)
    a, b = owner[:-1][same], owner[1:][same]
    return int((np.einsum("ij,ij->i", n[a], n[b]) < np.cos(np.radians(150))).sum())


def metrics(V, F, RV, RF, rng):
    diag = np.linalg.norm(V.max(0) - V.min(0))
    a = angles(RV, RF)
    return {"hausdorff_pct": 100 * hausdorff(V, F, RV, RF, rng) / diag, "min_angle_mean": float(a.mean()),
            "under_10_pct": float(100 * (a < 10).mean()), "folds": folds(RV, RF), "faces": len(RF)}


def shrinkwrap(BV, BF, V, F, levels, blender, tmp):
    paths = []
    for name, arr in (("BV", BV), ("BF", BF), ("V", V), ("F", F)):
        paths.append(os.path.join(tmp, name + ".npy"))
        np.save(paths[-1], arr)
    script = os.path.join(tmp, "shrinkwrap.py")
    open(script, "w").write(SHRINKWRAP)
    out = os.path.join(tmp, "sw")
    r = subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script, "--",
                        *paths, str(levels), out], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stdout[-2000:] + r.stderr[-2000:])
    seconds = json.loads([l for l in r.stdout.splitlines() if l.startswith("BENCH ")][0][6:])["seconds"]
    return np.load(out + "_V.npy"), np.load(out + "_F.npy"), seconds


def plot(rows, path):
    """Hausdorff, mean smallest angle and folds per mesh, the three methods side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    meshes = list(dict.fromkeys(name for name, _, _ in rows))
    methods = list(dict.fromkeys(method for _, method, _ in rows))
    table = {(n, m): v for n, m, v in rows}
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), dpi=100)
    for ax, (key, label) in zip(axes, (("hausdorff_pct", "Hausdorff (% of diagonal)"),
                                       ("min_angle_mean", "mean smallest angle (deg)"), ("folds", "folds"))):
        for k, method in enumerate(methods):
            ax.bar(np.arange(len(meshes)) + 0.27 * (k - 1), [table[n, method][key] for n in meshes], 0.27,
                   label=method)
        ax.set_xticks(np.arange(len(meshes)), meshes, rotation=30, ha="right", fontsize=8)
        ax.set_title(label, fontsize=10)
    axes[1].axhline(35, color="k", lw=0.8, ls="--")  # the goal
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    ap.add_argument("--blender", default="blender")
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    tmp = tempfile.mkdtemp(prefix="ecmaps-remesh-")
    rows = []
    for name, ratio, angle in (("fandisk", 0.02, 40.0), ("elephant", 0.05, None), ("knot1", 0.02, None),
                               ("cow", 0.05, None), ("mesh_with_border", 0.05, None), ("blobby_3cc", 0.05, None)):
        V, F = meshio.read_mesh(os.path.join(MESHES, name + ".off"))
        F = F.astype(np.int32)
        p = ecmaps.parameterize(V, F, ratio=ratio, feature_angle=angle)
        for smooth in ("none", "limit"):
            r = ecmaps.remesh(p, levels=3, smooth=smooth)
            rows.append((name, "EC-MAPS " + smooth, metrics(V, F, r.vertices, r.faces, rng)))
        RV, RF, _ = shrinkwrap(p.base_vertices, p.base_faces, V, F, 3, args.blender, tmp)
        rows.append((name, "subdivide+Shrinkwrap", metrics(V, F, RV, RF, rng)))
        print(rows[-3:], flush=True)
    plot(rows, os.path.join(ROOT, "docs", "remesh_quality.png"))
    lines = ["| mesh | method | faces | Hausdorff (% diag) | mean min angle | < 10 deg (%) | folds |",
             "|---|---|---|---|---|---|---|"]
    for name, method, m in rows:
        lines.append("| %s | %s | %d | %.3f | %.1f | %.1f | %d |" % (name, method, m["faces"], m["hausdorff_pct"],
                                                                     m["min_angle_mean"], m["under_10_pct"],
                                                                     m["folds"]))
    # Speed: level 5 of a 1000-face base of the refined fandisk.
    V, F = meshio.read_mesh(os.path.join(ROOT, "data", "fandisk.off"))
    RV0, RF0 = _core.loop_subdivide(V, F.astype(np.int32), 3)
    p = ecmaps.parameterize(RV0, RF0, target_faces=1000)
    t = time.perf_counter()
    p._inverse_map()
    build = time.perf_counter() - t
    t = time.perf_counter()
    r = ecmaps.remesh(p, levels=5)
    ours = time.perf_counter() - t
    _, SF, theirs = shrinkwrap(p.base_vertices, p.base_faces, RV0, RF0, 5, args.blender, tmp)
    speed = ("Speed: level-5 remesh of a %d-face base of fandisk refined by 3 Loop levels (%d faces): EC-MAPS %.2f s "
             "for %d faces (plus %.2f s to build the inverse map once), Blender subdivide+Shrinkwrap %.2f s for %d "
             "faces: %.2f x (with the build: %.2f x)." % (len(p.base_faces), len(RF0), ours, len(r.faces), build,
                                                         theirs, len(SF), ours / theirs, (ours + build) / theirs))
    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_remesh.py "
              "--update-docs` (Blender %s for the Shrinkwrap workflow; Hausdorff sampled with 200,000 points a side, "
              "seed 2026).\n\nQuality at 3 levels (fandisk 2%% with 40 degree features, knot1 2%%, the others 5%%):\n\n"
              "%s\n\n%s\n" % (machine(), datetime.date.today().isoformat(), "3.4.1", "\n".join(lines), speed))
    print(report)
    if args.update_docs:
        update_docs("bench_remesh", report)


if __name__ == "__main__":
    main()

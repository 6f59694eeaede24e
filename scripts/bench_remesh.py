"""Remesh quality and speed against what a Blender user does by hand today:
Decimate (collapse) the original to the base face count, subdivide 1:4 k times
(bmesh subdivide_edges, then triangulate) and Shrinkwrap the result onto the
original (nearest surface point), all in the same run.

    PYTHONPATH=build .venv/bin/python scripts/bench_remesh.py [--update-docs]

Quality, on the shared meshes at 300 base faces and 3 levels (fandisk with
--feature-angle 40), plain, with Loop limit and with one level of Loop refine
(4 times the faces): sampled two-sided Hausdorff distance (the original's
vertices among its samples) and RMS distance (% of the bounding-box
diagonal), mean smallest angle, share of triangles under 10 degrees, and
folds: faces whose normal opposes the original's face normal at
the closest point of the original to the face's centroid (Blender's BVH tree,
so the judge is not EC-MAPS' own map), and the mean angle between those two
normals (the saw-tooth of a remesh shows there). Speed: a level-5 remesh of a 1000-face
base of fandisk refined by 3 Loop levels, against subdivide+Shrinkwrap of the
same base.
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

MESHES = os.path.join(ROOT, "data")
BASE_FACES, LEVELS = 300, 3
# The remeshes measured: on the surface, at their Loop limit, and refined one Loop level more (with
# 4 times the faces: its row's faces say so).
SMOOTH = ("none", "limit", "refine")
# argv: base V, base F (empty for "Decimate the original"), original V, F, target faces, levels, output stem.
SHRINKWRAP = BLENDER_MAKE_MESH + r'''
import bmesh
BV, BF, V, F = (np.load(a) for a in sys.argv[-7:-3])
target, levels, out = int(sys.argv[-3]), int(sys.argv[-2]), sys.argv[-1]
original = make("original", V, F)
ob = make("base", V, F) if len(BF) == 0 else make("base", BV, BF)
bpy.context.view_layer.objects.active = ob
decimate = 0.0
if len(BF) == 0:
    t = time.perf_counter()
    dec = ob.modifiers.new("dec", "DECIMATE")
    dec.decimate_type = "COLLAPSE"; dec.ratio = target / len(F); dec.use_collapse_triangulate = True
    bpy.ops.object.modifier_apply(modifier=dec.name)
    decimate = time.perf_counter() - t
base_faces = len(ob.data.polygons)
t = time.perf_counter()
bm = bmesh.new(); bm.from_mesh(ob.data)
for _ in range(levels):
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=1, use_grid_fill=True)
    bmesh.ops.triangulate(bm, faces=bm.faces[:])
bm.to_mesh(ob.data); bm.free()
sw = ob.modifiers.new("sw", "SHRINKWRAP"); sw.target = original; sw.wrap_method = "NEAREST_SURFACEPOINT"
dg = bpy.context.evaluated_depsgraph_get()
me = ob.evaluated_get(dg).to_mesh()
me.calc_loop_triangles()
seconds = time.perf_counter() - t
RV = np.empty(3 * len(me.vertices)); me.vertices.foreach_get("co", RV)
RF = np.empty(3 * len(me.loop_triangles), np.int32); me.loop_triangles.foreach_get("vertices", RF)
np.save(out + "_V.npy", RV.reshape(-1, 3)); np.save(out + "_F.npy", RF.reshape(-1, 3))
print("BENCH " + json.dumps({"seconds": seconds, "decimate_seconds": decimate, "base_faces": base_faces}))
'''


def sample(V, F, count, rng):
    A = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    f = rng.choice(len(F), size=count, p=A / A.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    return V[F[f, 0]] * (1 - u - v)[:, None] + V[F[f, 1]] * u[:, None] + V[F[f, 2]] * v[:, None]


def hausdorff(V1, F1, V2, F2, rng, count=200000):
    """Sampled two-sided Hausdorff distance, nearest sample to nearest sample (used by bench_schemes)."""
    a, b = sample(V1, F1, count, rng), sample(V2, F2, count, rng)
    return max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max())


# Distances and folds are judged by Blender's BVH tree (exact closest points), not by EC-MAPS' own map.
# argv: original V, F, then per remesh its V, F, samples on the original and samples on the remesh; output json.
JUDGE = r"""
import sys, json
import numpy as np
from mathutils.bvhtree import BVHTree
args = sys.argv[sys.argv.index("--") + 1:]
tree = lambda V, F: BVHTree.FromPolygons(V.tolist(), F.tolist(), all_triangles=True)
V, F = np.load(args[0]), np.load(args[1])
original = tree(V, F)
results = []
for k in range(2, len(args) - 1, 4):
    RV, RF, on_original, on_remesh = (np.load(a) for a in args[k:k + 4])
    remesh = tree(RV, RF)
    n = np.cross(RV[RF[:, 1]] - RV[RF[:, 0]], RV[RF[:, 2]] - RV[RF[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    folds, deviation = 0, 0.0
    for c, nf in zip(RV[RF].mean(axis=1).tolist(), n.tolist()):
        hit = original.find_nearest(c)[1]
        cos = nf[0] * hit[0] + nf[1] * hit[1] + nf[2] * hit[2]
        folds += cos <= 0
        deviation += float(np.degrees(np.arccos(min(1.0, max(-1.0, cos)))))
    d = [remesh.find_nearest(q)[3] for q in on_original.tolist()] + [original.find_nearest(q)[3] for q in on_remesh.tolist()]
    d = np.array(d)
    # The original's vertices too (its tips and boundary corners, which samples miss), for the Hausdorff
    # distance only: the RMS is of the area samples.
    corners = max(remesh.find_nearest(q)[3] for q in V.tolist())
    results.append({"folds": int(folds), "normal_deviation": deviation / len(RF), "hausdorff": max(float(d.max()), corners),
                    "rms": float(np.sqrt((d * d).mean()))})
open(args[-1], "w").write(json.dumps(results))
"""


def angles(V, F):
    out = []
    for k in range(3):
        u = V[F[:, (k + 1) % 3]] - V[F[:, k]]
        w = V[F[:, (k + 2) % 3]] - V[F[:, k]]
        out.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))))
    return np.min(out, axis=0)


def blender(blender_bin, script_text, args, tmp, name):
    script = os.path.join(tmp, name + ".py")
    open(script, "w").write(script_text)
    r = subprocess.run([blender_bin, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script, "--",
                        *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(r.stdout[-2000:] + r.stderr[-2000:])
    return r.stdout


def save(tmp, name, arr):
    path = os.path.join(tmp, name + ".npy")
    np.save(path, arr)
    return path


def judge(V, F, remeshes, rng, blender_bin, tmp, count=100000):
    """Metrics of each (RV, RF) against the original (V, F): distances and folds from Blender, angles here."""
    diag = np.linalg.norm(V.max(0) - V.min(0))
    args = [save(tmp, "V", V), save(tmp, "F", F)]
    for k, (RV, RF) in enumerate(remeshes):
        args += [save(tmp, "RV%d" % k, RV), save(tmp, "RF%d" % k, RF), save(tmp, "SA%d" % k, sample(V, F, count, rng)),
                 save(tmp, "SB%d" % k, sample(RV, RF, count, rng))]
    out = os.path.join(tmp, "judge.json")
    blender(blender_bin, JUDGE, args + [out], tmp, "judge")
    rows = []
    for (RV, RF), j in zip(remeshes, json.load(open(out))):
        a = angles(RV, RF)
        rows.append({"hausdorff_pct": 100 * j["hausdorff"] / diag, "rms_pct": 100 * j["rms"] / diag,
                     "min_angle_mean": float(a.mean()), "under_10_pct": float(100 * (a < 10).mean()),
                     "folds": j["folds"], "normal_deviation": j["normal_deviation"], "faces": len(RF)})
    return rows


def shrinkwrap(BV, BF, V, F, target, levels, blender_bin, tmp):
    """Blender's hand workflow: Decimate to `target` faces (when BF is empty), subdivide, Shrinkwrap."""
    out = os.path.join(tmp, "sw")
    args = [save(tmp, "BV", BV), save(tmp, "BF", BF), save(tmp, "V", V), save(tmp, "F", F), str(target), str(levels),
            out]
    stdout = blender(blender_bin, SHRINKWRAP, args, tmp, "shrinkwrap")
    info = json.loads([l for l in stdout.splitlines() if l.startswith("BENCH ")][0][6:])
    return np.load(out + "_V.npy"), np.load(out + "_F.npy").astype(np.int32), info


def plot(rows, path):
    """Hausdorff, mean smallest angle and folds per mesh, the methods side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    meshes = list(dict.fromkeys(name for name, _, _ in rows))
    methods = list(dict.fromkeys(method for _, method, _ in rows))
    table = {(n, m): v for n, m, v in rows}
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), dpi=100)
    for ax, (key, label) in zip(axes, (("hausdorff_pct", "Hausdorff (% of diagonal)"),
                                       ("min_angle_mean", "mean smallest angle (deg)"), ("folds", "folds"))):
        width = 0.8 / len(methods)
        for k, method in enumerate(methods):
            ax.bar(np.arange(len(meshes)) + width * (k - (len(methods) - 1) / 2), [table[n, method][key] for n in meshes],
                   width, label=method)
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
    ap.add_argument("--meshes", default="fandisk,elephant,knot1,cow,mesh_with_border,blobby_3cc")
    ap.add_argument("--no-speed", action="store_true")
    args = ap.parse_args()
    rng, refine_rng = np.random.default_rng(2026), np.random.default_rng(2027)
    tmp = tempfile.mkdtemp(prefix="ecmaps-remesh-")
    rows = []
    for name in args.meshes.split(","):
        V, F = meshio.read_mesh(os.path.join(MESHES, name + ".off"))
        F = F.astype(np.int32)
        p = ecmaps.parameterize(V, F, target_faces=BASE_FACES, feature_angle=40.0 if name == "fandisk" else None)
        remeshes = [ecmaps.remesh(p, levels=LEVELS, smooth=smooth, smooth_levels=1) for smooth in SMOOTH]
        RV, RF, info = shrinkwrap(np.zeros((0, 3)), np.zeros((0, 3), np.int32), V, F, BASE_FACES, LEVELS,
                                  args.blender, tmp)
        # The refine row is sampled from its own generator, so that the other rows keep the samples,
        # and so the figures, they had before it was measured.
        measured = judge(V, F, [(r.vertices, r.faces) for r in remeshes[:2]] + [(RV, RF)], rng, args.blender, tmp)
        measured[2:2] = judge(V, F, [(remeshes[2].vertices, remeshes[2].faces)], refine_rng, args.blender, tmp)
        bases = [len(p.base_faces)] * len(SMOOTH) + [info["base_faces"]]
        methods = ["EC-MAPS " + (s if s != "refine" else "refine 1") for s in SMOOTH] + ["Decimate+subdivide+Shrinkwrap"]
        for method, m, base in zip(methods, measured, bases):
            m["base_faces"] = base
            rows.append((name, method, m))
        print(rows[-len(methods):], flush=True)
    lines = ["| mesh | method | base / remesh faces | Hausdorff (% diag) | RMS (% diag) | mean min angle | "
             "< 10 deg (%) | folds | mean normal deviation (deg) |", "|---|---|---|---|---|---|---|---|---|"]
    for name, method, m in rows:
        lines.append("| %s | %s | %d / %d | %.3f | %.3f | %.1f | %.1f | %d | %.2f |" % (
            name, method, m["base_faces"], m["faces"], m["hausdorff_pct"], m["rms_pct"], m["min_angle_mean"],
            m["under_10_pct"], m["folds"], m["normal_deviation"]))
    speed = ""
    if not args.no_speed:
        # Speed: level 5 of a 1000-face base of the refined fandisk; Blender subdivides the same base.
        V, F = meshio.read_mesh(os.path.join(ROOT, "data", "fandisk.off"))
        RV0, RF0 = _core.loop_subdivide(V, F.astype(np.int32), 3)
        p = ecmaps.parameterize(RV0, RF0, target_faces=1000)
        t = time.perf_counter()
        p._inverse_map()
        build = time.perf_counter() - t
        t = time.perf_counter()
        r = ecmaps.remesh(p, levels=5)
        ours = time.perf_counter() - t
        _, SF, info = shrinkwrap(p.base_vertices, p.base_faces, RV0, RF0, 0, 5, args.blender, tmp)
        theirs = info["seconds"]
        speed = ("Speed: level-5 remesh of a %d-face base of fandisk refined by 3 Loop levels (%d faces): EC-MAPS "
                 "%.2f s for %d faces (plus %.2f s to build the inverse map once), Blender subdivide (bmesh, 5 x "
                 "1:4) + Shrinkwrap of the same base %.2f s for %d faces: %.2f x (with the build: %.2f x)." % (
                     len(p.base_faces), len(RF0), ours, len(r.faces), build, theirs, len(SF), ours / theirs,
                     (ours + build) / theirs))
    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_remesh.py "
              "--update-docs` (Blender 3.4.1 for the hand workflow and as the judge: distances are exact closest "
              "points from its BVH tree for 100,000 samples a side (seed 2026, 2027 for the refine rows) and for the original's vertices; a fold is a face whose normal "
              "opposes the original's at the closest point to its centroid; the normal deviation is the mean angle "
              "between the two, where a saw-tooth shows).\n\nQuality at %d base faces and %d "
              "levels (fandisk with 40 degree features; refine 1: one Loop level more). Goals: 0 folds, mean smallest angle >= 35, under 1%% below "
              "10 degrees, Hausdorff no larger than the hand workflow's:\n\n%s\n\n%s\n" % (
                  machine(), datetime.date.today().isoformat(), BASE_FACES, LEVELS, "\n".join(lines), speed))
    print(report)
    if args.update_docs:
        plot(rows, os.path.join(ROOT, "docs", "remesh_quality.png"))
        update_docs("bench_remesh", report)


if __name__ == "__main__":
    main()

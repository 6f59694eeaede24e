"""Why a remesh is farther from the original than the hand workflow's (issue #15, item 4).

On each mesh of data/ at 300 base faces and 3 levels (fandisk with 40 degree features), the plain
EC-MAPS remesh at each shape weight asked for, and Blender's hand workflow (bench_remesh.py):
Hausdorff distance and folds from Blender's judge (bench_remesh.judge), the mean smallest angle, and
what the distance is made of. A straight edge of length L between two points of a surface whose
normal turns by an angle a between them lies up to about L * a / 8 off it, so each edge gets that
"chord error"; its median length and its median normal turn say whether a remesh is far off because
its edges are long or because they run across the bending. The normal of the original at a point
is its vertex normals (area weighted) interpolated in the triangle closest to the point.

    PYTHONPATH=build .venv/bin/python scripts/bench_remesh_error.py [--shape-weights 0.1,1]
        [--feature-angle mesh_with_border=15] [--update-docs]
"""
import argparse
import datetime
import os
import sys
import tempfile

import numpy as np
from scipy.spatial import cKDTree

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.dirname(__file__))

import ecmaps  # noqa: E402
from ecmaps import meshio  # noqa: E402
from bench_compare import machine, update_docs  # noqa: E402
from bench_remesh import BASE_FACES, LEVELS, MESHES, angles, judge, shrinkwrap  # noqa: E402


def closest_barycentrics(P, A, B, C):
    """Barycentrics of the closest point to each P on triangle (A, B, C), rows at a time (Ericson, 5.1.5)."""
    ab, ac = B - A, C - A
    d1, d2 = np.einsum("ij,ij->i", ab, P - A), np.einsum("ij,ij->i", ac, P - A)
    d3, d4 = np.einsum("ij,ij->i", ab, P - B), np.einsum("ij,ij->i", ac, P - B)
    d5, d6 = np.einsum("ij,ij->i", ab, P - C), np.einsum("ij,ij->i", ac, P - C)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    safe = lambda x: np.where(x == 0, 1e-300, x)  # noqa: E731
    den = safe(va + vb + vc)
    v, w = vb / den, vc / den
    # The regions outside the face, latest wins: edges, then corners (each test excludes the others).
    for m, vv, ww in (((va <= 0) & (d4 >= d3) & (d5 >= d6), None, None),
                      ((vb <= 0) & (d2 >= 0) & (d6 <= 0), 0.0, d2 / safe(d2 - d6)),
                      ((vc <= 0) & (d1 >= 0) & (d3 <= 0), d1 / safe(d1 - d3), 0.0)):
        if vv is None:  # edge BC
            t = (d4 - d3) / safe((d4 - d3) + (d5 - d6))
            v, w = np.where(m, 1 - t, v), np.where(m, t, w)
        else:
            v, w = np.where(m, vv, v), np.where(m, ww, w)
    for m, vv, ww in (((d6 >= 0) & (d5 <= d6), 0.0, 1.0), ((d3 >= 0) & (d4 <= d3), 1.0, 0.0),
                      ((d1 <= 0) & (d2 <= 0), 0.0, 0.0)):
        v, w = np.where(m, vv, v), np.where(m, ww, w)
    return np.stack([1 - v - w, v, w], axis=1)


def closest_points(P, V, F, candidates=24):
    """Closest face and its barycentrics for each P, among the faces with the nearest centroids."""
    _, near = cKDTree(V[F].mean(axis=1)).query(P, k=candidates)
    best, face, bary = np.full(len(P), np.inf), np.zeros(len(P), np.int64), np.zeros((len(P), 3))
    for j in range(candidates):
        f = near[:, j]
        w = closest_barycentrics(P, V[F[f, 0]], V[F[f, 1]], V[F[f, 2]])
        d = np.linalg.norm(P - np.einsum("ij,ijk->ik", w, V[F[f]]), axis=1)
        better = d < best
        best[better], face[better], bary[better] = d[better], f[better], w[better]
    return face, bary


def chord_errors(V, F, RV, RF):
    """Per edge of the remesh (RV, RF): length, the original's normal turn along it, L * turn / 8."""
    corner_normals = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    VN = np.zeros_like(V)
    for k in range(3):
        np.add.at(VN, F[:, k], corner_normals)
    VN /= np.maximum(np.linalg.norm(VN, axis=1), 1e-300)[:, None]
    face, bary = closest_points(RV, V, F)
    n = np.einsum("ij,ijk->ik", bary, VN[F[face]])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    E = np.unique(np.sort(np.concatenate([RF[:, [0, 1]], RF[:, [1, 2]], RF[:, [2, 0]]]), axis=1), axis=0)
    length = np.linalg.norm(RV[E[:, 0]] - RV[E[:, 1]], axis=1)
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", n[E[:, 0]], n[E[:, 1]]), -1.0, 1.0))
    return length, turn, length * turn / 8


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--meshes", default="fandisk,elephant,knot1,cow,mesh_with_border,blobby_3cc")
    ap.add_argument("--shape-weights", default="1.0", help="comma-separated (default: the default, 1.0)")
    ap.add_argument("--feature-angle", action="append", default=[], metavar="MESH=DEGREES",
                    help="also remesh MESH with features from this dihedral angle (repeatable)")
    args = ap.parse_args()
    weights = [float(w) for w in args.shape_weights.split(",")]
    extra_angles = {k: float(v) for k, v in (a.split("=") for a in args.feature_angle)}
    rng = np.random.default_rng(2026)
    tmp = tempfile.mkdtemp(prefix="ecmaps-error-")
    lines = ["| mesh | method | Hausdorff (% diag) | folds | mean min angle | edge length, median (% diag) | "
             "normal turn along an edge, median (deg) | chord error L * turn / 8: p99 / max (% diag) |",
             "|---|---|---|---|---|---|---|---|"]
    for name in args.meshes.split(","):
        V, F = meshio.read_mesh(os.path.join(MESHES, name + ".off"))
        F = F.astype(np.int32)
        diag = np.linalg.norm(V.max(0) - V.min(0))
        remeshes, methods = [], []
        angles_asked = [40.0 if name == "fandisk" else None] + ([extra_angles[name]] if name in extra_angles else [])
        for w in weights:
            for angle in angles_asked:
                p = ecmaps.parameterize(V, F, target_faces=BASE_FACES, shape_weight=w, feature_angle=angle)
                r = ecmaps.remesh(p, levels=LEVELS)
                remeshes.append((r.vertices, r.faces))
                methods.append("EC-MAPS none, shape weight %g%s" % (
                    w, "" if angle is None else ", features from %g degrees" % angle))
        RV, RF, _ = shrinkwrap(np.zeros((0, 3)), np.zeros((0, 3), np.int32), V, F, BASE_FACES, LEVELS, args.blender,
                               tmp)
        remeshes.append((RV, RF))
        methods.append("Decimate+subdivide+Shrinkwrap")
        for method, (P, Q), m in zip(methods, remeshes, judge(V, F, remeshes, rng, args.blender, tmp)):
            length, turn, chord = chord_errors(V, F, P, Q)
            lines.append("| %s | %s | %.3f | %d | %.1f | %.3f | %.1f | %.3f / %.3f |" % (
                name, method, m["hausdorff_pct"], m["folds"], angles(P, Q).mean(), 100 * np.median(length) / diag,
                np.degrees(np.median(turn)), 100 * np.percentile(chord, 99) / diag, 100 * chord.max() / diag))
        print("\n".join(lines[-len(remeshes):]), flush=True)
    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_remesh_error.py "
              "--shape-weights %s%s --update-docs` (%d base faces, %d levels, plain remeshes; Hausdorff and folds "
              "judged by Blender 3.4.1 as in the table above)\n\n%s\n" % (
                  machine(), datetime.date.today().isoformat(), args.shape_weights,
                  "".join(" --feature-angle " + a for a in args.feature_angle), BASE_FACES, LEVELS,
                  "\n".join(lines)))
    print(report)
    if args.update_docs:
        update_docs("bench_remesh_error", report)


if __name__ == "__main__":
    main()

"""Where the remesh's folds come from (issue #15, item 3): sampling, or the
inverse map. On the six meshes of data/ at 300 base faces (fandisk with 40
degree features), plain remeshes at 2 to 5 levels.

A fold here is a remesh face whose normal opposes the sum of the normals of
the original faces its three corners lie on (the inverse map's own answer for
each corner, so this judge is cheaper than bench_remesh.py's closest points
from Blender, and counts a little differently). A fold from sampling (a
lattice too coarse for where the surface bends) goes away as the lattice is
refined; a fold from the inverse map (points of one region sent to surface
points in another order) stays at the same share of the faces at every level,
so its count grows 4x per level. "one triangle" counts the folds whose three
corners lie in one original triangle. These remeshes keep their vertices at
the lattice points (untangle=False); "mended" is what remesh() does by
default (docs/DESIGN.md decision 16): the folds by the closest original
triangle's normal before and after moving their vertices. The overlay columns (docs/DESIGN.md
decision 15): original triangles not laid out as pieces, and the share of
random parameter points (100 per base face) that exactly one image holds.

    PYTHONPATH=build .venv/bin/python scripts/bench_remesh_folds.py [--update-docs]
"""
import argparse
import datetime
import os
import platform
import re
import sys

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "build"))

import ecmaps  # noqa: E402
from ecmaps import meshio  # noqa: E402

MESHES = [("fandisk", 40.0), ("elephant", None), ("knot1", None), ("cow", None), ("mesh_with_border", None),
          ("blobby_3cc", None)]
BASE_FACES = 300
LEVELS = (2, 3, 4, 5)


def face_normals(V, F):
    return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])


def folds(p, levels):
    """(folds, faces, folds whose corners lie in one original triangle) of a plain remesh, its
    vertices at their lattice points (untangle=False: what the map gives, before any mending)."""
    n = face_normals(p.vertices, p.faces)
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    r = ecmaps.remesh(p, levels=levels, smooth="none", untangle=False)
    original_face, _ = p.locate_on_surface(r.vertex_face, r.vertex_bary)
    against = (face_normals(r.vertices, r.faces) * n[original_face[r.faces]].sum(axis=1)).sum(axis=1) <= 0
    t = original_face[r.faces]
    one = (t[:, 0] == t[:, 1]) & (t[:, 1] == t[:, 2])
    return int(against.sum()), len(r.faces), int((against & one).sum())


def overlay(p):
    """(triangles not laid out, % of random parameter points held by exactly one image)."""
    inverse = p._inverse_map()
    rng = np.random.default_rng(1)
    face = np.repeat(np.arange(len(p.base_faces)), 100).astype(np.int32)
    held = inverse.holders(face, rng.dirichlet([1.0, 1.0, 1.0], size=len(face)), 1e-9)
    return inverse.overlay["not_laid_out"], 100.0 * (held == 1).mean()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args()
    head = ("| mesh | map folds | not laid out / triangles | points in one image | " +
            " | ".join("level %d: folds (one triangle) / faces; mended" % L for L in LEVELS) + " |")
    lines = [head, "|---|---|---|---|" + "---|" * len(LEVELS)]
    for name, angle in MESHES:
        V, F = meshio.read_mesh(os.path.join(ROOT, "data", name + ".off"))
        p = ecmaps.parameterize(V, F, target_faces=BASE_FACES, feature_angle=angle)
        cells = []
        for L in LEVELS:
            k, faces, one = folds(p, L)
            mended = ecmaps.remesh(p, levels=L).folds  # untangle.h, by the closest point's normal
            cells.append("%d (%d) / %d; mended %d -> %d" % (k, one, faces, mended["folded_before"],
                                                         mended["folded_after"]))
        missing, once = overlay(p)
        lines.append("| %s | %d | %d / %d | %.2f%% | %s |" % (name, p.stats["inverted_images"], missing, len(F), once,
                                                             " | ".join(cells)))
        print(lines[-1], flush=True)
    table = "\n".join(lines)
    if args.update_docs:
        cpu = platform.processor() or platform.machine()
        block = ("<!-- bench_remesh_folds:begin -->\nMachine: %s, %d cores, Linux %s. Date: %s.\nCommand: "
                 "`PYTHONPATH=build .venv/bin/python scripts/bench_remesh_folds.py --update-docs`\n\n%s\n"
                 "<!-- bench_remesh_folds:end -->" % (cpu, os.cpu_count(), platform.release(),
                                                      datetime.date.today().isoformat(), table))
        path = os.path.join(ROOT, "docs", "BENCHMARKS.md")
        text = open(path).read()
        if "<!-- bench_remesh_folds:begin -->" in text:
            text = re.sub(r"<!-- bench_remesh_folds:begin -->.*?<!-- bench_remesh_folds:end -->",
                          lambda m: block, text, flags=re.S)
        else:
            text = text.replace("## The exact fold check", block + "\n\n## The exact fold check", 1)
        open(path, "w").write(text)


if __name__ == "__main__":
    main()

"""The exact fold check (native/src/fold_check.cpp) on the six meshes of data/
at 1, 2 and 5% of their faces: folded images by the project's definition
(stats["inverted_images"]: both layouts negative around some base vertex),
and, for comparison, by looser readings computed with the independent
implementation in tests/python/invariants.py. A Markdown table on stdout.

    PYTHONPATH=build .venv/bin/python scripts/bench_folds.py
"""
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))

import ecmaps  # noqa: E402
import invariants as inv  # noqa: E402
from ecmaps import meshio  # noqa: E402

MESHES = [("fandisk", 40), ("elephant", None), ("knot1", None), ("cow", None), ("mesh_with_border", None),
          ("blobby_3cc", None)]


def main():
    print("| mesh | ratio | base faces | folded (stats) | isometric layout alone | either layout | worst reading |"
          " laid out in one face / around a vertex / across faces | check s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, angle in MESHES:
        V, F = meshio.read_mesh(os.path.join(ROOT, "data", name + ".off"))
        for ratio in (0.01, 0.02, 0.05):
            p = ecmaps.parameterize(V, F, ratio=ratio, feature_angle=angle)
            fc = p.stats["fold_check"]
            iso = inv.fold_report(p, layouts=lambda r: r[0])
            either = inv.fold_report(p, layouts=min)
            print("| %s | %g | %d | %d | %d | %d | %.3f | %d / %d / %d | %.3f |" % (
                name, ratio, len(p.base_faces), p.stats["inverted_images"], len(iso["folded"]),
                len(either["folded"]), fc["worst"], fc["in_one_face"], fc["around_vertex"], fc["across_faces"],
                p.stats["seconds"].get("fold_check", 0.0)))


if __name__ == "__main__":
    main()

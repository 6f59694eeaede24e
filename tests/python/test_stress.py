"""A generated stress set, seeded and reproducible: random tori and spheres
(handles), with random holes punched, then random non-manifold edits (fins,
glued vertices, turned and repeated faces). Every case must end in one of two
ways: a map that passes the independent invariants, or an InvalidMeshError
naming a defect; with repair=True, a defect that repair mends must be gone."""
# Unfolded inputs (all but the glued ones) start with no inverted image, so
# there the checks below demand none at all.
import numpy as np
import pytest

import ecmaps
from conftest import torus
from invariants import check_valid_map, fold_report, orientation_report, topology


def sphere(n, rng):
    """A UV sphere of n x 2n quads, slightly jittered."""
    V = [[0, 0, 1], [0, 0, -1]]
    for i in range(1, n):
        for j in range(2 * n):
            t, p = np.pi * i / n, np.pi * j / n
            V.append([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])
    V = np.array(V) * (1 + 0.05 * rng.standard_normal((len(V), 1)))
    idx = lambda i, j: 2 + (i - 1) * 2 * n + j % (2 * n)  # noqa: E731
    F = []
    for j in range(2 * n):
        F.append((0, idx(1, j), idx(1, j + 1)))
        F.append((1, idx(n - 1, j + 1), idx(n - 1, j)))
        for i in range(1, n - 1):
            F += [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)), (idx(i, j), idx(i + 1, j + 1), idx(i, j + 1))]
    return V, np.array(F, dtype=np.int32)


def base_mesh(rng):
    if rng.random() < 0.5:
        return sphere(int(rng.integers(5, 12)), rng)
    V, F = torus(around=int(rng.integers(12, 30)), tube=int(rng.integers(6, 14)), R=2.0, r=float(rng.uniform(0.3, 1.0)))
    return V * (1 + 0.03 * rng.standard_normal((len(V), 1))), F


def punch_holes(V, F, rng):
    """Removes the faces around a few random vertices (each a hole, unless two meet)."""
    for _ in range(int(rng.integers(0, 4))):
        v = int(rng.integers(len(V)))
        F = F[~(F == v).any(axis=1)]
    return F


def edit(V, F, rng):
    """One random defect."""
    kind = rng.choice(["fin", "glue", "turn", "repeat", "none"])
    F = F.copy()
    if kind == "fin":
        a, b = F[int(rng.integers(len(F)))][:2]
        V = np.vstack([V, (V[a] + V[b]) / 2 + rng.standard_normal(3)])
        F = np.vstack([F, [[a, b, len(V) - 1]]])
    elif kind == "glue":  # two far vertices made one: faces of both now meet there
        a, b = rng.choice(np.unique(F), 2, replace=False)
        F[F == b] = a
    elif kind == "turn":
        k = rng.choice(len(F), max(1, len(F) // 20), replace=False)
        F[k] = F[k][:, ::-1]
    elif kind == "repeat":
        F = np.vstack([F, F[int(rng.integers(len(F)))][::-1]])
    return V, F.astype(np.int32), kind


def check_result(p, **options):
    """The invariants. A folded input (the "glue" edit drags faces across the
    surface) has triangles that face against their own corners' normals before
    any collapse: the identity map is the reference, and collapsing may not add
    to what it counts."""
    check_valid_map(p)
    o = orientation_report(p)
    identity = ecmaps.parameterize(p.vertices, p.faces, target_faces=len(p.faces))
    start = orientation_report(identity)
    assert o["inverted"] <= start["inverted"] and o["degenerate"] <= start["degenerate"], (o, start)
    # The exact check, by the independent implementation: no image folds that
    # did not already fold in the identity map (none, for an unfolded input).
    assert set(fold_report(p)["folded"]) <= set(fold_report(identity)["folded"])
    assert topology(p.base_vertices, p.base_faces) == topology(p.vertices, p.faces)


@pytest.mark.parametrize("seed", range(24))
def test_random_meshes_end_in_a_map_or_a_named_defect(seed):
    rng = np.random.default_rng(seed)
    V, F = base_mesh(rng)
    F = punch_holes(V, F, rng)
    V, F, kind = edit(V, F, rng)
    V0, F0 = V.copy(), F.copy()
    target = int(rng.integers(8, 80))
    try:
        check_result(ecmaps.parameterize(V, F, target_faces=target))
        refused = None
    except ecmaps.InvalidMeshError as e:
        refused = str(e)
        assert "\n" not in refused and ":" in refused
    if kind in ("fin", "turn", "repeat"):
        assert refused is not None, kind  # each of these edits is a defect
    try:
        p = ecmaps.parameterize(V, F, target_faces=target, repair=True)
        check_result(p)
    except ecmaps.InvalidMeshError as e:
        # What repair leaves is only what it cannot mend.
        assert str(e).startswith(("inconsistent orientation", "non-manifold")), str(e)
    assert V.tobytes() == V0.tobytes() and F.tobytes() == F0.tobytes()

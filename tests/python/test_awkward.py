"""Awkward but valid input works, through the API and the CLI: a single triangle,
isolated vertices, hundreds of tiny components, valence in the thousands, long
thin slivers, extreme scales and offsets, targets above and below what the
mesh allows. Each result is checked from its arrays by the independent
invariants (valid map, no inverted or degenerate image, topology kept), and
its remesh is finite."""
import numpy as np
import pytest

import ecmaps
from ecmaps import meshio
from conftest import load_shared, octahedron, run_cli, torus
from invariants import check_valid_map, orientation_report, topology


def single_triangle():
    return np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 1, 2]], dtype=np.int32)


def isolated_vertices():
    V, F = torus()
    return np.vstack([V, [[5, 5, 5], [-5, 0, 1]]]), F


def many_octahedra(n=300):
    V0, F0 = octahedron()
    V = np.vstack([V0 * 0.1 + [i % 20, i // 20, 0] for i in range(n)])
    F = np.vstack([F0 + 6 * i for i in range(n)]).astype(np.int32)
    return V, F


def bipyramid(n=3000):
    """Two poles of valence n."""
    a = 2 * np.pi * np.arange(n) / n
    V = np.vstack([[0, 0, 1], [0, 0, -1], np.c_[np.cos(a), np.sin(a), np.zeros(n)]])
    F = [[0, 2 + i, 2 + (i + 1) % n] for i in range(n)] + [[1, 2 + (i + 1) % n, 2 + i] for i in range(n)]
    return V, np.array(F, dtype=np.int32)


def sliver_torus():
    """A thin ring: triangles 150 times longer than wide."""
    return torus(around=400, tube=6, R=100.0, r=0.01)


def check(p, V, F):
    check_valid_map(p)
    o = orientation_report(p)
    assert o["inverted"] == 0 and o["degenerate"] == 0, o
    assert topology(p.base_vertices, p.base_faces) == topology(p.vertices, p.faces)
    r = ecmaps.remesh(p, levels=2)
    assert np.isfinite(r.vertices).all() and len(r.faces) == 16 * len(p.base_faces)
    return p


# name -> (mesh, options, the base faces expected: exact count or (lo, hi))
CASES = {
    "single_triangle": (single_triangle, dict(target_faces=1), 1),
    "isolated_vertices": (isolated_vertices, dict(target_faces=60), (50, 60)),
    "300_components": (many_octahedra, dict(target_faces=10), 4 * 300),  # each at its tetrahedron
    "valence_3000": (bipyramid, dict(target_faces=20), (8, 20)),
    "slivers": (sliver_torus, dict(target_faces=2000), (1800, 2000)),
    "target_above_the_mesh": (torus, dict(target_faces=10 ** 6), 576),
    "target_zero": (torus, dict(target_faces=0), (4, 60)),
}


def within(n, expected):
    return n == expected if isinstance(expected, int) else expected[0] <= n <= expected[1]


@pytest.mark.parametrize("name", list(CASES))
def test_awkward_input_through_the_api(name):
    make, options, expected = CASES[name]
    V, F = make()
    p = check(ecmaps.parameterize(V, F, **options), V, F)
    assert within(len(p.base_faces), expected), len(p.base_faces)
    # A warning exactly when the target is missed, or when it asks for no collapse at all.
    below = options["target_faces"] < len(p.base_faces) < len(F)
    above = options["target_faces"] >= len(F)
    assert bool(p.stats["warnings"]) == (below or above), p.stats["warnings"]
    if above:
        assert "is not below the input's %d" % len(F) in p.stats["warnings"][0], p.stats["warnings"]


@pytest.mark.parametrize("name", list(CASES))
def test_awkward_input_through_the_cli(tmp_path, name):
    make, options, expected = CASES[name]
    V, F = make()
    src = tmp_path / "in.off"
    meshio.write_mesh(str(src), V, F)
    code, err = run_cli(src, "--faces", options["target_faces"], "--map-out", tmp_path / "m.npz",
                        "--remesh-out", tmp_path / "r.obj", "--levels", 1)
    assert code == 0, err
    p = ecmaps.load(tmp_path / "m.npz")
    assert within(len(p.base_faces), expected)
    check_valid_map(p)
    RV, RF = meshio.read_mesh(str(tmp_path / "r.obj"))
    assert len(RF) == 4 * len(p.base_faces) and np.isfinite(RV).all()


@pytest.mark.parametrize("scale", [2.0 ** -20, 1e-30, 1e30, 3.7])
def test_scaling_changes_nothing(scale):
    """Every tolerance is relative to the bounding box: the same collapses in
    the same order, the same map to rounding."""
    V, F = load_shared("cow")
    ref = ecmaps.parameterize(V, F, ratio=0.05)
    p = check(ecmaps.parameterize(V * scale, F, ratio=0.05), V, F)
    assert np.array_equal(p.base_faces, ref.base_faces)
    assert np.abs(p.vertex_bary - ref.vertex_bary).max() < 1e-9
    assert np.allclose(p.base_vertices, ref.base_vertices * scale, rtol=1e-9, atol=0)


@pytest.mark.parametrize("offset", [1e7, -3e6])
def test_far_from_the_origin(offset):
    """Seven digits of the coordinates go to the offset; the map is still valid
    and reaches its target."""
    V, F = load_shared("cow")
    p = check(ecmaps.parameterize(V + offset, F, ratio=0.05), V, F)
    assert len(p.base_faces) == int(0.05 * len(F))


def test_far_from_the_origin_in_a_spatial_vertex_order():
    """The same cow, its vertices renumbered along a Morton curve: a point that
    lay just outside its collapsed triangle (within the location slack) was
    moved onto it, and the triangles at it were taken as affinely mapped and not
    checked; far from the origin three such corners landed on one base edge (7
    degenerate images before the fix)."""
    V, F = load_shared("cow")
    lo, hi = V.min(0), V.max(0)
    q = ((V - lo) / (hi - lo).max() * (2**21 - 1)).astype(np.uint64)
    code = np.zeros(len(V), np.uint64)
    for b in range(21):
        for k in range(3):
            code |= ((q[:, k] >> np.uint64(b)) & np.uint64(1)) << np.uint64(3 * b + k)
    order = np.lexsort((np.arange(len(V)), code))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    F2 = rank[F].astype(np.int32)
    F2 = F2[np.argsort(F2.min(axis=1), kind="stable")]
    check(ecmaps.parameterize(V[order] - 3e6, F2, ratio=0.05), V[order], F2)


def test_extreme_scales_through_the_cli(tmp_path):
    V, F = load_shared("cow")
    for scale in (1e-30, 1e30):
        src = tmp_path / "s.ply"
        meshio.write_mesh(str(src), V * scale, F)
        code, err = run_cli(src, "--ratio", 0.05, "--map-out", tmp_path / "m.npz", "--quiet")
        assert code == 0, err
        check_valid_map(ecmaps.load(tmp_path / "m.npz"))

"""Repairs on request (repair=True / --repair): one case per defect class, through
the API and the CLI. Without repair each defect is a clear InvalidMeshError
(exit 2); with it the result passes validation and the core's invariants, the
report counts what was done, and the input arrays are untouched. The checks of
the result are independent of repair's own bookkeeping: validation, topology
from the arrays, geometry kept (every output face is an input face's triangle)."""
import numpy as np
import pytest

import ecmaps
from ecmaps import meshio
from conftest import octahedron, run_cli, torus
from invariants import check_valid_map, orientation_report, topology


def canonical(F):
    """Faces rotated to start at their smallest index (the same oriented triangle)."""
    F = np.asarray(F)
    k = F.argmin(axis=1)
    return np.stack([F[np.arange(len(F)), (k + i) % 3] for i in range(3)], axis=1)


def soup(V, F):
    """Every face with its own three vertices (as STL files and many exporters give)."""
    return V[F.reshape(-1)].copy(), np.arange(3 * len(F), dtype=np.int32).reshape(-1, 3)


def two_octahedra_touching():
    """Two octahedra sharing one vertex: a non-manifold vertex."""
    V1, F1 = octahedron()
    V2 = V1 + [2.0, 0, 0]  # its vertex 1 lands on (1, 0, 0), our vertex 0
    V = np.vstack([V1, V2[[0, 2, 3, 4, 5]]])
    remap = np.array([6, 0, 7, 8, 9, 10])
    return V, np.vstack([F1, remap[F1]]).astype(np.int32)


def fin_on_torus():
    """A torus with two extra triangles standing on one of its edges: a non-manifold edge."""
    V, F = torus()
    a, b = F[0][0], F[0][1]
    top = (V[a] + V[b]) / 2 + [0, 0, 1.5]
    V = np.vstack([V, [top, top + [0.3, 0.3, 0.2]]])
    n = len(V)
    return V, np.vstack([F, [[a, b, n - 2], [b, a, n - 1]]]).astype(np.int32)


def flipped_torus_faces():
    V, F = torus()
    F = F.copy()
    F[::7] = F[::7][:, ::-1]
    return V, F


def with_degenerates():
    V, F = torus()
    V = np.vstack([V, V[5] + [1e-3, 0, 0], (V[0] + V[1]) / 2])
    n = len(V)
    extra = [[0, 0, 1], [0, 1, n - 1]]  # a repeated vertex; a zero-area face on edge (0, 1)
    return V, np.vstack([F, extra]).astype(np.int32)


def with_duplicates():
    V, F = torus()
    return V, np.vstack([F, F[3], F[10][::-1]]).astype(np.int32)


def moebius(n=24, w=0.3):
    V, F = [], []
    for i in range(n):
        t = 2 * np.pi * i / n
        for s in (-w, w):
            V.append(((1 + s * np.cos(t / 2)) * np.cos(t), (1 + s * np.cos(t / 2)) * np.sin(t), s * np.sin(t / 2)))
    for i in range(n):
        a, b = 2 * i, 2 * i + 1
        c, d = (2 * (i + 1), 2 * (i + 1) + 1) if i + 1 < n else (1, 0)  # the half twist
        F += [(a, c, b), (b, c, d)]
    return np.array(V), np.array(F, dtype=np.int32)


# name -> (mesh, defect the validator names, report entry that must count it)
CASES = {
    "degenerate_faces": (with_degenerates, "degenerate face", "degenerate_faces"),
    "duplicate_faces": (with_duplicates, "duplicate face", "duplicate_faces"),
    "non_manifold_edge": (fin_on_torus, "non-manifold edge", "cut_edges"),
    "non_manifold_vertex": (two_octahedra_touching, "non-manifold vertex", "split_vertices"),
    "inconsistent_orientation": (flipped_torus_faces, "inconsistent orientation", "flipped_faces"),
}


def check_repaired_geometry(V, F, r):
    """Independent of repair's report: the result validates, and every output
    face is an input face's triangle (same points, maybe turned)."""
    ecmaps._core.validate(r.vertices, r.faces)
    assert np.array_equal(r.vertices, V[r.source_vertex])
    # Corner by corner: each output corner sits where its input corner was.
    corner_src = V[F[r.source_face[:, None], r.source_corner]]
    diag = np.linalg.norm(V.max(0) - V.min(0))
    assert np.abs(r.vertices[r.faces] - corner_src).max() <= 2e-6 * diag
    out = np.sort(r.vertices[r.faces].reshape(len(r.faces), -1).round(12), axis=1)
    src = np.sort(V[F[r.source_face]].reshape(len(r.faces), -1).round(12), axis=1)
    # Merging moves nothing beyond the tolerance: corners agree to 1e-6 x diagonal.
    diag = np.linalg.norm(V.max(0) - V.min(0))
    assert np.abs(out - src).max() <= 1e-6 * diag * 2


@pytest.mark.parametrize("name", list(CASES))
def test_defect_is_refused_without_repair_and_mended_with_it(name):
    make, defect, counter = CASES[name]
    V, F = make()
    V0, F0 = V.copy(), F.copy()
    with pytest.raises(ecmaps.InvalidMeshError) as e:
        ecmaps.parameterize(V, F, target_faces=40)
    assert str(e.value).startswith(defect) and "\n" not in str(e.value), str(e.value)

    r = ecmaps.repair(V, F)
    assert r.report[counter] > 0, r.report
    check_repaired_geometry(V, F, r)
    p = ecmaps.parameterize(V, F, target_faces=40, repair=True)
    assert p.stats["repair"] == r.report
    check_valid_map(p)
    o = orientation_report(p)
    assert o["inverted"] == 0 and o["degenerate"] == 0, o
    assert topology(p.base_vertices, p.base_faces)[3] == topology(p.vertices, p.faces)[3]
    assert np.array_equal(p.source_vertex, r.source_vertex) and np.array_equal(p.source_face, r.source_face)
    assert V.tobytes() == V0.tobytes() and F.tobytes() == F0.tobytes()  # the input is untouched


def test_a_soup_is_valid_as_it_is_and_one_surface_once_merged():
    V, F = soup(*torus())
    p = ecmaps.parameterize(V, F, target_faces=40)  # 288 separate triangles: each its own base
    assert len(p.base_faces) == len(F)
    p = ecmaps.parameterize(V, F, target_faces=40, repair=True)
    assert p.stats["repair"]["merged_vertices"] == len(V) - 288
    assert topology(p.vertices, p.faces) == (1, 0, 0, 1) and topology(p.base_vertices, p.base_faces)[3] == 1
    assert len(p.base_faces) <= 40
    check_valid_map(p)


def test_repair_counts_are_exact_on_known_edits():
    V, F = torus()  # 288 faces, 288 vertices
    r = ecmaps.repair(*soup(V, F))
    assert r.report["merged_vertices"] == 3 * len(F) - len(V)
    assert len(r.vertices) == len(V) and len(r.faces) == len(F)
    assert r.report["flipped_faces"] == 0 and r.report["split_vertices"] == 0

    r = ecmaps.repair(*with_duplicates())
    assert r.report["duplicate_faces"] == 2 and len(r.faces) == len(F)

    r = ecmaps.repair(*with_degenerates())
    assert r.report["degenerate_faces"] == 2 and len(r.faces) == len(F)
    assert r.report["removed_vertices"] == 2  # the two vertices only those faces used

    Vf, Ff = flipped_torus_faces()
    r = ecmaps.repair(Vf, Ff)
    assert r.report["flipped_faces"] == len(Ff[::7])  # the fewer turns: back to the torus' own
    assert np.array_equal(canonical(r.faces), canonical(F))


def test_closed_components_are_turned_outward():
    V, F = octahedron()
    r = ecmaps.repair(V, F[:, ::-1].copy())  # consistently inward
    assert r.report["flipped_faces"] == len(F)
    a, b, c = (r.vertices[r.faces[:, k]] for k in range(3))
    assert np.einsum("ij,ij->i", a, np.cross(b, c)).sum() > 0


def test_non_manifold_vertex_is_split_into_one_copy_per_fan():
    V, F = two_octahedra_touching()
    r = ecmaps.repair(V, F)
    assert r.report["split_vertices"] == 1 and len(r.vertices) == len(np.unique(F)) + 1
    assert topology(r.vertices, r.faces)[0] == 2
    assert (r.source_vertex == 0).sum() == 2


def test_non_manifold_edge_keeps_one_pair_and_cuts_the_fin_off():
    V, F = fin_on_torus()
    r = ecmaps.repair(V, F)
    assert r.report["cut_edges"] == 1
    # The torus keeps its own pair across the edge; each fin triangle comes off.
    assert topology(r.vertices, r.faces)[0] == 3
    assert topology(r.vertices, r.faces[r.source_face < len(F) - 2]) == (1, 0, 0, 1)
    assert len(r.faces) == len(F)


def test_what_repair_cannot_mend_stays_an_error():
    V, F = torus()
    bad = V.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ecmaps.InvalidMeshError, match="NaN/Inf coordinate"):
        ecmaps.repair(bad, F)
    with pytest.raises(ecmaps.InvalidMeshError, match="out-of-range index"):
        ecmaps.repair(V, np.vstack([F, [[0, 1, len(V) + 5]]]))
    Vm, Fm = moebius()
    r = ecmaps.repair(Vm, Fm)
    assert r.report["non_orientable"] == 1
    with pytest.raises(ecmaps.InvalidMeshError, match="inconsistent orientation"):
        ecmaps.parameterize(Vm, Fm, target_faces=10, repair=True)


def test_tolerance_is_relative_to_the_diagonal():
    for scale in (1e-30, 1.0, 1e30):
        V, F = soup(*torus())
        V = V * scale
        V[0] += 1e-9 * scale  # inside the default tolerance at every scale
        r = ecmaps.repair(V, F)
        assert len(r.vertices) == 288, scale
        assert len(ecmaps.repair(V, F, tolerance=0.0).vertices) == 289, scale  # exact duplicates only


def test_feature_edges_follow_the_repair():
    V, F = torus()
    Vs, Fs = soup(V, F)
    # A feature loop around the tube, given on the soup's first copies of each vertex.
    first = {}
    for k, v in enumerate(F.reshape(-1)):
        first.setdefault(int(v), k)
    ring = [first[j] for j in range(12)]
    E = np.array([[ring[j], ring[(j + 1) % 12]] for j in range(12)], dtype=np.int32)
    p = ecmaps.parameterize(Vs, Fs, feature_edges=E, target_faces=60, repair=True)
    feature_vertices = np.unique(np.flatnonzero(np.isin(p.source_vertex, ring)))
    on_edges = (p.vertex_bary[feature_vertices] > 1e-12).sum(axis=1) <= 2
    assert on_edges.all()


@pytest.mark.parametrize("name", list(CASES))
def test_cli_refuses_then_repairs(tmp_path, name):
    make, defect, counter = CASES[name]
    V, F = make()
    src = tmp_path / "in.obj"
    meshio.write_mesh(str(src), V, F)
    code, err = run_cli(src, "--faces", 40, "--quiet")
    assert code == 2 and defect in err and "--repair can mend this" in err, err
    code, err = run_cli(src, "--faces", 40, "--repair", "--map-out", tmp_path / "m.npz",
                        "--remesh-out", tmp_path / "r.obj", "--levels", 1)
    assert code == 0, err
    assert "repair: " in err and counter.replace("_", " ") in err, err
    p = ecmaps.load(tmp_path / "m.npz")
    check_valid_map(p)
    assert p.stats["repair"][counter] > 0

"""The inverse direction of the map (paper §3): round trips through
to_surface, base corners from every face, shared edges from both sides, and
patch_of_face. The figures are computed here from the arrays."""
import numpy as np
import pytest

import ecmaps
from conftest import SHARED



@pytest.fixture(scope="module")
def maps(shared_meshes):
    return {(n, r): ecmaps.parameterize(*shared_meshes[n], ratio=r, feature_angle=SHARED[n][1])
            for n in SHARED for r in SHARED[n][0]}


def diag(V):
    return np.linalg.norm(V.max(0) - V.min(0))


def round_trip_error(p):
    used = np.unique(p.faces)
    X = p.to_surface(p.vertex_face[used], p.vertex_bary[used])
    return np.linalg.norm(X - p.vertices[used], axis=1) / diag(p.vertices[used])


@pytest.mark.parametrize("name", list(SHARED))
def test_original_vertices_round_trip(maps, name):
    for ratio in SHARED[name][0]:
        err = round_trip_error(maps[name, ratio])
        assert err.max() < 1e-9, (name, ratio, err.max(), int((err > 1e-9).sum()))


@pytest.mark.parametrize("name", list(SHARED))
def test_base_corners_give_the_back_mapped_vertex_from_every_face(maps, name):
    for ratio in SHARED[name][0]:
        p = maps[name, ratio]
        BF = p.base_faces
        target = np.einsum("ki,kij->kj", p.base_vertex_bary, p.vertices[p.faces[p.base_vertex_face]])
        for c in range(3):
            w = np.zeros((len(BF), 3))
            w[:, c] = 1.0
            X = p.to_surface(np.arange(len(BF)), w)
            assert np.abs(X - target[BF[:, c]]).max() <= 1e-12 * diag(p.vertices)


@pytest.mark.parametrize("name", list(SHARED))
def test_original_base_vertices_map_to_themselves_exactly(maps, name):
    p = maps[name, SHARED[name][0][0]]
    kept = np.flatnonzero(p.base_vertex_origin >= 0)
    X = np.einsum("ki,kij->kj", p.base_vertex_bary[kept], p.vertices[p.faces[p.base_vertex_face[kept]]])
    assert np.array_equal(X, p.vertices[p.base_vertex_origin[kept]])


@pytest.mark.parametrize("name", list(SHARED))
def test_shared_edges_give_one_point_from_both_sides(maps, name):
    p = maps[name, SHARED[name][0][-1]]
    BF = p.base_faces
    edge_faces = {}
    for f, t in enumerate(BF):
        for k in range(3):
            edge_faces.setdefault(tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))), []).append(f)
    rng = np.random.default_rng(7)
    fa, wa, fb, wb = [], [], [], []
    for (u, v), fs in edge_faces.items():
        if len(fs) != 2:
            continue
        for s in rng.uniform(0.01, 0.99, 4):
            for f, W in ((fs[0], wa), (fs[1], wb)):
                w = np.zeros(3)
                w[list(BF[f]).index(u)], w[list(BF[f]).index(v)] = s, 1 - s
                W.append(w)
            fa.append(fs[0])
            fb.append(fs[1])
    A = p.to_surface(np.array(fa), np.array(wa))
    B = p.to_surface(np.array(fb), np.array(wb))
    assert np.abs(A - B).max() <= 1e-12 * diag(p.vertices)


@pytest.mark.parametrize("name", list(SHARED))
def test_patch_of_face_covers_every_base_face(maps, name):
    p = maps[name, SHARED[name][0][0]]
    patch = p.patch_of_face
    assert patch.shape == (len(p.faces),) and patch.min() >= 0 and patch.max() < len(p.base_faces)
    # A face inside one base face belongs to it; any other to a base face that
    # shares a vertex with its first corner's base face; nearly all base faces own some.
    inside = (p.vertex_face[p.faces] == p.vertex_face[p.faces][:, :1]).all(axis=1)
    assert np.array_equal(patch[inside], p.vertex_face[p.faces[inside, 0]])
    BF = p.base_faces
    near = [set(BF[f]) & set(BF[g]) for f, g in zip(p.vertex_face[p.faces[~inside, 0]], patch[~inside])]
    assert all(near)
    assert len(np.unique(patch)) >= 0.95 * len(BF)


def test_inverse_arrays_are_saved(tmp_path, maps):
    p = maps["fandisk", 0.01]
    p.save(tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as z:
        for name in ("base_vertex_face", "base_vertex_bary", "patch_of_face"):
            assert np.array_equal(z[name], getattr(p, name))


def test_bad_parameter_points_are_refused(maps):
    p = maps["fandisk", 0.01]
    with pytest.raises(ValueError, match="out of range"):
        p.to_surface([len(p.base_faces)], [[1, 0, 0]])
    with pytest.raises(ValueError):
        p.to_surface([0, 1], [[1, 0, 0]])

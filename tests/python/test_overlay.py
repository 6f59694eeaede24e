"""The overlay (docs/DESIGN.md decision 15): the stored map as an exact
piecewise-linear bijection, cut along the cross points of the original edges.

The checks are made here from the arrays, apart from the code that builds the
pieces: each laid-out triangle's pieces tile it exactly (areas on the
triangle, orientation on both sides), random parameter points lie in exactly
one image, lattice triangles inside one original triangle keep their
orientation there, and remeshes of the meshes the overlay lays out whole have
no folds at five levels (the folds that grew 4x per level came from the
inverse map, docs/BENCHMARKS.md)."""
import numpy as np
import pytest

import ecmaps
from conftest import SHARED

BASE_FACES = 300
# Every triangle laid out: every parameter point in exactly one image.
WHOLE = ("knot1", "mesh_with_border")
# The rest leave a few triangles out (polygons whose cross points come in the
# wrong order on a base edge); the share of random points that one image
# holds, measured 99.5% (cow) to 99.96% (blobby_3cc), is held to at least this.
HELD_ONCE_AT_LEAST = 0.99


@pytest.fixture(scope="module")
def maps(shared_meshes):
    return {n: ecmaps.parameterize(*shared_meshes[n], target_faces=BASE_FACES, feature_angle=SHARED[n][1])
            for n in SHARED}


def random_points(p, per_face=100, seed=1):
    rng = np.random.default_rng(seed)
    face = np.repeat(np.arange(len(p.base_faces)), per_face).astype(np.int32)
    return face, rng.dirichlet([1.0, 1.0, 1.0], size=len(face))


def signed_area2(a, b, c):
    """Twice the signed area of 2D triangles (rows)."""
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


@pytest.mark.parametrize("name", list(SHARED))
def test_each_laid_out_triangle_is_tiled_by_its_pieces(maps, name):
    p = maps[name]
    o = p._inverse_map().overlay
    chart = o["chart_of_triangle"]
    assert o["flat"] + o["laid_out"] + o["not_laid_out"] == len(p.faces)
    assert (chart >= -2).all() and (chart < len(p.base_vertices)).all()
    # Flat: all three corners in one base face, and only those.
    vf = p.vertex_face[p.faces]
    flat = (vf[:, 0] == vf[:, 1]) & (vf[:, 1] == vf[:, 2])
    assert np.array_equal(flat, chart == -1)
    # On the triangle (barycentrics b1, b2), the pieces are positive and their
    # areas add up to the triangle's (1/2); in the chart they are positive.
    t = o["piece_triangle"]
    b = o["piece_bary"].reshape(-1, 3, 3)[:, :, 1:]
    z = o["piece_z"].reshape(-1, 3, 2)
    on_triangle = signed_area2(b[:, 0], b[:, 1], b[:, 2]) / 2
    assert (on_triangle > 0).all(), (name, on_triangle.min())
    assert (signed_area2(z[:, 0], z[:, 1], z[:, 2]) > 0).all()
    assert np.allclose(o["piece_bary"].reshape(-1, 3, 3).sum(axis=2), 1.0)
    total = np.bincount(t, weights=on_triangle, minlength=len(p.faces))
    laid = chart >= 0
    assert laid.sum() == o["laid_out"] and np.array_equal(np.unique(t), np.where(laid)[0])
    assert np.allclose(total[laid], 0.5, atol=1e-9), (name, np.abs(total[laid] - 0.5).max())
    # Each triangle's pieces lie in its one chart.
    assert np.array_equal(o["piece_chart"], chart[t])
    assert o["not_laid_out"] <= 0.01 * len(p.faces), (name, o["not_laid_out"])


@pytest.mark.parametrize("name", list(SHARED))
def test_every_parameter_point_lies_in_one_image(maps, name):
    p = maps[name]
    face, w = random_points(p)
    held = p._inverse_map().holders(face, w, 1e-9)
    once = (held == 1).mean()
    if name in WHOLE:
        assert (held == 1).all(), (name, int((held == 0).sum()), int((held >= 2).sum()))
    else:
        assert once >= HELD_ONCE_AT_LEAST, (name, once)


def lattice(p, level):
    """Every base face's lattice of 4^level triangles: (base face, barycentrics) per corner."""
    n = 2 ** level
    ij = [(i, j) for i in range(n + 1) for j in range(n + 1 - i)]
    index = {q: k for k, q in enumerate(ij)}
    tris = []
    for i in range(n):
        for j in range(n - i):
            tris.append((index[i, j], index[i + 1, j], index[i, j + 1]))
            if i + j < n - 1:
                tris.append((index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]))
    w = np.array([(1 - (i + j) / n, i / n, j / n) for i, j in ij])
    tris = np.array(tris)
    nf = len(p.base_faces)
    faces = np.repeat(np.arange(nf), len(w)).astype(np.int32)
    bary = np.tile(w, (nf, 1))
    corners = (tris[None, :, :] + (np.arange(nf) * len(w))[:, None, None]).reshape(-1, 3)
    return faces, bary, corners


@pytest.mark.parametrize("name", list(SHARED))
def test_lattice_triangles_inside_one_original_triangle_keep_their_orientation(maps, name):
    # Before the overlay, the inverse gave neighbouring lattice points the
    # same original triangle from layouts that disagree: half of cow's 1392
    # level-5 remesh folds lay inside one original triangle. Now an image is
    # one fan of pieces, linear on each: a lattice triangle can only turn
    # over there where its corners lie in different pieces of a strongly
    # stretched fan, or in the holes the charts' images answer (measured:
    # none on the meshes laid out whole, 2 to 68 of 130,000 to 180,000 on the
    # others).
    p = maps[name]
    faces, bary, corners = lattice(p, 5)
    of, ob = p.locate_on_surface(faces, bary)
    t = of[corners]
    one = (t[:, 0] == t[:, 1]) & (t[:, 1] == t[:, 2])
    b = ob[corners][one][:, :, 1:]
    reversed_ = int((signed_area2(b[:, 0], b[:, 1], b[:, 2]) <= -1e-12).sum())
    assert reversed_ <= (0 if name in WHOLE else 0.001 * one.sum()), (name, reversed_, int(one.sum()))


def remesh_folds(p, levels):
    def normals(V, F):
        return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n = normals(p.vertices, p.faces)
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    r = ecmaps.remesh(p, levels=levels, smooth="none")
    of, _ = p.locate_on_surface(r.vertex_face, r.vertex_bary)
    return int(((normals(r.vertices, r.faces) * n[of[r.faces]].sum(axis=1)).sum(axis=1) <= 0).sum())


@pytest.mark.parametrize("name", ["knot1", "mesh_with_border"])
def test_remeshes_of_whole_overlays_have_no_folds(maps, name):
    # mesh_with_border had 1531 folds at level 5 while the edge classification
    # read an original vertex on a base vertex with the barycentrics of
    # another face (its border triangles' cross points went to the wrong base
    # vertex), and knot1 2 before the overlay.
    for levels in (3, 5):
        assert remesh_folds(maps[name], levels) == 0, (name, levels)

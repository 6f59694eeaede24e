"""Remeshing with subdivision connectivity (paper §4): counts, watertightness,
topology, vertices on the original surface, features, Loop's limit rule, and
attribute transfer, all checked from the arrays."""
import math

import numpy as np
import pytest

import ecmaps
import invariants as inv
from conftest import SHARED, torus
from test_meshes import dihedral_features


@pytest.fixture(scope="module")
def maps(shared_meshes):
    return {n: ecmaps.parameterize(*shared_meshes[n], ratio=SHARED[n][0][-1], feature_angle=SHARED[n][1])
            for n in SHARED}


def edge_counts(F):
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)


@pytest.mark.parametrize("name", list(SHARED))
@pytest.mark.parametrize("levels", [1, 2, 3, 4])
def test_counts_watertight_and_topology(maps, name, levels):
    p = maps[name]
    r = ecmaps.remesh(p, levels=levels)
    assert len(r.faces) == 4 ** levels * len(p.base_faces)
    assert inv.topology(r.vertices, r.faces) == inv.topology(p.vertices, p.faces)
    edges, counts = edge_counts(r.faces)
    base_edges, base_counts = edge_counts(p.base_faces)
    assert (counts <= 2).all()
    # Boundary edges only where the base has them: 2^levels per base boundary edge.
    assert (counts == 1).sum() == 2 ** levels * (base_counts == 1).sum()
    used = np.unique(r.faces)
    assert len(used) == len(r.vertices)  # no stray vertices


def point_triangle_distance(P, A, B, C):
    """Distances from points P (k,3) to triangles (A, B, C) (m,3 each): (k, m)."""
    # Project onto the plane, clamp with the standard region tests via edge distances.
    def seg(P, a, b):
        ab = b - a
        t = np.clip(np.einsum("kmj,mj->km", P[:, None, :] - a[None], ab) / np.einsum("mj,mj->m", ab, ab), 0, 1)
        return np.linalg.norm(P[:, None, :] - (a[None] + t[..., None] * ab[None]), axis=2)

    n = np.cross(B - A, C - A)
    n /= np.linalg.norm(n, axis=1)[:, None]
    d = np.einsum("kmj,mj->km", P[:, None, :] - A[None], n)
    foot = P[:, None, :] - d[..., None] * n[None]

    def side(a, b):
        return np.einsum("kmj,mj->km", np.cross(b[None] - a[None], foot - a[None]), n)

    inside = (side(A, B) >= 0) & (side(B, C) >= 0) & (side(C, A) >= 0)
    edge = np.minimum(np.minimum(seg(P, A, B), seg(P, B, C)), seg(P, C, A))
    return np.where(inside, np.abs(d), edge)


@pytest.mark.parametrize("name", ["blobby_3cc", "mesh_with_border", "cow"])
def test_plain_remesh_vertices_lie_on_the_original_surface(maps, name):
    p = maps[name]
    r = ecmaps.remesh(p, levels=2)
    V, F = p.vertices, p.faces
    diag = np.linalg.norm(V.max(0) - V.min(0))
    worst = 0.0
    for chunk in np.array_split(np.arange(len(r.vertices)), max(1, len(r.vertices) // 200)):
        d = point_triangle_distance(r.vertices[chunk], V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]).min(axis=1)
        worst = max(worst, d.max())
    assert worst < 1e-9 * diag, worst / diag


def test_fandisk_feature_curves_are_reproduced_by_remesh_edges(maps):
    p = maps["fandisk"]
    r = ecmaps.remesh(p, levels=3)
    V = p.vertices
    diag = np.linalg.norm(V.max(0) - V.min(0))
    feats = np.array(dihedral_features(V, p.faces, 40.0))
    A, B = V[feats[:, 0]], V[feats[:, 1]]
    on = np.unique(r.crease_edges)
    assert len(on) > 100
    P = r.vertices[on]
    ab = B - A
    t = np.clip(np.einsum("kmj,mj->km", P[:, None] - A[None], ab) / np.einsum("mj,mj->m", ab, ab), 0, 1)
    d = np.linalg.norm(P[:, None] - (A[None] + t[..., None] * ab[None]), axis=2).min(axis=1)
    assert d.max() < 1e-3 * diag, d.max() / diag


def loop_limit(V, F, v):
    """Loop's limit position of an interior vertex, from its 1-ring (independent of OpenSubdiv)."""
    ring = np.unique(F[(F == v).any(axis=1)])
    ring = ring[ring != v]
    n = len(ring)
    beta = (5 / 8 - (3 / 8 + math.cos(2 * math.pi / n) / 4) ** 2) / n
    chi = 1 / (n + 3 / (8 * beta))
    return (1 - n * chi) * V[v] + chi * V[ring].sum(axis=0)


def test_limit_matches_loops_limit_rule_on_a_closed_regular_patch():
    V, F = torus(48, 24)
    p = ecmaps.parameterize(V, F, target_faces=200)
    plain = ecmaps.remesh(p, levels=2)
    limit = ecmaps.remesh(p, levels=2, smooth="limit")
    assert np.array_equal(plain.faces, limit.faces)  # same connectivity
    # The points the limit stands for: on the surface at the limit's parameter
    # points (the lattice's here, the torus has no folds; the plain remesh
    # differs from them by its fit, which the limit does not take).
    surface = p.to_surface(limit.vertex_face, limit.vertex_bary)
    lattice = ecmaps.remesh(p, levels=2, untangle=False)
    assert np.abs(surface - lattice.vertices).max() < 1e-12
    # The control points are fitted to them, one step back by what the limit
    # misses: C = S + (S - L S); the limit is C's. fit=False: S's own limit.
    own = np.array([loop_limit(surface, limit.faces, v) for v in range(len(surface))])
    control = 2 * surface - own
    for v in range(0, len(control), 7):
        expected = loop_limit(control, limit.faces, v)
        assert np.abs(limit.vertices[v] - expected).max() < 1e-6, v
    unfitted = ecmaps.remesh(p, levels=2, smooth="limit", fit=False)
    assert np.abs(unfitted.vertices - own).max() < 1e-6
    # Fitted, the limit is nearer the surface at its vertices (the torus curves everywhere: 0.33 of
    # the distance; what is left is mostly the lattice's own unevenness, which the limit smooths).
    miss, unfitted_miss = (np.linalg.norm(x - surface, axis=1).mean() for x in (limit.vertices, own))
    assert miss < 0.5 * unfitted_miss, (miss, unfitted_miss)


def dihedral_angles(V, F):
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    faces_of = {}
    for f, t in enumerate(F):
        for k in range(3):
            faces_of.setdefault(tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))), []).append(f)
    out = {}
    for e, fs in faces_of.items():
        if len(fs) == 2:
            out[e] = math.degrees(math.acos(np.clip(n[fs[0]] @ n[fs[1]], -1, 1)))
    return out


@pytest.mark.parametrize("name", ["fandisk", "elephant"])
def test_loop_smoothing_is_smoother_and_keeps_features_sharp(maps, name):
    # The Loop limit of the remesh on the surface is smoother than it; the
    # limit of control points fitted to the surface (the default) keeps part
    # of that: between the two on a curved scan, and on fandisk's planes and
    # cylinders (where the lattice's chords are all the bending) as bent as
    # the plain remesh, within a fifth.
    p = maps[name]
    plain = ecmaps.remesh(p, levels=2)
    limit = ecmaps.remesh(p, levels=2, smooth="limit")
    classic = ecmaps.remesh(p, levels=2, smooth="limit", fit=False)
    creases = {tuple(sorted(e)) for e in plain.crease_edges.tolist()}
    angles = [dihedral_angles(r.vertices, r.faces) for r in (plain, limit, classic)]
    smooth_a, smooth_b, smooth_c = (np.median([d for e, d in a.items() if e not in creases]) for a in angles)
    print("median dihedral away from features: plain %.3f, limit %.3f, unfitted limit %.3f degrees"
          % (smooth_a, smooth_b, smooth_c))
    assert smooth_c < smooth_a and smooth_c < smooth_b
    assert smooth_b < smooth_a if name == "elephant" else smooth_b < 1.2 * smooth_a
    if name == "fandisk":
        for a in angles[1:]:
            sharp = [a[e] for e in creases if e in a]
            assert np.median(sharp) > 30.0


def test_refine_adds_loop_levels():
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60)
    r = ecmaps.remesh(p, levels=1, smooth="refine", smooth_levels=2)
    assert len(r.faces) == 4 ** 3 * len(p.base_faces)
    assert inv.topology(r.vertices, r.faces) == inv.topology(V, F)
    with pytest.raises(ValueError, match="parameter points"):
        ecmaps.transfer(p, r, V)


def test_transfer_of_positions_reproduces_the_remesh(maps):
    for name in ("fandisk", "blobby_3cc"):
        p = maps[name]
        r = ecmaps.remesh(p, levels=3)
        X = ecmaps.transfer(p, r, p.vertices)
        assert np.abs(X - r.vertices).max() <= 1e-12 * np.abs(p.vertices).max()
        uv = np.stack([p.vertices[:, 0], p.vertices[:, 1] ** 2], axis=1)  # any (n, 2) attribute
        assert ecmaps.transfer(p, r, uv).shape == (len(r.vertices), 2)


def test_transfer_picks_labels_from_the_nearest_original_vertex(maps):
    """interpolate=False: labels (any dtype) are not blended. Each remesh
    vertex gets the label of a vertex of the original triangle it lies on,
    the one it is nearest to in space among those three; a remesh vertex
    at an original vertex (a base vertex kept from it) gets exactly its own."""
    for name in ("fandisk", "cow"):
        p = maps[name]
        r = ecmaps.remesh(p, levels=2)
        ids = ecmaps.transfer(p, r, np.arange(len(p.vertices)), interpolate=False)
        assert ids.dtype == np.arange(1).dtype and ids.shape == (len(r.vertices),)
        gap = np.linalg.norm(p.vertices[ids] - r.vertices, axis=1)
        longest = max(np.linalg.norm(p.vertices[p.faces] - np.roll(p.vertices[p.faces], 1, axis=1), axis=2).max(), 1)
        assert gap.max() <= longest, name
        kept = np.flatnonzero(p.base_vertex_origin >= 0)
        at = [np.flatnonzero(np.all(r.vertices == p.vertices[p.base_vertex_origin[b]], axis=1)) for b in kept]
        pairs = [(a[0], p.base_vertex_origin[b]) for a, b in zip(at, kept) if len(a)]
        assert len(pairs) > 0.9 * len(kept)
        assert all(ids[v] == o for v, o in pairs), name
        names = np.array(["part%d" % (i % 3) for i in range(len(p.vertices))])
        picked = ecmaps.transfer(p, r, names, interpolate=False)
        assert picked.dtype == names.dtype and set(picked) <= set(names)
        assert (picked == names[ids]).all()
        with pytest.raises(ValueError, match="interpolate must be True or False"):
            ecmaps.transfer(p, r, names, interpolate="no")
        with pytest.raises(ValueError, match="one value per original vertex"):
            ecmaps.transfer(p, r, names[:-1], interpolate=False)


def test_transfer_corners_locates_once_per_remesh(maps):
    """A second map through the same remesh reads the corners found for the
    first (each UV map is a call of its own) and gives what a fresh remesh does."""
    p = maps["fandisk"]
    r = ecmaps.remesh(p, levels=2)
    corners = p.vertices[p.faces]
    first = ecmaps.transfer_corners(p, r, corners)
    assert getattr(r, "_corners", None) is not None
    again = ecmaps.transfer_corners(p, r, corners[..., :2])
    fresh = ecmaps.transfer_corners(p, ecmaps.remesh(p, levels=2), corners[..., :2])
    assert np.array_equal(again, fresh) and np.array_equal(again, first[..., :2])


def test_remesh_option_errors(maps):
    p = maps["knot1"]
    with pytest.raises(ValueError):
        ecmaps.remesh(p, levels=9)
    with pytest.raises(ValueError):
        ecmaps.remesh(p, smooth="bicubic")
    with pytest.raises(ValueError):
        ecmaps.transfer(p, ecmaps.remesh(p, 1), np.zeros(3))


def test_transfer_corners_is_exact_for_positions_and_keeps_seams(maps):
    """Per-corner values: corner positions come back exactly (each corner is
    evaluated on the surface), and values that jump across a seam of original
    edges never mix inside a remesh face that lies on one side of it."""
    for name in ("fandisk", "cow", "mesh_with_border"):
        p = maps[name]
        r = ecmaps.remesh(p, levels=2)
        corners = p.vertices[p.faces]  # (m, 3, 3): continuous
        X = ecmaps.transfer_corners(p, r, corners)
        diag = np.linalg.norm(p.vertices.max(0) - p.vertices.min(0))
        # Where the corner's parameter point is given in its own face's base face
        # (a vertex on a base edge is stored once, from one side), the corner's
        # surface point up to the inverse map's own noise at seams (~1e-6).
        own = r.vertex_face[r.faces] == (np.arange(len(r.faces)) // 16)[:, None]
        assert own.mean() > 0.5
        assert np.abs(X - r.vertices[r.faces])[own].max() < 1e-6 * diag, name
        # A seam: faces by the side of their centroid, each side its own value.
        c = p.vertices[p.faces].mean(axis=1)
        side = (c[:, 0] > np.median(c[:, 0])).astype(float)
        U = ecmaps.transfer_corners(p, r, np.repeat(side[:, None], 3, axis=1))
        # Most remesh faces lie on one side of the seam: their corners agree.
        uniform = np.isclose(U.min(axis=1), U.max(axis=1))
        assert uniform.mean() > 0.9, (name, uniform.mean())
        assert set(np.unique(np.round(U, 9))) <= {0.0, 1.0}, name  # no blends of the two sides


def twice_area(T):
    """Twice the signed area of (n, 3, 2) triangles (numpy 2 has no 2-D cross)."""
    a, b = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def uv_sphere(segments=32, rings=16):
    """Blender's UV sphere with its UV map: a lat-long grid whose u runs 0 to 1
    around, so the meridian at u = 0 | 1 is a UV discontinuity that is no seam."""
    # math's sin and cos, not numpy's: numpy's may differ in the last bit
    # between its versions and the CPU's vector units, and that moves the base.
    V = [[0.0, 0.0, 1.0]]
    for i in range(1, rings):
        th = math.pi * i / rings
        V += [[math.sin(th) * math.cos(2 * math.pi * j / segments), math.sin(th) * math.sin(2 * math.pi * j / segments),
               math.cos(th)] for j in range(segments)]
    V.append([0.0, 0.0, -1.0])
    at = lambda i, j: 1 + (i - 1) * segments + j % segments  # noqa: E731
    F, UV = [], []
    for j in range(segments):
        u0, u1 = j / segments, (j + 1) / segments
        F.append([0, at(1, j), at(1, j + 1)])
        UV.append([[(u0 + u1) / 2, 1], [u0, 1 - 1 / rings], [u1, 1 - 1 / rings]])
        for i in range(1, rings - 1):
            v0, v1 = 1 - i / rings, 1 - (i + 1) / rings
            F += [[at(i, j), at(i + 1, j), at(i + 1, j + 1)], [at(i, j), at(i + 1, j + 1), at(i, j + 1)]]
            UV += [[[u0, v0], [u0, v1], [u1, v1]], [[u0, v0], [u1, v1], [u1, v0]]]
        F.append([at(rings - 1, j), len(V) - 1, at(rings - 1, j + 1)])
        UV.append([[u0, 1 / rings], [(u0 + u1) / 2, 0], [u1, 1 / rings]])
    return np.array(V), np.array(F, dtype=np.int32), np.array(UV)


def test_transfer_corners_takes_one_side_of_a_uv_break_that_is_no_feature():
    """A user's UV sphere, no seams marked (found by a user: 66 of 1,600 remesh
    faces spanned the whole texture, 62 turned over, UV area 1.84 for 0.94).
    A remesh face across the u = 0 | 1 break takes the UVs of its centre's
    side for every corner: no face spans the texture, none turns over, the
    UV area is the original's; values that are continuous stay exact."""
    V, F, UV = uv_sphere()
    p = ecmaps.parameterize(V, F, target_faces=100)
    for levels in (1, 2, 3):
        r = ecmaps.remesh(p, levels=levels)
        U = ecmaps.transfer_corners(p, r, UV)
        span = np.ptp(U[:, :, 0], axis=1)
        assert span.max() < 0.25, (levels, int((span > 0.25).sum()))
        twice, original = twice_area(U), twice_area(UV)
        assert (twice <= 0).sum() == 0 and (original > 0).all()  # the sphere's UVs face one way
        assert abs(twice.sum() / original.sum() - 1) < 0.02, levels
        # The positions, values without a break, come back exactly (those of
        # a break are taken from one side, which bends any value passed with
        # them: hence one UV map at a time in the add-on).
        X = ecmaps.transfer_corners(p, r, V[F])
        assert np.abs(X - r.vertices[r.faces]).max() < 1e-6


def test_one_side_of_a_uv_break_on_a_fine_mesh_under_large_faces():
    """Found in review: with faces many original triangles across (a 128 x 64
    sphere under 60 base faces), 8 samples on the way to a corner stepped
    over the break: 7 faces turned over and a UV area of 0.34 at level 0.
    Near the poles a face may span much of u (the meridians meet there), but
    none turns over or spans the whole texture."""
    V, F, UV = uv_sphere(128, 64)
    p = ecmaps.parameterize(V, F, target_faces=60)
    for levels in (0, 1, 2):
        U = ecmaps.transfer_corners(p, ecmaps.remesh(p, levels=levels), UV)
        assert (twice_area(U) <= 0).sum() == 0, levels
        assert np.ptp(U[:, :, 0], axis=1).max() < 0.75, levels
        assert abs(twice_area(U).sum() / twice_area(UV).sum() - 1) < 0.15, levels

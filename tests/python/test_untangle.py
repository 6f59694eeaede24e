"""Remesh folds mended in the parameter domain (native/include/ecmaps/untangle.h).

A fold is judged here from the arrays alone, apart from the core: a remesh
face whose normal opposes that of an original triangle closest to its
centroid (every triangle within 1e-6 of the closest distance counts, as a
point over an edge is as close to both its triangles), or that has no area.
The closest triangles come from a search in numpy of every triangle that
could be closest. The mended remesh keeps its faces and its vertices on the
surface at their parameter points; base vertices stay in place, points of
crease edges (features, boundaries) on them, inner points in their face, and
a point of any other base edge in one of the edge's two faces."""
import numpy as np
import pytest

import ecmaps
from conftest import load_shared

BASE_FACES = 300


def closest_distances(P, A, B, C):
    """Squared distances from points P[i] to triangles (A[i], B[i], C[i]), row by row."""
    v0, v1, v2 = B - A, C - A, P - A
    d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
    d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
    denom = d00 * d11 - d01 * d01
    with np.errstate(divide="ignore", invalid="ignore"):
        b1 = (d11 * d20 - d01 * d21) / denom
        b2 = (d00 * d21 - d01 * d20) / denom
    inside = (denom > 0) & (b1 >= 0) & (b2 >= 0) & (b1 + b2 <= 1)
    foot = v2 - b1[:, None] * v0 - b2[:, None] * v1
    best = np.where(inside, (foot * foot).sum(1), np.inf)
    for X, Y in ((A, B), (B, C), (C, A)):
        e, q = Y - X, P - X
        t = np.clip((q * e).sum(1) / np.maximum((e * e).sum(1), 1e-300), 0.0, 1.0)
        d = q - t[:, None] * e
        best = np.minimum(best, (d * d).sum(1))
    return best


def fitted(S, F, creases, corners):
    """The Loop control points fitted to points S: one step back by what their limit misses."""
    limit, _ = ecmaps._core.loop_subdivide(S, F, 0, True, creases, corners)
    return 2 * S - limit


def folds(V, F, RV, RF, on_surface=True):
    """Which remesh faces are folded against the original (V, F). The
    candidates for each centroid are the triangles whose bounding ball
    reaches within the distance to the nearest remesh corner (a corner lies
    on the surface, so the closest triangle is no farther; with
    on_surface=False, for limit points off it, the nearest original vertex):
    a superset, found in a window of the triangles sorted by their centres'
    x (numpy only: the second pytest run has Debian's Python, without
    scipy)."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    N = np.cross(B - A, C - A)
    mid = (A + B + C) / 3
    radius = np.sqrt(np.max([((X - mid) ** 2).sum(1) for X in (A, B, C)], axis=0))
    n = np.cross(RV[RF[:, 1]] - RV[RF[:, 0]], RV[RF[:, 2]] - RV[RF[:, 0]])
    centre = RV[RF].mean(axis=1)
    if on_surface:
        reach = np.sqrt(np.min([((RV[RF[:, k]] - centre) ** 2).sum(1) for k in range(3)], axis=0)) * (1 + 1e-9)
    else:
        reach = np.concatenate([np.sqrt(((c[:, None, :] - V[None, :, :]) ** 2).sum(2).min(1))
                                for c in np.array_split(centre, max(1, len(centre) // 2000))]) * (1 + 1e-9)
    order = np.argsort(mid[:, 0], kind="stable")
    xs = mid[order, 0]
    pad = reach + radius.max()
    lo = np.searchsorted(xs, centre[:, 0] - pad, "left")
    hi = np.searchsorted(xs, centre[:, 0] + pad, "right")
    face = np.repeat(np.arange(len(RF)), hi - lo)
    tri = order[np.concatenate([np.arange(a, b) for a, b in zip(lo, hi)])]
    near = ((mid[tri] - centre[face]) ** 2).sum(1) <= (reach[face] + radius[tri]) ** 2
    face, tri = face[near], tri[near]
    d = closest_distances(centre[face], A[tri], B[tri], C[tri])
    best = np.full(len(RF), np.inf)
    np.minimum.at(best, face, d)
    tie = d <= best[face] * (1 + 1e-6) + 1e-300
    against = (n[face] * N[tri]).sum(1) <= 0
    out = np.zeros(len(RF), bool)
    np.logical_or.at(out, face, tie & against)
    return out | ~(np.abs(n).sum(1) > 0)


@pytest.fixture(scope="module")
def elephant():
    V, F = load_shared("elephant")
    return ecmaps.parameterize(V, F, target_faces=BASE_FACES)


@pytest.fixture(scope="module")
def cow():
    V, F = load_shared("cow")
    return ecmaps.parameterize(V, F, target_faces=BASE_FACES)


@pytest.mark.parametrize("levels, left", [(2, 0), (3, 0)])
def test_elephant_remesh_folds_are_mended(elephant, levels, left):
    # Before the mending, elephant's plain remesh at 300 base faces had 6
    # folds at 2 and at 3 levels (5 at 3 levels by Blender's judge,
    # docs/BENCHMARKS.md); at 2 levels one face (a base vertex and two points
    # of base edges) is mended only by moving two of its vertices together.
    p = elephant
    lattice = ecmaps.remesh(p, levels=levels, untangle=False)
    r = ecmaps.remesh(p, levels=levels)
    before = folds(p.vertices, p.faces, lattice.vertices, lattice.faces)
    after = folds(p.vertices, p.faces, r.vertices, r.faces)
    assert before.sum() > left, "the test needs folds to mend"
    assert r.folds["folded_before"] == before.sum()
    assert after.sum() == r.folds["folded_after"] == left, np.nonzero(after)[0]
    assert not (after & ~before).any()  # a move only mends


def test_the_mended_remesh_is_the_lattice_moved_on_the_surface(elephant):
    p = elephant
    levels = 3
    lattice = ecmaps.remesh(p, levels=levels, untangle=False)
    r = ecmaps.remesh(p, levels=levels, fit=False, widen=False)  # the mending alone (the fit: test_fit_is_nearer_the_surface)
    assert lattice.folds is None
    assert np.array_equal(r.faces, lattice.faces)
    w = in_faces_of(p, r, lattice)
    moved = np.nonzero(np.abs(r.vertex_bary - w).max(axis=1) > 0)[0]
    assert len(moved) == r.folds["vertices_moved"] > 0  # each vertex moved at most once here
    assert r.folds["vertices_fitted"] == 0
    # On the surface, at its parameter point (the round trip through the inverse map).
    diag = np.linalg.norm(p.vertices.max(0) - p.vertices.min(0))
    assert np.abs(p.to_surface(r.vertex_face, r.vertex_bary) - r.vertices).max() <= 1e-12 * diag
    assert np.allclose(r.vertex_bary.sum(axis=1), 1.0, atol=1e-12) and (r.vertex_bary >= 0).all()
    # Where a vertex may go, by where its lattice point is.
    kind = (lattice.vertex_bary > 0).sum(axis=1)
    base, inner, edge = kind == 1, kind == 3, kind == 2
    assert np.array_equal(r.vertex_bary[base], lattice.vertex_bary[base])
    assert np.array_equal(r.vertex_face[base | inner], lattice.vertex_face[base | inner])
    assert (r.vertex_bary[inner] > 0).all()
    left_edge = edge & (r.vertex_bary > 0).all(axis=1)
    assert left_edge.any(), "the test wants a point of a base edge moved off it"
    # A point of a base edge stays on that edge or goes inside a face of it,
    # never onto another edge.
    stayed = edge & ~left_edge
    assert np.array_equal(r.vertex_bary[stayed] > 0, w[stayed] > 0)
    # Moved by at most 0.75 of a lattice step: elephant's folds all mend in
    # the first stage, whose moves are the short ones (the bisector
    # directions change one barycentric by 2/sqrt(3) of that).
    assert r.folds["folded_after"] == 0
    assert np.abs(r.vertex_bary - w).max() <= 0.75 * 2 / np.sqrt(3) / 2 ** levels + 1e-12
    # Only the moved vertices changed place.
    still = np.setdiff1d(np.arange(len(r.vertices)), moved)
    assert np.array_equal(r.vertices[still], lattice.vertices[still])


def in_faces_of(p, r, lattice):
    """The lattice's parameter points written in the faces r gives its
    vertices. A vertex may change face only from a point of a base edge to
    the face across it, where its barycentrics are the same weights of the
    edge's two base vertices (asserted here)."""
    w = lattice.vertex_bary.copy()
    for v in np.nonzero(r.vertex_face != lattice.vertex_face)[0]:
        f, g = p.base_faces[lattice.vertex_face[v]], p.base_faces[r.vertex_face[v]]
        assert (lattice.vertex_bary[v] > 0).sum() == 2, "only a point of a base edge changes face"
        weight = {int(f[k]): lattice.vertex_bary[v, k] for k in range(3) if lattice.vertex_bary[v, k] > 0}
        assert set(weight) <= set(g.tolist()), "a vertex went to a face that does not hold its base edge"
        w[v] = [weight.get(int(x), 0.0) for x in g]
    return w


def test_points_of_creases_stay_on_them():
    # cow with 90 degree features has feature chains with folds along them
    # (119 by Blender's judge at 3 levels); the remesh must still follow the
    # chains, so their points move only along them.
    V, F = load_shared("cow")
    p = ecmaps.parameterize(V, F, target_faces=BASE_FACES, feature_angle=90.0)
    lattice = ecmaps.remesh(p, levels=2, untangle=False)
    for smooth in ("none", "limit"):
        r = ecmaps.remesh(p, levels=2, smooth=smooth)
        assert r.folds["vertices_moved"] > 0
        on = np.unique(r.crease_edges)
        assert len(on) > 0
        assert np.array_equal(r.vertex_face[on], lattice.vertex_face[on])
        assert np.array_equal(r.vertex_bary[on] > 0, lattice.vertex_bary[on] > 0)
        # ... and some of them did move along.
        assert (np.abs(r.vertex_bary[on] - lattice.vertex_bary[on]).max(axis=1) > 0).any()


def test_no_move_adds_a_fold(cow):
    # cow keeps a few folds its vertices cannot mend alone; none of the
    # lattice's unfolded faces may fold.
    p = cow
    lattice = ecmaps.remesh(p, levels=2, untangle=False)
    r = ecmaps.remesh(p, levels=2)
    before = folds(p.vertices, p.faces, lattice.vertices, lattice.faces)
    after = folds(p.vertices, p.faces, r.vertices, r.faces)
    assert before.sum() > after.sum() == r.folds["folded_after"]
    assert not (after & ~before).any(), np.nonzero(after & ~before)[0]


def test_the_same_remesh_for_any_number_of_threads(elephant, tmp_path):
    path = str(tmp_path / "m.npz")
    elephant.save(path)
    one, two = ecmaps.load(path, threads=1), ecmaps.load(path, threads=2)
    for smooth in ("none", "limit"):
        a, b = ecmaps.remesh(one, levels=3, smooth=smooth), ecmaps.remesh(two, levels=3, smooth=smooth)
        assert a.folds == b.folds and a.folds["vertices_moved"] > 0
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.vertex_bary, b.vertex_bary)
        assert np.array_equal(a.vertex_face, b.vertex_face)


def test_untangle_must_be_a_bool(elephant):
    with pytest.raises(ValueError, match="untangle must be True or False"):
        ecmaps.remesh(elephant, levels=1, untangle="no")
    with pytest.raises(ValueError, match="fit must be True or False"):
        ecmaps.remesh(elephant, levels=1, fit=1)
    with pytest.raises(ValueError, match="widen must be True or False"):
        ecmaps.remesh(elephant, levels=1, widen=1)


def test_loop_limit_folds_are_mended_too(cow):
    # With Loop limit cow had 89 folds by Blender's judge at 3 levels (87
    # with the plain remesh mended, since the limit leaves the surface); at
    # 2 levels the limit of the unmended lattice has these many.
    p = cow
    lattice = ecmaps.remesh(p, levels=2, smooth="limit", untangle=False)
    r = ecmaps.remesh(p, levels=2, smooth="limit")
    before = folds(p.vertices, p.faces, lattice.vertices, lattice.faces)
    after = folds(p.vertices, p.faces, r.vertices, r.faces)
    assert after.sum() == r.folds["folded_after"] < before.sum() / 2, (after.sum(), before.sum())
    # The limit of the control points fitted to the vertices' parameter points on the surface.
    corners = np.union1d(r.corner_vertices, p.base_corners).tolist()
    control = fitted(p.to_surface(r.vertex_face, r.vertex_bary), r.faces, r.crease_edges, corners)
    limit, _ = ecmaps._core.loop_subdivide(control, r.faces, 0, True, r.crease_edges, corners)
    diag = np.linalg.norm(p.vertices.max(0) - p.vertices.min(0))
    assert np.abs(limit - r.vertices).max() <= 1e-12 * diag


def test_loop_refine_folds_are_mended_too(cow):
    # Loop refine samples the limit between the control points too, where it
    # folds more than at them: cow at 1 level and 1 refine level had 120
    # folds by this judge, 93 with the remesh on the surface mended alone
    # (until 2026-12-24; 239 at 3 levels). The refined limit's own faces are
    # now judged, and the control points moved for them.
    p = cow
    lattice = ecmaps.remesh(p, levels=1, smooth="refine", untangle=False)
    r = ecmaps.remesh(p, levels=1, smooth="refine")
    before = folds(p.vertices, p.faces, lattice.vertices, lattice.faces, on_surface=False)
    after = folds(p.vertices, p.faces, r.vertices, r.faces, on_surface=False)
    assert after.sum() == r.folds["folded_after"] < before.sum() / 4, (after.sum(), before.sum())
    assert np.array_equal(r.faces, lattice.faces) and (r.vertex_face == -1).all()
    # Unmended, the refine is Loop subdivision of the lattice as it was, its control points fitted
    # (fit=False: of the lattice itself).
    plain = ecmaps.remesh(p, levels=1, untangle=False)
    corners = np.union1d(plain.corner_vertices, p.base_corners).tolist()
    diag = np.linalg.norm(p.vertices.max(0) - p.vertices.min(0))
    control = fitted(plain.vertices, plain.faces, plain.crease_edges, corners)
    X, Y = ecmaps._core.loop_subdivide(control, plain.faces, 1, True, plain.crease_edges, corners)
    assert np.abs(X - lattice.vertices).max() <= 1e-12 * diag and np.array_equal(Y, lattice.faces)
    X, _ = ecmaps._core.loop_subdivide(plain.vertices, plain.faces, 1, True, plain.crease_edges, corners)
    assert np.array_equal(X, ecmaps.remesh(p, levels=1, smooth="refine", untangle=False, fit=False).vertices)
    # Mended, it is the refinement of r.control's fitted points, r.control a remesh on the surface
    # at its parameter points.
    c = r.control
    assert np.array_equal(c.faces, plain.faces) and len(c.vertices) == len(plain.vertices)
    X, Y = ecmaps._core.loop_subdivide(fitted(c.vertices, c.faces, c.crease_edges, corners), c.faces, 1, True,
                                       c.crease_edges, corners)
    assert np.abs(X - r.vertices).max() <= 1e-12 * diag and np.array_equal(Y, r.faces)
    assert np.abs(p.to_surface(c.vertex_face, c.vertex_bary) - c.vertices).max() <= 1e-12 * diag
    assert not np.array_equal(c.vertices, plain.vertices)  # it moved


@pytest.mark.parametrize("smooth", ["none", "limit"])
def test_corners_moved_off_their_base_face_carry_values(cow, smooth):
    # A remesh face's corner moved off a base edge into the face across it
    # lies outside the face's own base face: per-corner values (UVs) must
    # still be read at that corner's own surface point. On cow some of them
    # lie past two of g's edges in g's unfolded plane (g's and the next
    # face's angles at a corner sum past pi): found in review, where such
    # points were taken to g's nearest point.
    p = cow
    r = ecmaps.remesh(p, levels=3, smooth=smooth)
    from ecmaps import api
    g, bary = api._corner_bary(p, r)
    f, w = r.vertex_face[r.faces], r.vertex_bary[r.faces]
    outside = (bary < 0).any(axis=2)
    assert outside.any() and ((bary < 0).sum(axis=2) == 2).any(), "the test wants corners past one and two edges"
    # Their parameter points, written in g (outside it) and taken back, are theirs.
    face, back = api._in_base(p, np.repeat(g, 3)[outside.ravel()], bary.reshape(-1, 3)[outside.ravel()])
    assert np.array_equal(face, f[outside])
    assert np.abs(back - w[outside]).max() < 1e-12
    # And values are read there: the corners' own surface points.
    diag = np.linalg.norm(p.vertices.max(0) - p.vertices.min(0))
    X = ecmaps.transfer_corners(p, r, p.vertices[p.faces])
    on_surface = p.to_surface(r.vertex_face, r.vertex_bary)[r.faces]
    assert np.abs(X - on_surface)[outside].max() < 1e-9 * diag


def farthest_from_surface(V, F, RV, RF, per_face=6, seed=7):
    """The largest distance from points of the remesh (per_face random
    points in each face; its corners lie on the surface) to the original (V, F),
    exact closest points over every triangle that could be closest: those
    whose bounding ball reaches within the distance to the nearest corner of
    the point's face (the corners lie on the surface). numpy only."""
    rng = np.random.default_rng(seed)
    w = rng.dirichlet(np.ones(3), size=(len(RF), per_face))
    P = np.einsum("fsk,fkj->fsj", w, RV[RF]).reshape(-1, 3)
    corner = np.repeat(RV[RF], per_face, axis=0).reshape(len(RF) * per_face, 3, 3)
    return farthest_to(P, np.sqrt(((corner - P[:, None, :]) ** 2).sum(2).min(1)), V, F)


def farthest_vertex(V, R):
    """The largest distance from the vertices V to the remesh R, exact (any
    remesh vertex bounds a vertex's distance to the remesh). numpy only."""
    reach = np.concatenate([np.sqrt(((c[:, None, :] - R.vertices[None]) ** 2).sum(2).min(1))
                            for c in np.array_split(V, max(1, len(V) // 256))])
    return farthest_to(V, reach, R.vertices, R.faces)


def farthest_to(P, reach, V, F):
    """The largest distance from the points P to the triangle mesh (V, F),
    given for each point a distance within which a point of the mesh lies:
    exact closest points over every triangle whose bounding ball reaches
    that far. numpy only."""
    diag = np.linalg.norm(V.max(0) - V.min(0))
    reach = reach * (1 + 1e-9) + 1e-9 * diag
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    mid = (A + B + C) / 3
    radius = np.sqrt(np.max([((X - mid) ** 2).sum(1) for X in (A, B, C)], axis=0))
    order = np.argsort(mid[:, 0], kind="stable")
    xs = mid[order, 0]
    worst = 0.0
    for chunk in np.array_split(np.arange(len(P)), max(1, len(P) // 4000)):
        pad = reach[chunk] + radius.max()
        lo = np.searchsorted(xs, P[chunk, 0] - pad, "left")
        hi = np.searchsorted(xs, P[chunk, 0] + pad, "right")
        point = np.repeat(chunk, hi - lo)
        tri = order[np.concatenate([np.arange(a, b) for a, b in zip(lo, hi)])]
        near = ((mid[tri] - P[point]) ** 2).sum(1) <= (reach[point] + radius[tri]) ** 2
        point, tri = point[near], tri[near]
        best = np.full(len(P), np.inf)
        np.minimum.at(best, point, closest_distances(P[point], A[tri], B[tri], C[tri]))
        worst = max(worst, float(np.sqrt(best[chunk].max())))
    return worst


def test_fit_is_nearer_the_surface():
    # mesh_with_border at 300 base faces and 3 levels: its even lattice
    # crosses the patch's one sharp crease (26 degrees) at an angle, and its
    # faces there cut under it, 0.059-0.069% of the diagonal away by
    # Blender's judge (docs/BENCHMARKS.md) before the fit, 0.029% after the
    # fit of one stage (no angle under 20 degrees). With the stages down to
    # 10 degrees and the samples near the corners, this judge's farthest
    # point is 0.019% of the diagonal (0.031% with the one stage) and the
    # farthest original vertex 0.012% (0.030%).
    V, F = load_shared("mesh_with_border")
    p = ecmaps.parameterize(V, F, target_faces=BASE_FACES)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    lattice = ecmaps.remesh(p, levels=3, untangle=False)
    unfitted = ecmaps.remesh(p, levels=3, fit=False, widen=False)
    r = ecmaps.remesh(p, levels=3, widen=False)
    # No folds to mend here: the mended remesh is the lattice, the fit alone moves.
    assert unfitted.folds["vertices_moved"] == r.folds["vertices_moved"] == 0
    assert np.array_equal(unfitted.vertices, lattice.vertices)
    before = farthest_from_surface(V, F, lattice.vertices, lattice.faces) / diag
    after = farthest_from_surface(V, F, r.vertices, r.faces) / diag
    assert before > 5e-4, "the test needs a remesh far from the crease"
    assert r.folds["vertices_fitted"] > 0 and unfitted.folds["vertices_fitted"] == 0
    assert after < 0.4 * before and after < 2.5e-4, (before, after)
    assert farthest_vertex(V, r) / diag < 2e-4
    # No angle under the last stage's 10 degrees, or under the lattice's
    # smallest, where the fit moved.
    moved = np.abs(r.vertices - lattice.vertices).max(axis=1) > 0
    touched = moved[r.faces].any(axis=1)
    floor = min(smallest_angles(lattice.vertices, lattice.faces).min(), 10.0)
    assert smallest_angles(r.vertices, r.faces)[touched].min() >= floor - 1e-9
    # The floor was 20 degrees before the stages: what goes below it stays
    # rare (33 of 19,200 faces under 15 degrees, none of the lattice's) and the
    # remesh's shape as it was (mean smallest angle 46.8 against 47.2).
    before_angles, after_angles = smallest_angles(lattice.vertices, lattice.faces), smallest_angles(r.vertices, r.faces)
    assert (after_angles < 15).sum() <= max((before_angles < 15).sum(), 0.005 * len(r.faces))
    assert after_angles.mean() >= before_angles.mean() - 1.0
    # Nothing folds, on the surface at the parameter points, the same faces.
    assert not folds(V, F, r.vertices, r.faces).any()
    assert np.array_equal(r.faces, lattice.faces)
    assert np.abs(p.to_surface(r.vertex_face, r.vertex_bary) - r.vertices).max() <= 1e-12 * diag
    # Base vertices stay.
    base = (lattice.vertex_bary > 0).sum(axis=1) == 1
    assert np.array_equal(r.vertices[base], lattice.vertices[base])


def test_fit_brings_the_original_nearer():
    # The other direction of the Hausdorff distance: the original's vertices
    # to the remesh, which samples on the remesh do not see. knot1 at 300
    # base faces and 3 levels: its farthest original vertex is 0.232% of the
    # diagonal from the mended remesh; fitting by the remesh's samples alone
    # left it at 0.233%, the fit with the original's vertices hosted by
    # remesh faces brought it to 0.199%, and to 0.168% since it takes the
    # faces beyond 0.6 of the largest error in up to 8 rounds (exact
    # distances, numpy); 0.171% since its stages go down to 10 degrees
    # (here, unwidened; widened as by default, 0.170 against 0.169%).
    V, F = load_shared("knot1")
    p = ecmaps.parameterize(V, F, target_faces=BASE_FACES)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    unfitted = ecmaps.remesh(p, levels=3, fit=False, widen=False)
    r = ecmaps.remesh(p, levels=3, widen=False)
    before, after = farthest_vertex(V, unfitted) / diag, farthest_vertex(V, r) / diag
    assert after < 0.93 * before, (before, after)
    # And the remesh's own distance to the original is no larger for it on
    # knot1 (measured, not a guarantee: a move may let a face's samples come
    # farther while its hosted vertices come nearer).
    assert farthest_from_surface(V, F, r.vertices, r.faces) <= farthest_from_surface(
        V, F, unfitted.vertices, unfitted.faces) * (1 + 1e-9)
    assert not folds(V, F, r.vertices, r.faces).any()


def test_fit_ignores_unreferenced_vertices():
    # Vertices no face uses are not the surface (parameterize ignores them,
    # and one may be anywhere, or NaN): the fit must not pull the remesh
    # toward them, nor stop at them.
    V, F = load_shared("mesh_with_border")
    diag = np.linalg.norm(V.max(0) - V.min(0))
    stray = np.vstack([V, [V.max(0) + diag, [np.nan, 0, 0]]])
    r = ecmaps.remesh(ecmaps.parameterize(V, F, target_faces=BASE_FACES), levels=3)
    s = ecmaps.remesh(ecmaps.parameterize(stray, F, target_faces=BASE_FACES), levels=3)
    assert r.folds["vertices_fitted"] > 0
    assert r.folds == s.folds
    assert np.array_equal(r.vertices, s.vertices) and np.array_equal(r.faces, s.faces)


def smallest_angles(V, F):
    """Each face's smallest angle, in degrees."""
    out = []
    for k in range(3):
        u, w = V[F[:, (k + 1) % 3]] - V[F[:, k]], V[F[:, (k + 2) % 3]] - V[F[:, k]]
        out.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), (u * w).sum(1))))
    return np.min(out, axis=0)


@pytest.mark.parametrize("smooth", ["none", "limit"])
def test_widen_thin_faces(cow, smooth):
    # Cow's 300-face base has caps and needles beside a saddle (angles of
    # 140-165 degrees, or under 10), and a lattice takes its base face's
    # shape: 5.2% of its remesh faces had an angle under 10 degrees at 3
    # levels (3.3% widened; Loop limit 4.1%, 3.3%). Widened, fewer are thin,
    # none of them newly folds (the test's own judge), the vertices stay on
    # the surface at their parameter points, and the remesh comes no
    # farther from the original.
    p = cow
    V, F = p.vertices, p.faces
    plain = ecmaps.remesh(p, levels=3, smooth=smooth, widen=False)
    r = ecmaps.remesh(p, levels=3, smooth=smooth)
    assert r.folds["vertices_widened"] > 0 and plain.folds["vertices_widened"] == 0
    thin, thin_before = (smallest_angles(x.vertices, x.faces) < 10 for x in (r, plain))
    assert thin.sum() < 0.8 * thin_before.sum(), (thin.sum(), thin_before.sum())
    on = smooth == "none"
    assert folds(V, F, r.vertices, r.faces, on_surface=on).sum() <= folds(V, F, plain.vertices, plain.faces,
                                                                           on_surface=on).sum()
    if on:
        assert np.abs(p.to_surface(r.vertex_face, r.vertex_bary) - r.vertices).max() < 1e-9
        # Both ways (the original's vertices to it, its samples to the
        # original): a face may come as far as half the largest distance
        # (untangle.h), so the samples alone may come farther.
        far, far_before = (max(farthest_vertex(V, x), farthest_from_surface(V, F, x.vertices, x.faces))
                           for x in (r, plain))
        assert far <= far_before * (1 + 1e-9), (far, far_before)

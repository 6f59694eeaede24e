"""relax (relax.h): base vertices moved within their z^a charts, and base
edges flipped where the other diagonal's faces are better shaped. The base's
triangles get better, the map stays a valid orientation-keeping map with the
same topology, and feature / boundary vertices and edges stay where they are,
all judged from the arrays. (That the remesh of a relaxed map lies on the
original surface is test_remesh's brute-force test: relax is on by default.)"""
import numpy as np
import pytest

import ecmaps
from conftest import SHARED
from invariants import check_valid_map, fold_report, orientation_report, smallest_angles, topology


@pytest.fixture(scope="module")
def pairs(shared_meshes):
    out = {}
    for name in ("cow", "elephant", "fandisk", "blobby_3cc"):
        V, F = shared_meshes[name]
        kw = dict(target_faces=300, feature_angle=SHARED[name][1])
        out[name] = (ecmaps.parameterize(V, F, relax=0, **kw), ecmaps.parameterize(V, F, **kw))
    return out


def _edges(F):
    return set(map(tuple, np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1).tolist()))


def _same_but_flips(still, relaxed):
    """The relaxed base's connectivity is the unrelaxed one's but for its flips:
    faces unchanged in number, at most one edge gone per flip (none without a
    flip: a flip never undoes another, which would lose the gain it needs),
    and every edge gone one that no constraint (feature, boundary) holds."""
    assert len(still.base_faces) == len(relaxed.base_faces)
    gone = _edges(still.base_faces) - _edges(relaxed.base_faces)
    flips = relaxed.stats["relax_flips"]
    assert len(gone) <= flips and (len(gone) > 0) == (flips > 0), (len(gone), flips)
    kept = set(map(tuple, np.sort(still.base_constraint_edges, axis=1).tolist())) if len(still.base_constraint_edges) else set()
    assert not gone & kept
    return gone


@pytest.mark.parametrize("name", ["cow", "elephant", "fandisk", "blobby_3cc"])
def test_relax_improves_the_base_and_keeps_the_map(pairs, name):
    still, relaxed = pairs[name]
    assert relaxed.stats["relax_moves"] > 0 and still.stats["relax_moves"] == 0
    # The same connectivity but for the flips, better angles.
    _same_but_flips(still, relaxed)
    a0 = smallest_angles(still.base_vertices, still.base_faces)
    a1 = smallest_angles(relaxed.base_vertices, relaxed.base_faces)
    assert a1.mean() > a0.mean() + 0.5, (a0.mean(), a1.mean())
    check_valid_map(relaxed)
    o = orientation_report(relaxed)
    assert o["inverted"] == 0 and o["degenerate"] == 0, o
    assert topology(relaxed.base_vertices, relaxed.base_faces) == topology(relaxed.vertices, relaxed.faces)


def _angle_deficits(V, F):
    """2 pi minus the angles at each vertex, from the arrays."""
    total = np.zeros(len(V))
    for k in range(3):
        u, w = V[F[:, (k + 1) % 3]] - V[F[:, k]], V[F[:, (k + 2) % 3]] - V[F[:, k]]
        np.add.at(total, F[:, k], np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w)))
    return 2 * np.pi - total


@pytest.mark.parametrize("name", ["elephant", "cow"])
def test_relax_moves_saddles_leaves_tips_and_costs_no_fold_round(pairs, name):
    """Tips (an angle deficit over 1 radian) stay: moving them pulls the base
    off the extremity. Saddles, however large their excess, move (they were
    kept like tips until 2026-12-17: none of elephant's 33 moved). And every
    move is read as the final fold check reads the map, so relaxing never
    makes parameterize build again (elephant's relax once cost a round)."""
    still, relaxed = pairs[name]
    _same_but_flips(still, relaxed)
    deficit = _angle_deficits(still.base_vertices, still.base_faces)
    moved = np.linalg.norm(relaxed.base_vertices - still.base_vertices, axis=1) > 0
    assert not (moved & (deficit > 1.2)).any()  # 1.2: a neighbour's move may shift a deficit a little
    assert (moved & (deficit < -1.0)).sum() >= 3, (name, (deficit < -1.0).sum())
    assert relaxed.stats["fold_rounds"] == still.stats["fold_rounds"]
    assert relaxed.stats["inverted_images"] == 0


@pytest.mark.parametrize("name", ["fandisk", "blobby_3cc"])
def test_relax_leaves_feature_and_boundary_vertices(pairs, name):
    still, relaxed = pairs[name]
    moved = np.linalg.norm(relaxed.base_vertices - still.base_vertices, axis=1) > 0
    on_chain = relaxed.vertex_kind[np.maximum(relaxed.base_vertex_origin, 0)] > 0
    assert moved.any()
    assert not (moved & (still.base_vertex_origin >= 0) & on_chain).any()
    assert np.array_equal(np.sort(still.base_constraint_edges, axis=1), np.sort(relaxed.base_constraint_edges, axis=1))


def _caps(V, F, degrees=120):
    """Faces with an angle over `degrees`."""
    return int((180 - smallest_angles(V, F) - _middle_angles(V, F) > degrees).sum())


def _middle_angles(V, F):
    a = []
    for k in range(3):
        u, w = V[F[:, (k + 1) % 3]] - V[F[:, k]], V[F[:, (k + 2) % 3]] - V[F[:, k]]
        a.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))))
    return np.sort(np.array(a), axis=0)[1]


@pytest.mark.parametrize("name", ["fandisk", "blobby_3cc"])
def test_relax_flips_caps_and_keeps_the_map_exact(pairs, name):
    """A cap (an angle of 120-165 degrees beside a short edge) is a gap in a
    vertex's ring that no move mends; flipping its long edge does (fandisk's
    one Loop-limit remesh fold sat in a 9 / 150 / 22 degree cap until
    2026-12-17). Each flip is checked as the final map is read: the exact
    fold check finds nothing, and no fold round is added."""
    still, relaxed = pairs[name]
    assert relaxed.stats["relax_flips"] > 0, relaxed.stats["relax_flips"]
    gone = _same_but_flips(still, relaxed)
    assert gone
    assert _caps(relaxed.base_vertices, relaxed.base_faces) < _caps(still.base_vertices, still.base_faces)
    assert relaxed.stats["inverted_images"] == 0 and relaxed.stats["fold_rounds"] == still.stats["fold_rounds"]
    assert fold_report(relaxed)["folded"] == []
    check_valid_map(relaxed)


def test_relax_is_an_option(shared_meshes):
    V, F = shared_meshes["knot1"]
    with pytest.raises(ValueError):
        ecmaps.parameterize(V, F, target_faces=300, relax=-1)
    # The baseline scheme stays MAPS's own by default: no base vertex is moved off an original vertex.
    p = ecmaps.parameterize(V, F, target_faces=300, scheme="vertex_removal")
    assert p.stats["relax_moves"] == 0 and (p.base_vertex_origin >= 0).all()


def test_on_a_plane_relaxation_keeps_every_point_where_it_is():
    """On a flat square every chart is a similarity on each face, so the map
    must put each original vertex exactly where it is: the base point of each
    (its barycentrics on its base face) is the vertex itself, before and after
    relaxation moves the base vertices and flips base edges."""
    rng = np.random.default_rng(7)
    n = 20
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    inner = (V[:, 0] > 0) & (V[:, 0] < 1) & (V[:, 1] > 0) & (V[:, 1] < 1)
    V[inner, :2] += rng.uniform(-0.3, 0.3, (inner.sum(), 2)) / n
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    F = np.concatenate([np.stack([idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()], 1),
                        np.stack([idx[:-1, :-1].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()], 1)]).astype(np.int32)
    for relax in (0, 3):
        p = ecmaps.parameterize(V, F, target_faces=40, relax=relax)
        assert (p.stats["relax_moves"] > 0) == (relax > 0)
        assert (p.stats["relax_flips"] > 0) == (relax > 0)  # a flip's flat layout is exact on a plane too
        B = np.einsum("ki,kij->kj", p.vertex_bary, p.base_vertices[p.base_faces[p.vertex_face]])
        assert np.abs(B - V).max() < 1e-9, (relax, np.abs(B - V).max())

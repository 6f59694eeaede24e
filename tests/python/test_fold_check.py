"""The exact check of the map (fold_check.h): every original triangle's image
laid out where the map is read, its orientation taken there. The core's count
(stats["inverted_images"]) must be what tests/python/invariants.fold_report,
written apart from it, finds; a planted fold must be found by both; and the
meshes that are fold-free today must stay so."""
import numpy as np
import pytest

import ecmaps
from ecmaps import _core
from conftest import SHARED, torus
from invariants import fold_report

RATIOS = (0.01, 0.02, 0.05)


@pytest.fixture(scope="module")
def maps(shared_meshes):
    return {(n, r): ecmaps.parameterize(*shared_meshes[n], ratio=r, feature_angle=SHARED[n][1])
            for n in SHARED for r in RATIOS}


def core_check(p, vertex_face=None, vertex_bary=None):
    vf = np.ascontiguousarray(p.vertex_face if vertex_face is None else vertex_face, dtype=np.int32)
    vb = np.ascontiguousarray(p.vertex_bary if vertex_bary is None else vertex_bary, dtype=np.float64)
    return _core.fold_check(p.vertices, p.faces, p.base_vertices, p.base_faces, vf, vb)


@pytest.mark.parametrize("name", list(SHARED))
def test_core_count_is_the_independent_count(maps, name):
    for r in RATIOS:
        p = maps[name, r]
        mine = fold_report(p)
        assert p.stats["inverted_images"] == len(p.stats["fold_check"]["folded_faces"])
        assert sorted(p.stats["fold_check"]["folded_faces"]) == mine["folded"], (name, r)
        assert p.stats["unplaced_images"] == mine["unreached"], (name, r)
        assert abs(p.stats["fold_check"]["worst"] - mine["worst"]) < 1e-9
        # Every triangle is laid out one of the ways, and most leave no base face.
        fc = p.stats["fold_check"]
        assert fc["in_one_face"] + fc["around_vertex"] + fc["across_faces"] + fc["unreached"] == len(p.faces)


@pytest.mark.parametrize("name", ["fandisk", "knot1", "mesh_with_border", "blobby_3cc"])
def test_fold_free_meshes_stay_fold_free(maps, name):
    """elephant (1 fold at 5%) and cow (4 at 1, 2 and 5%) are not fold-free yet (#15)."""
    for r in RATIOS:
        assert maps[name, r].stats["inverted_images"] == 0, (name, r, maps[name, r].stats["fold_check"])


def test_identity_map_has_no_fold():
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=len(F))
    fc = core_check(p)
    assert fc["folded"] == 0 and fc["in_one_face"] == len(F)


def _swap_one_corner_pair(p, kind):
    """A copy of the map with two corners of one original triangle trading
    images: that triangle's image turns over. kind: 'one_face' for a triangle
    inside one base face, 'around' for one whose corners lie in different faces."""
    vf, vb = p.vertex_face.copy(), p.vertex_bary.copy()
    F = p.faces
    inside = (vb > 1e-9).all(axis=1)  # corners strictly inside their face
    same = (vf[F[:, 0]] == vf[F[:, 1]]) & (vf[F[:, 1]] == vf[F[:, 2]])
    if kind == "one_face":
        pick = np.flatnonzero(same & inside[F].all(axis=1))
    else:
        pick = np.flatnonzero(~same & inside[F].all(axis=1))
    # Only a triangle that reads clearly positive can be turned clearly negative.
    f = int(pick[len(pick) // 2])
    a, b = F[f, 0], F[f, 1]
    vf[a], vf[b] = vf[b], vf[a]
    vb[[a, b]] = vb[[b, a]]
    return f, vf, vb


@pytest.mark.parametrize("kind", ["one_face", "around"])
def test_a_planted_fold_is_found_by_both(maps, kind):
    p = maps["fandisk", 0.05]
    assert core_check(p)["folded"] == 0
    f, vf, vb = _swap_one_corner_pair(p, kind)

    class Edited:
        pass

    q = Edited()
    q.base_vertices, q.base_faces, q.faces = p.base_vertices, p.base_faces, p.faces
    q.vertex_face, q.vertex_bary = vf, vb
    mine = fold_report(q)
    core = core_check(p, vf, vb)
    assert f in core["folded_faces"] and f in mine["folded"], (f, core["folded_faces"], mine["folded"])
    assert sorted(core["folded_faces"]) == mine["folded"]

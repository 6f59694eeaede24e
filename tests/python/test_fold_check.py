"""The exact check of the map (fold_check.h): every original triangle's image
laid out where the map is read, its orientation taken there. The core's count
(stats["inverted_images"]) must be what tests/python/invariants.fold_report,
written apart from it, finds; a planted fold must be found by both; and every
shared mesh must be fold-free by that independent count."""
import numpy as np
import pytest

import ecmaps
from ecmaps import _core
from conftest import SHARED, load_shared, torus
from invariants import fold_report

RATIOS = (0.01, 0.02, 0.05)


@pytest.fixture(scope="module")
def maps(shared_meshes):
    return {(n, r): ecmaps.parameterize(*shared_meshes[n], ratio=r, feature_angle=SHARED[n][1])
            for n in SHARED for r in RATIOS}


@pytest.fixture(scope="module")
def reports(maps):
    """The independent count of each map (slow in Python: computed once)."""
    return {key: fold_report(p) for key, p in maps.items()}


def core_check(p, vertex_face=None, vertex_bary=None):
    vf = np.ascontiguousarray(p.vertex_face if vertex_face is None else vertex_face, dtype=np.int32)
    vb = np.ascontiguousarray(p.vertex_bary if vertex_bary is None else vertex_bary, dtype=np.float64)
    return _core.fold_check(p.vertices, p.faces, p.base_vertices, p.base_faces, vf, vb)


@pytest.mark.parametrize("name", list(SHARED))
def test_core_count_is_the_independent_count(maps, reports, name):
    for r in RATIOS:
        p = maps[name, r]
        mine = reports[name, r]
        assert p.stats["inverted_images"] == len(p.stats["fold_check"]["folded_faces"])
        assert sorted(p.stats["fold_check"]["folded_faces"]) == mine["folded"], (name, r)
        assert p.stats["unplaced_images"] == mine["unreached"], (name, r)
        assert abs(p.stats["fold_check"]["worst"] - mine["worst"]) < 1e-9
        # Every triangle is laid out one of the ways, and most leave no base face.
        fc = p.stats["fold_check"]
        assert fc["in_one_face"] + fc["around_vertex"] + fc["across_faces"] + fc["unreached"] == len(p.faces)


@pytest.mark.parametrize("name", list(SHARED))
def test_every_shared_mesh_is_fold_free(maps, reports, name):
    """By the independent check: 0 folded images at 1, 2 and 5% (cow had 4 at
    each, elephant 1 at 5%, before the rounds of the exact check, #15)."""
    for r in RATIOS:
        p = maps[name, r]
        assert reports[name, r]["folded"] == [], (name, r, p.stats["fold_check"])
        assert p.stats["inverted_images"] == 0


def test_folds_found_at_the_end_are_built_again_with_the_exact_check():
    """cow folds without the exact check at every change (4 images at 1%):
    the rounds of parameterize.cpp build it again with that check, and the
    stats say so."""
    p = ecmaps.parameterize(*load_shared("cow"), ratio=0.01)
    assert p.stats["fold_rounds"] >= 1 and p.stats["watched_faces"] > 0
    assert p.stats["exact_refusals"] > 0 and p.stats["inverted_images"] == 0


def test_a_fold_free_mesh_is_built_once(maps):
    p = maps["knot1", 0.05]
    assert p.stats["fold_rounds"] == 0 and p.stats["watched_faces"] == 0 and p.stats["exact_refusals"] == 0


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

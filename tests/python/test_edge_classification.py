"""Edge classification (paper §2.4), the area test (§3) and the base edge
curves on the shared meshes, checked from the arrays."""
import numpy as np
import pytest

import ecmaps
from conftest import SHARED


@pytest.fixture(scope="module")
def maps(shared_meshes):
    return {n: ecmaps.parameterize(*shared_meshes[n], ratio=SHARED[n][0][-1], feature_angle=SHARED[n][1])
            for n in SHARED}


def base_edge_set(BF):
    return {tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))) for t in BF for k in range(3)}


@pytest.mark.parametrize("name", list(SHARED))
def test_every_edge_has_a_valid_cross_sequence(maps, name):
    p = maps[name]
    c = p.classification
    print(name, c["cases"], "equal division off by %.1e mean, %.1e max (x diagonal)"
          % (c["division_deviation_mean"], c["division_deviation_max"]))
    edges, cases, start, faces = p._inverse_map().sequences()
    assert sum(c["cases"].values()) == len(edges) == c["edges"]
    assert c["cases"]["failed"] <= 0.001 * len(edges)
    BF = p.base_faces
    for e in range(len(edges)):
        seq = faces[start[e]:start[e + 1]]
        if cases[e] == 6:  # failed
            continue
        i, j = edges[e]
        # The sequence starts at i's face and ends at j's (or a face around the base vertex it sits on).
        for v, f in ((i, seq[0]), (j, seq[-1])):
            held = set(BF[p.vertex_face[v]][p.vertex_bary[v] > 0])
            assert held <= set(BF[f]), (name, e, v)
        for a, b in zip(seq[:-1], seq[1:]):  # consecutive faces share a base edge
            assert len(set(BF[a]) & set(BF[b])) == 2


@pytest.mark.parametrize("name", list(SHARED))
def test_area_test_against_exact_location(maps, name):
    c = maps[name].classification
    a, b = c["area_test"], c["backmap"]
    new = a["new_base_vertices"]
    print("%s: the area test places %d of %d new base vertices; %d (%.1f%%) where exact location does "
          "(%d of them located inside an image, %d in a gap at the nearest image)"
          % (name, a["found"], new, a["agree"], 100 * a["agree"] / max(new, 1), b["located"], b["nearest"]))
    assert a["agree"] + a["disagree"] == a["found"] <= new
    assert b["located"] + b["nearest"] + b["anywhere"] == new
    # The two agree on 99% of the new base vertices; what exact location found
    # only in a gap between images is among the rest.
    assert a["agree"] >= 0.99 * new
    assert b["nearest"] + b["anywhere"] <= 0.01 * new


def test_area_test_claims_match_exact_faces(maps):
    """Agreement is judged from the arrays too: the face the area test claims
    holds the exact point in its closure."""
    p = maps["fandisk"]
    claimed, F = p._inverse_map().area_test_faces(), p.faces
    new = np.where(p.base_vertex_origin < 0)[0]
    for j in new:
        support = set(F[p.base_vertex_face[j]][p.base_vertex_bary[j] > 0])
        assert support <= set(F[claimed[j]]), j


@pytest.mark.parametrize("name", list(SHARED))
def test_curves_join_back_mapped_base_vertices_along_base_edges(maps, name):
    p = maps[name]
    lines, ends = p.base_edge_curves(), p.base_edge_curve_ends
    assert {tuple(sorted(e)) for e in ends.tolist()} == base_edge_set(p.base_faces)
    assert len(lines) == len(ends)
    bpos = np.einsum("ki,kij->kj", p.base_vertex_bary, p.vertices[p.faces[p.base_vertex_face]])
    for line, (u, v) in zip(lines, ends):
        assert np.array_equal(line[0], bpos[u]) and np.array_equal(line[-1], bpos[v])


def _segments_by_face(p):
    """Each curve segment as (curve, original face, 2D ends in that face's barycentrics)."""
    _, _, via, edges = p._curves()
    F = p.faces
    faces_of_edge = {}
    for f, t in enumerate(F):
        for k in range(3):
            faces_of_edge.setdefault(tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))), []).append(f)

    def bary_in(face, edge, t):
        a, b = edges[edge]
        w = np.zeros(3)
        tri = list(F[face])
        w[tri.index(a)], w[tri.index(b)] = 1 - t, t
        return w[1:]

    out = []
    for c, (e_ids, ts) in enumerate(via):
        for k in range(1, len(e_ids) - 2):  # interior segments: between two cross points
            e1, e2 = int(e_ids[k]), int(e_ids[k + 1])
            common = set(faces_of_edge[tuple(edges[e1])]) & set(faces_of_edge[tuple(edges[e2])])
            for f in common:
                out.append((c, f, bary_in(f, e1, ts[k]), bary_in(f, e2, ts[k + 1])))
    return out


def _cross(p1, p2, q1, q2):
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    return d1 * d2 < -1e-18 and d3 * d4 < -1e-18  # a proper crossing, not a touch


@pytest.mark.parametrize("name", list(SHARED))
def test_curves_do_not_cross(maps, name):
    p = maps[name]
    by_face = {}
    for c, f, a, b in _segments_by_face(p):
        by_face.setdefault(f, []).append((c, a, b))
    crossings = 0
    for segs in by_face.values():
        for x in range(len(segs)):
            for y in range(x + 1, len(segs)):
                if segs[x][0] != segs[y][0] and _cross(segs[x][1], segs[x][2], segs[y][1], segs[y][2]):
                    crossings += 1
    print(name, "curve crossings inside original faces:", crossings)
    assert crossings == 0

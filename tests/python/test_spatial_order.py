"""Above 65,536 vertices the hierarchy works on the mesh renumbered along a
Morton curve (locality.h) and maps every result back. The caller's numbering
must then not matter: the same mesh with its vertices numbered another way
gives the same base, and every original vertex the same image, in its own ids."""
import numpy as np

import ecmaps
from ecmaps import _core
from conftest import load_shared
from invariants import check_valid_map, orientation_report


def test_vertex_numbering_does_not_change_the_result():
    V0, F0 = load_shared("fandisk")
    V, F = _core.loop_subdivide(V0, F0.astype(np.int32), 2)
    assert len(V) > 1 << 16
    a = ecmaps.parameterize(V, F, target_faces=800)
    perm = np.random.default_rng(7).permutation(len(V))  # new id -> old id
    inv = np.empty_like(perm)
    inv[perm] = np.arange(len(perm))
    b = ecmaps.parameterize(V[perm], inv[F].astype(np.int32), target_faces=800)
    for p in (a, b):
        check_valid_map(p)
        assert orientation_report(p)["inverted"] == 0
    # The same base, its vertices listed in each caller's order.
    assert len(a.base_faces) == len(b.base_faces)
    assert np.array_equal(np.unique(a.base_vertices, axis=0), np.unique(b.base_vertices, axis=0))
    # Kept original vertices name the caller's ids: b's origins are a's, renumbered.
    oa, ob = a.base_vertex_origin, b.base_vertex_origin
    assert sorted(oa[oa >= 0]) == sorted(perm[ob[ob >= 0]])
    assert np.allclose(b.base_vertices[ob >= 0], V[perm[ob[ob >= 0]]], atol=0)
    # Every original vertex's image point on the base, in space.
    def images(p):
        return np.einsum("ik,ikj->ij", p.vertex_bary, p.base_vertices[p.base_faces[p.vertex_face]])
    assert np.allclose(images(a)[perm], images(b), rtol=0, atol=1e-12 * np.ptp(V, axis=0).max())

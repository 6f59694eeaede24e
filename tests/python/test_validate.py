"""Each defect class of the validation stage, through the API: the message names
the defect, its count and the first offending indices; the input is untouched."""
import numpy as np
import pytest

import ecmaps
from conftest import octahedron, torus


def expect(V, F, *words, **kw):
    V0, F0 = np.array(V, copy=True), np.array(F, copy=True)
    with pytest.raises(ecmaps.InvalidMeshError) as e:
        ecmaps.parameterize(V, F, target_faces=4, **kw)
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)
    assert np.asarray(V).tobytes() == V0.tobytes() and np.asarray(F).tobytes() == F0.tobytes()
    return msg


def test_invalid_mesh_error_is_a_value_error():
    assert issubclass(ecmaps.InvalidMeshError, ValueError)


def test_empty_mesh():
    expect(np.zeros((0, 3)), np.zeros((0, 3), np.int32), "empty mesh")


def test_out_of_range_index():
    V, F = octahedron()
    F = F.copy()
    F[3, 1] = 17
    expect(V, F, "out-of-range index", "1 face refers to missing vertices", "first: 3")


def test_negative_and_huge_indices_in_int64():
    V, F = octahedron()
    F = F.astype(np.int64)
    F[2, 0] = -1
    F[5, 2] = 2**40
    expect(V, F, "out-of-range index", "2 faces refer to missing vertices", "first: 2, 5")


def test_nan_and_inf_coordinates():
    V, F = octahedron()
    V = V.copy()
    V[4, 1] = np.nan
    V[1, 0] = np.inf
    expect(V, F, "NaN/Inf coordinate", "2 vertices", "first: 1, 4")


@pytest.mark.parametrize("scale", [1e80, 1e-80])
def test_a_size_the_arithmetic_cannot_hold_is_named(scale):
    """At 1e80 nothing collapsed (the collapse error, a 4th power of the size,
    overflowed) and the warning blamed the collapse rules; at 1e-80 every face
    read as degenerate."""
    V, F = torus()
    expect(V * scale, F, "coordinate scale: the bounding box diagonal is", "outside the 1e-60 to 1e+60")


@pytest.mark.parametrize("scale", [1e55, 1e-55])
def test_sizes_far_from_one_still_work(scale):
    V, F = torus()
    p = ecmaps.parameterize(V * scale, F, target_faces=60)
    assert p.stats["target_reached"] and p.stats["inverted_images"] == 0


def test_degenerate_faces_repeated_index_and_zero_area():
    V, F = octahedron()
    V = np.vstack([V, [[2, 0, 0], [3, 0, 0], [4, 0, 0]]])
    F = np.vstack([F, [[0, 0, 1]], [[6, 7, 8]]]).astype(np.int32)
    expect(V, F, "degenerate face", "2 faces", "first: 8, 9")


def test_duplicate_faces_in_either_orientation():
    V, F = octahedron()
    F = np.vstack([F, F[2][::-1], F[5]]).astype(np.int32)
    expect(V, F, "duplicate face", "2 faces", "first: 8, 9")


def test_non_manifold_edge():
    V, F = octahedron()
    V = np.vstack([V, [[0.3, 0.3, 3.0]]])
    F = np.vstack([F, [[0, 2, 6]]]).astype(np.int32)  # a third face on edge (0, 2)
    expect(V, F, "non-manifold edge", "1 edge is shared by more than two faces", "(0, 2)")


def test_inconsistent_orientation():
    V, F = octahedron()
    F = F.copy()
    F[1] = F[1][::-1]
    expect(V, F, "inconsistent orientation", "edges")


def test_non_manifold_vertex_two_cones_touching():
    V1, F1 = octahedron()
    V2 = V1 + [2.0, 0, 0]  # shares the vertex at (1, 0, 0) with the first
    V = np.vstack([V1, V2[[0, 2, 3, 4, 5]]])
    remap = np.array([1, 6, 7, 8, 9, 10])  # second octahedron: its vertex 1 is our vertex 0
    remap[0] = 11
    V = np.vstack([V, V2[[0]]])
    F2 = remap[F1]
    F2[F1 == 1] = 0
    F = np.vstack([F1, F2]).astype(np.int32)
    expect(V, F, "non-manifold vertex", "1 vertex joins separate fans of faces", "first: 0")


def test_bad_shapes_and_dtypes():
    V, F = octahedron()
    expect(V[:, :2], F, "bad vertex array")
    expect(V, F[:, :2], "bad face array")
    expect(V, F.astype(np.float64) + 0.5, "bad face array")
    expect(V.astype(np.complex128), F, "bad vertex array")


def test_feature_edge_that_is_not_an_edge():
    V, F = octahedron()
    expect(V, F, "invalid feature edge", "(0, 1)", feature_edges=[[0, 1]])


def test_unreferenced_vertices_are_ignored_and_counted():
    V, F = torus()
    V = np.vstack([V, [[9, 9, 9], [np.nan, 0, 0]]])  # an isolated vertex may even be NaN
    p = ecmaps.parameterize(V, F, target_faces=60)
    assert p.stats["unreferenced_vertices"] == 2
    assert (p.vertex_face[-2:] == -1).all()
    assert (p.vertex_face[:-2] >= 0).all()


def test_defects_lists_every_offending_element_of_every_class():
    V, F = octahedron()
    V = np.vstack([V, [[0.3, 0.3, 3.0]], [[0.1, 0.2, 0.3]]])
    F = np.vstack([F, [[0, 2, 6]], F[3], [[7, 7, 1]]]).astype(np.int32)  # a fin, a repeat, a degenerate face
    found = {d["name"]: d for d in ecmaps.defects(V, F)}
    assert found["degenerate face"]["elements"] == "faces" and found["degenerate face"]["indices"].tolist() == [10]
    assert found["duplicate face"]["indices"].tolist() == [9]
    edges = found["non-manifold edge"]["indices"]
    # The fin's edge, and the repeated face's three edges (each now has three faces).
    t = sorted(F[3].tolist())
    expected = {(0, 2), (t[0], t[1]), (t[1], t[2]), (t[0], t[2])}
    assert found["non-manifold edge"]["elements"] == "edges" and {tuple(e) for e in edges.tolist()} == expected
    # Each class is also what parameterize() names first, one at a time.
    with pytest.raises(ecmaps.InvalidMeshError, match="^degenerate face"):
        ecmaps.parameterize(V, F, target_faces=4)
    assert ecmaps.defects(*octahedron()) == []


def test_defects_stop_at_out_of_range_indices():
    V, F = octahedron()
    F = np.vstack([F, [[0, 1, 99]]]).astype(np.int32)
    d = ecmaps.defects(V, F)
    assert [x["name"] for x in d] == ["out-of-range index"] and d[0]["indices"].tolist() == [8]

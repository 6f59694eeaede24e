"""The six shared meshes at 1-5% targets: target, topology, a valid map, image
orientation, features on base edges, determinism. Every invariant is computed
here from the arrays, never read from the core's stats."""
import math

import numpy as np
import pytest

import ecmaps
import invariants as inv
from conftest import SHARED

CASES = [(name, ratio) for name, (ratios, _) in SHARED.items() for ratio in ratios]


def dihedral_features(V, F, angle):
    """Edges whose face normals differ by more than angle degrees (independent of the core)."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    faces_of = {}
    for f, t in enumerate(F):
        for k in range(3):
            e = tuple(sorted((int(t[k]), int(t[(k + 1) % 3]))))
            faces_of.setdefault(e, []).append(f)
    cos = math.cos(math.radians(angle))
    return [e for e, fs in faces_of.items() if len(fs) == 2 and n[fs[0]] @ n[fs[1]] < cos]


def boundary_vertices(F):
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(e, axis=0, return_counts=True)
    return np.unique(uniq[counts == 1])


@pytest.fixture(scope="module")
def results(shared_meshes):
    out = {}
    for name, ratio in CASES:
        V, F = shared_meshes[name]
        angle = SHARED[name][1]
        out[name, ratio] = ecmaps.parameterize(V, F, ratio=ratio, feature_angle=angle)
    return out


@pytest.mark.parametrize("name,ratio", CASES)
def test_target_reached_within_5_percent(results, shared_meshes, name, ratio):
    p = results[name, ratio]
    target = round(ratio * len(shared_meshes[name][1]))
    assert len(p.base_faces) <= target
    assert len(p.base_faces) >= 0.95 * target - 1, (len(p.base_faces), target)


@pytest.mark.parametrize("name,ratio", CASES)
def test_topology_preserved(results, shared_meshes, name, ratio):
    V, F = shared_meshes[name]
    p = results[name, ratio]
    assert inv.topology(p.base_vertices, p.base_faces) == inv.topology(V, F)


@pytest.mark.parametrize("name,ratio", CASES)
def test_every_vertex_mapped_validly(results, name, ratio):
    inv.check_valid_map(results[name, ratio])


@pytest.mark.parametrize("name,ratio", CASES)
def test_images_keep_orientation(results, name, ratio):
    report = inv.orientation_report(results[name, ratio])
    print(name, ratio, report)
    assert report["inverted"] == 0, report
    assert report["degenerate"] == 0, report
    assert report["unplaced"] == 0, report


@pytest.mark.parametrize("name,ratio", CASES)
def test_feature_and_boundary_vertices_on_base_edges(results, shared_meshes, name, ratio):
    V, F = shared_meshes[name]
    p = results[name, ratio]
    angle = SHARED[name][1]
    chain = set(boundary_vertices(F).tolist())
    if angle is not None:
        chain |= {v for e in dihedral_features(V, F, angle) for v in e}
    if not chain:  # closed and featureless: nothing to constrain
        assert len(p.base_constraint_edges) == 0
        return
    chain = np.array(sorted(chain))
    assert inv.feature_vertices_off_base_edges(p, chain) == 0


def test_fandisk_has_features_and_they_survive(results, shared_meshes):
    V, F = shared_meshes["fandisk"]
    edges = dihedral_features(V, F, 40.0)
    assert len(edges) > 500  # fandisk's sharp lines are really found
    p = results["fandisk", 0.01]
    assert p.stats["feature_edges"] == len(edges)
    assert len(p.base_constraint_edges) > 0


@pytest.mark.parametrize("name", ["fandisk", "blobby_3cc"])
def test_deterministic(shared_meshes, name):
    V, F = shared_meshes[name]
    angle = SHARED[name][1]
    a = ecmaps.parameterize(V, F, ratio=0.02, feature_angle=angle)
    b = ecmaps.parameterize(V, F, ratio=0.02, feature_angle=angle)
    for field in ("base_vertices", "base_faces", "vertex_face", "vertex_bary", "base_vertex_origin"):
        assert getattr(a, field).tobytes() == getattr(b, field).tobytes(), field

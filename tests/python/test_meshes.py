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


@pytest.mark.parametrize("name", ["cow", "knot1"])
def test_refusals_kept_between_levels_are_what_trying_again_gives(shared_meshes, name):
    """A move refused at one level is not tried again while nothing it reads has
    changed (hierarchy.cpp, Region). With debug_checks each such move is tried
    anyway and must be refused for the same reason (the core throws otherwise),
    and the base and map must be those of the run that skipped them. At 1%
    these meshes stall on their floors, refusing the same edges level after level."""
    V, F = shared_meshes[name]
    fast = ecmaps.parameterize(V, F, ratio=0.01)
    checked = ecmaps.parameterize(V, F, ratio=0.01, debug_checks=True)
    reused = [sum(l["reused_refusals"] for l in p.stats["levels"]) for p in (fast, checked)]
    assert reused[0] > 0 and reused[0] == reused[1]
    for field in ("base_vertices", "base_faces", "vertex_face", "vertex_bary", "base_vertex_origin"):
        assert getattr(fast, field).tobytes() == getattr(checked, field).tobytes(), field


def boundary_turns(V, F):
    """Each boundary vertex and the angle its boundary turns by there (degrees), from F alone."""
    directed = {(int(a), int(b)) for t in F for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    nxt = {a: b for a, b in directed if (b, a) not in directed}
    prv = {b: a for a, b in nxt.items()}
    turns = {}
    for v, n in nxt.items():
        a, b = V[v] - V[prv[v]], V[n] - V[v]
        turns[v] = math.degrees(math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))
    return turns


def test_square_patch_keeps_its_corners(shared_meshes):
    """mesh_with_border is a patch with four right-angle boundary corners: at a
    small base every one is a base vertex and a Loop corner of the remesh
    (with the corner rule off they are not Loop corners; the boundary-reach
    rule still keeps them as base vertices, since a straight boundary would
    cut them off)."""
    V, F = shared_meshes["mesh_with_border"]
    corners = {v for v, turn in boundary_turns(V, F).items() if turn > 80}
    assert len(corners) == 4
    p = ecmaps.parameterize(V, F, target_faces=40)
    assert corners <= set(p.base_vertex_origin.tolist())
    base_of = {int(o): j for j, o in enumerate(p.base_vertex_origin)}
    assert {base_of[c] for c in corners} <= set(p.base_corners.tolist())
    r = ecmaps.remesh(p, levels=1, smooth="limit")
    assert {base_of[c] for c in corners} <= set(r.corner_vertices.tolist())
    # Loop's corner rule leaves a corner vertex where it is.
    for c in corners:
        assert np.linalg.norm(r.vertices[base_of[c]] - V[c]) < 1e-9 * np.linalg.norm(np.ptp(V, axis=0))
    off = ecmaps.parameterize(V, F, target_faces=40, corner_angle=None)
    assert corners <= set(off.base_vertex_origin.tolist())
    assert not corners & set(off.base_vertex_origin[off.base_corners].tolist())


def _boundary_edges(F):
    E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    edges, count = np.unique(E, axis=0, return_counts=True)
    return edges[count == 1]


def _farthest_from_polyline(P, A, B):
    """The largest distance from points P to the union of segments A[i]-B[i]."""
    best = np.full(len(P), np.inf)
    for a, e in zip(A, B - A):
        s = np.clip((P - a) @ e / max(e @ e, 1e-300), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(P - a - s[:, None] * e, axis=1))
    return best.max()


def test_a_ragged_boundary_is_followed_by_the_remesh(shared_meshes):
    """blobby_3cc's boundaries are ragged (107 of their vertices turn by more
    than 45 degrees, few by the corner angle): a base that straightened them
    cut the surface off, and its remesh passed up to 0.78% of the diagonal
    from the original's boundary at 300 base faces and 3 levels (the hand
    workflow's Hausdorff distance is 0.21%). Boundary vertices now stay while
    the boundary without them would pass farther than boundary_deviation of
    the target's edge length from them; the remesh keeps its angles."""
    V, F = shared_meshes["blobby_3cc"]
    diag = np.linalg.norm(np.ptp(V, axis=0))
    boundary = V[np.unique(_boundary_edges(F))]

    def farthest(p):
        r = ecmaps.remesh(p, levels=3)
        edges = _boundary_edges(r.faces)
        return _farthest_from_polyline(boundary, r.vertices[edges[:, 0]], r.vertices[edges[:, 1]]) / diag, r

    p = ecmaps.parameterize(V, F, target_faces=300)
    assert len(p.base_faces) <= 300 and p.stats["refusals"]["boundary_reach"] > 0
    far, r = farthest(p)
    assert far < 0.004, far
    off = ecmaps.parameterize(V, F, target_faces=300, boundary_deviation=0)
    assert off.stats["refusals"]["boundary_reach"] == 0
    assert farthest(off)[0] > 0.006  # 0.78%: what the rule mends
    angles = inv.smallest_angles(r.vertices, r.faces)
    assert angles.mean() >= 35 and (angles < 10).mean() < 0.01, (angles.mean(), (angles < 10).mean())
    # At a small target the reach grows with the interior's coarseness, and
    # the target is reached (it was once kept until nothing else could go).
    small = ecmaps.parameterize(V, F, target_faces=34)
    assert len(small.base_faces) <= 34


def test_sharp_turns_give_way_to_the_target():
    """A strip whose lower boundary zigzags at every vertex (every one a sharp
    turn, so no collapse along it is allowed at first): the corner rule is
    given up once nothing else can collapse, and the target is reached."""
    n = 40
    x = np.linspace(0.0, 1.0, n + 1)
    V = [(xi, 0.0 if i % 2 else 0.03, 0.0) for i, xi in enumerate(x)] + [(xi, 1.0, 0.0) for xi in x]
    F = [(i, i + 1, n + 1 + i) for i in range(n)] + [(i + 1, n + 2 + i, n + 1 + i) for i in range(n)]
    V, F = np.array(V), np.array(F, dtype=np.int32)
    assert sum(turn > 60 for turn in boundary_turns(V, F).values()) > 30
    p = ecmaps.parameterize(V, F, target_faces=8)
    assert len(p.base_faces) <= 8
    assert p.stats["released_turn_corners"]
    assert not ecmaps.parameterize(V, F, target_faces=8, corner_angle=None).stats["released_turn_corners"]

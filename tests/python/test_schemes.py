"""The MAPS/GSP baseline, scheme="vertex_removal", in the same framework as edge
collapse: on the six shared meshes it passes the same independent invariant
checks (valid map, orientation kept, topology kept, features on base edges),
through the API and the CLI."""
import numpy as np
import pytest

import ecmaps
from conftest import SHARED, run_cli, torus
from invariants import check_valid_map, feature_vertices_off_base_edges, fold_report, orientation_report, topology


@pytest.fixture(scope="module")
def removal_maps(shared_meshes):
    return {n: ecmaps.parameterize(*shared_meshes[n], ratio=SHARED[n][0][0], feature_angle=SHARED[n][1],
                                   scheme="vertex_removal") for n in SHARED}


@pytest.mark.parametrize("name", list(SHARED))
def test_vertex_removal_keeps_the_invariants(removal_maps, name):
    p = removal_maps[name]
    check_valid_map(p)
    # The exact check: no folded image. The space test (against summed
    # normals) may not count more than the unsimplified input does: cow has 5
    # triangles facing against their own vertex normals, and when the exact
    # check refuses the removals that happened to flatten them, 2 stay.
    assert fold_report(p)["folded"] == []
    o = orientation_report(p)
    start = orientation_report(ecmaps.parameterize(p.vertices, p.faces, target_faces=len(p.faces)))
    assert o["inverted"] <= start["inverted"] and o["degenerate"] == 0 and o["unplaced"] == 0, (o, start)
    assert topology(p.base_vertices, p.base_faces) == topology(p.vertices, p.faces)
    # Vertex removal never makes a vertex: every base vertex is an original one, in place.
    assert (p.base_vertex_origin >= 0).all()
    assert np.array_equal(p.base_vertices, p.vertices[p.base_vertex_origin])
    assert p.stats["removals"] == len(p.vertices) - len(p.base_vertices)
    # The target, or the smallest base the rules allow, said in a warning.
    target = int(round(SHARED[name][0][0] * len(p.faces)))
    assert len(p.base_faces) <= target or p.stats["warnings"]
    levels = p.stats["levels"]
    assert sum(l["triangulations_rated"] for l in levels) >= p.stats["removals"]


@pytest.mark.parametrize("name", [n for n in SHARED if SHARED[n][1] is not None or n == "mesh_with_border"])
def test_vertex_removal_keeps_features_and_boundaries_on_base_edges(removal_maps, name):
    p = removal_maps[name]
    chain = np.flatnonzero(p.vertex_kind > 0)
    assert len(chain) and feature_vertices_off_base_edges(p, chain) == 0


def test_vertex_removal_reaches_small_bases_on_a_torus():
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60, scheme="vertex_removal", debug_checks=True)
    assert len(p.base_faces) <= 80 and topology(p.base_vertices, p.base_faces)[3] == 1
    assert orientation_report(p)["inverted"] == 0


def test_valence_cap_switches_to_greedy_holes():
    V, F = torus()
    capped = ecmaps.parameterize(V, F, target_faces=100, scheme="vertex_removal", max_valence=5)
    full = ecmaps.parameterize(V, F, target_faces=100, scheme="vertex_removal")
    greedy = sum(l["greedy_holes"] for l in capped.stats["levels"])
    assert greedy > 0 and sum(l["greedy_holes"] for l in full.stats["levels"]) == 0
    # Greedy rates fewer triangulations for the same holes.
    assert sum(l["triangulations_rated"] for l in capped.stats["levels"]) < \
        sum(l["triangulations_rated"] for l in full.stats["levels"])
    check_valid_map(capped)


def test_scheme_errors_and_cli(tmp_path):
    V, F = torus()
    with pytest.raises(ValueError, match="unknown scheme"):
        ecmaps.parameterize(V, F, scheme="vertex_clustering")
    from ecmaps import meshio
    src = tmp_path / "t.off"
    meshio.write_mesh(str(src), V, F)
    code, err = run_cli(src, "--faces", 80, "--scheme", "vertex_removal", "--map-out", tmp_path / "m.npz",
                        "--remesh-out", tmp_path / "r.obj")
    assert code == 0, err
    p = ecmaps.load(tmp_path / "m.npz")
    # Vertex removals are counted as removals, not as collapses.
    assert p.stats["removals"] > 0 and p.stats["collapses"] == 0
    assert sum(l["removals"] for l in p.stats["levels"]) == p.stats["removals"]
    check_valid_map(p)


def test_vertex_removal_counts_corners_as_the_feature_rule_not_as_sharp_turns():
    """One feature edge on a torus: its two ends are corners (never removed,
    §2.5) and no chain turns anywhere. Vertex removal must count those corners
    under feature_rule, like edge collapse, and never give up a sharp-turn rule
    that blocked nothing."""
    from conftest import torus

    V, F = torus()
    p = ecmaps.parameterize(V, F, feature_edges=np.array([F[0, :2]]), target_faces=4, scheme="vertex_removal")
    assert p.stats["refusals"]["sharp_turn"] == 0
    assert p.stats["refusals"]["feature_rule"] > 0
    assert not p.stats["released_turn_corners"]

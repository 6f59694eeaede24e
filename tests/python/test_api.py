"""The numpy API: no copies, untouched inputs, save/load, progress and cancel,
targets beyond what the topology allows, option checking."""
import threading
import time

import numpy as np
import pytest

import ecmaps
import invariants as inv
from conftest import octahedron, torus


def test_parameterize_torus_returns_documented_arrays():
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60)
    assert p.base_vertices.dtype == np.float64 and p.base_vertices.shape[1] == 3
    assert p.base_faces.dtype == np.int32 and p.base_faces.shape == (len(p.base_faces), 3)
    assert p.vertex_face.dtype == np.int32 and p.vertex_face.shape == (len(V),)
    assert p.vertex_bary.shape == (len(V), 3)
    assert 57 <= len(p.base_faces) <= 60
    s = p.stats
    assert s["num_levels"] == len(s["levels"]) >= 2
    assert sum(l["collapses"] for l in s["levels"]) == s["collapses"] > 0
    for key in ("validate", "features", "quadric", "hierarchy"):
        assert key in s["seconds"]
    assert 0 < s["base_quality"]["min_angle_mean"] <= 60
    assert s["target_reached"] and s["base_faces"] == len(p.base_faces)
    inv.check_valid_map(p)


@pytest.mark.parametrize("scheme", ["edge_collapse", "vertex_removal"])
def test_each_level_says_where_its_time_went(scheme):
    """stats["levels"][i]["phase_seconds"] divide the level's seconds between
    its phases (issue #16's per-stage times): they add up to them, and a level
    run in parts (from 8192 faces) spends time in that phase."""
    V, F = torus(96, 64)  # 12,288 faces: the first levels run in parts
    p = ecmaps.parameterize(V, F, target_faces=200, scheme=scheme, relax=0)
    names = {"list", "rank", "sort", "parts", "sequential"}
    for level in p.stats["levels"]:
        phases = level["phase_seconds"]
        assert set(phases) == names and all(t >= 0 for t in phases.values())
        assert sum(phases.values()) == pytest.approx(level["seconds"], rel=1e-9, abs=1e-9)
        if level["part_collapses"] > 0:
            assert phases["parts"] > 0
        if scheme == "vertex_removal":  # the same passes (level_passes.h), none of them in parts
            assert phases["parts"] == 0 and phases["list"] > 0 and phases["sequential"] > 0
    if scheme == "edge_collapse":
        assert any(level["part_collapses"] > 0 for level in p.stats["levels"])


def test_inputs_are_not_copied_nor_modified():
    V, F = torus()
    V0, F0 = V.copy(), F.copy()
    p = ecmaps.parameterize(V, F, target_faces=60)
    assert np.shares_memory(p.vertices, V) and np.shares_memory(p.faces, F)
    assert np.array_equal(V, V0) and np.array_equal(F, F0)


def test_other_dtypes_are_accepted():
    V, F = torus()
    a = ecmaps.parameterize(V, F, target_faces=60)
    b = ecmaps.parameterize(V, F.astype(np.int64), target_faces=60)
    c = ecmaps.parameterize(V.tolist(), F.tolist(), target_faces=60)
    d = ecmaps.parameterize(np.asfortranarray(V), F[::1], target_faces=60)
    for other in (b, c, d):
        assert np.array_equal(a.base_faces, other.base_faces)
        assert np.array_equal(a.vertex_bary, other.vertex_bary)
    e = ecmaps.parameterize(V.astype(np.float32), F, target_faces=60)  # converted, not refused
    assert len(e.base_faces) <= 60


def test_base_vertices_that_are_original_vertices_map_to_themselves():
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60)
    kept = np.flatnonzero(p.base_vertex_origin >= 0)
    orig = p.base_vertex_origin[kept]
    assert np.array_equal(p.base_vertices[kept], V[orig])
    for j, i in zip(kept, orig):  # the original vertex sits on that base corner
        f = p.vertex_face[i]
        assert j in p.base_faces[f]
        assert p.vertex_bary[i][list(p.base_faces[f]).index(j)] == 1.0


def _cpu_elsewhere(fn):
    """fn()'s result and the CPU seconds that threads other than this one
    spent while it ran: the process's CPU time less this thread's (the clock
    of the process counts threads that have ended too)."""
    thread, process = time.thread_time(), time.process_time()
    result = fn()
    return result, (time.process_time() - process) - (time.thread_time() - thread)


# Other threads' CPU while threads=1 work runs: none at all was measured
# (0.0 s); with threads=2, 0.1-0.23 s for parameterize() and 0.017-0.03 s for
# the inverse map of the 12,288-face torus below.
IDLE_ELSEWHERE, BUSY_ELSEWHERE = 0.002, 0.005


@pytest.fixture(scope="module")
def maps_by_threads():
    """A 12,288-face torus (the hierarchy's first levels run in parts)
    parameterized with threads=1 and threads=2, and the CPU time other
    threads spent on each."""
    V, F = torus(96, 64)
    return {threads: _cpu_elsewhere(lambda: ecmaps.parameterize(V, F, target_faces=200, threads=threads))
            for threads in (1, 2)}


def test_threads_bounds_the_hierarchy_the_fold_check_and_the_inverse_map(maps_by_threads):
    """threads=1 runs parameterize() and the inverse map that remesh() builds
    on the caller's thread alone (the inverse map once used every core
    whatever the user asked); threads=2 puts other threads to work, which
    shows the measure sees them; the base, the map and the remesh are the
    same for both."""
    remeshes = {}
    for threads, (p, _) in maps_by_threads.items():
        assert p.threads == threads
        remeshes[threads] = _cpu_elsewhere(lambda: ecmaps.remesh(p, levels=2))
    elsewhere = {t: (maps_by_threads[t][1], remeshes[t][1]) for t in (1, 2)}
    assert max(elsewhere[1]) < IDLE_ELSEWHERE and min(elsewhere[2]) > BUSY_ELSEWHERE, elsewhere
    p1, p2 = maps_by_threads[1][0], maps_by_threads[2][0]
    for name in ("base_vertices", "base_faces", "vertex_face", "vertex_bary"):
        assert np.array_equal(getattr(p1, name), getattr(p2, name)), name
    r1, r2 = remeshes[1][0], remeshes[2][0]
    assert np.array_equal(r1.vertices, r2.vertices) and np.array_equal(r1.faces, r2.faces)


def test_a_loaded_map_takes_its_threads_from_load(maps_by_threads, tmp_path):
    maps_by_threads[1][0].save(tmp_path / "map.npz")
    assert ecmaps.load(tmp_path / "map.npz").threads == 0  # every core, as parameterize()'s default
    elsewhere = {}
    for threads in (1, 2):
        q = ecmaps.load(tmp_path / "map.npz", threads=threads)
        assert q.threads == threads
        elsewhere[threads] = _cpu_elsewhere(lambda: ecmaps.remesh(q, levels=1))[1]
    assert elsewhere[1] < IDLE_ELSEWHERE and elsewhere[2] > BUSY_ELSEWHERE, elsewhere
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="threads"):
            ecmaps.load(tmp_path / "map.npz", threads=bad)


def test_save_and_load_round_trip(tmp_path):
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60)
    path = tmp_path / "map.npz"
    p.save(path)
    q = ecmaps.load(path)
    for name in ("base_vertices", "base_faces", "vertex_face", "vertex_bary", "base_vertex_origin", "base_corners"):
        assert np.array_equal(getattr(p, name), getattr(q, name)), name
    assert q.stats["base_faces"] == p.stats["base_faces"]
    # A map written before base_corners existed still loads and remeshes.
    with np.load(path) as z:
        np.savez(tmp_path / "old.npz", **{k: z[k] for k in z.files if k != "base_corners"})
    old = ecmaps.load(tmp_path / "old.npz")
    assert len(old.base_corners) == 0 and len(ecmaps.remesh(old, levels=1).faces) == 4 * len(p.base_faces)
    with np.load(path) as z:
        assert {"base_vertices", "base_faces", "vertex_face", "vertex_bary"} <= set(z.files)


def test_target_below_topology_gives_smallest_base_and_warning():
    V, F = octahedron()
    p = ecmaps.parameterize(V, F, target_faces=0)
    assert len(p.base_faces) == 4  # a tetrahedron: the smallest closed genus-0 base
    assert not p.stats["target_reached"]
    assert any("not reached" in w for w in p.stats["warnings"])


def test_target_above_mesh_returns_it_unchanged():
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=10 * len(F))
    assert np.array_equal(p.base_faces, F) and np.array_equal(p.base_vertices, V)
    assert p.stats["num_levels"] == 0


def test_progress_is_called_and_can_cancel():
    V, F = torus(48, 24)
    seen = []
    ecmaps.parameterize(V, F, target_faces=100, progress=lambda s, f: seen.append((s, f)) or True)
    assert seen and seen[-1][0] == "done" and all(0 <= f <= 1 for _, f in seen)
    with pytest.raises(ecmaps.CancelledError):
        ecmaps.parameterize(V, F, target_faces=100, progress=lambda s, f: s != "hierarchy")


@pytest.mark.parametrize("stage", ["validate", "features", "quadric", "hierarchy"])
def test_cancel_in_each_stage_of_parameterize(stage):
    """Each stage polls: a callback that answers False from a given stage on
    stops the run there, whatever the stage."""
    V, F = torus(96, 48)
    seen = []

    def progress(s, f):
        seen.append(s)
        return s != stage

    with pytest.raises(ecmaps.CancelledError):
        ecmaps.parameterize(V, F, target_faces=100, progress=progress)
    assert seen[-1] == stage and "done" not in seen


def test_cancel_while_the_inverse_map_is_built_leaves_the_map_usable():
    V, F = torus(96, 48)
    p = ecmaps.parameterize(V, F, target_faces=100)
    with pytest.raises(ecmaps.CancelledError):
        ecmaps.remesh(p, levels=2, progress=lambda s, f: s != "inverse map")
    r = ecmaps.remesh(p, levels=2)  # nothing half-built was kept
    assert len(r.faces) == 16 * len(p.base_faces)


@pytest.mark.parametrize("smooth", ["none", "limit"])
def test_a_remesh_reports_progress_and_can_be_cancelled_in_it(smooth):
    # Found in review: Esc in Blender waited for a large remesh to finish, as
    # only the inverse map's build asked the callback.
    V, F = torus(96, 48)
    p = ecmaps.parameterize(V, F, target_faces=100)
    p._inverse_map()
    seen = []
    r = ecmaps.remesh(p, levels=6, smooth=smooth, progress=lambda s, f: seen.append((s, f)) or True)
    fractions = [f for s, f in seen if s == "remesh"]
    assert len(fractions) >= 2 and all(0 <= f <= 1 for f in fractions), seen[:5]
    calls = []

    def cancel_later(s, f):  # past the first call: the remesh itself is under way
        calls.append(s)
        return len(calls) < 2

    with pytest.raises(ecmaps.CancelledError):
        ecmaps.remesh(p, levels=6, smooth=smooth, progress=cancel_later)
    assert calls == ["remesh", "remesh"]
    again = ecmaps.remesh(p, levels=6, smooth=smooth)  # nothing of the cancelled one is kept
    assert np.array_equal(again.vertices, r.vertices)


def test_exception_in_progress_propagates():
    V, F = torus()

    def boom(stage, fraction):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        ecmaps.parameterize(V, F, target_faces=60, progress=boom)


def test_gil_is_released_during_native_work():
    V, F = torus(96, 48)
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    ecmaps.parameterize(V, F, target_faces=200)
    done.set()
    t.join()
    assert len(ticks) > 5  # the other thread ran while the core worked


def test_option_errors():
    V, F = torus()
    with pytest.raises(ValueError, match="not both"):
        ecmaps.parameterize(V, F, target_faces=10, ratio=0.1)
    with pytest.raises(ValueError, match="unknown scheme"):
        ecmaps.parameterize(V, F, scheme="magic")
    with pytest.raises(ValueError, match="ratio must be a finite number >= 0"):
        ecmaps.parameterize(V, F, ratio=-1)


def test_feature_edges_as_pairs_become_base_edges():
    V, F = torus()
    ring = [(i * 12, ((i + 1) % 24) * 12) for i in range(24)]  # the outer equator
    p = ecmaps.parameterize(V, F, target_faces=60, feature_edges=ring)
    assert p.stats["feature_edges"] == 24
    on = np.array(sorted({v for e in ring for v in e}))
    assert inv.feature_vertices_off_base_edges(p, on) == 0
    # The equator is a closed chain of base edges.
    E = p.base_constraint_edges
    assert len(E) >= 3 and np.all(np.bincount(E.ravel()) [np.unique(E)] == 2)


def test_an_edited_map_file_is_refused_not_read_out_of_bounds(tmp_path):
    """A map file whose indices were edited raises ValueError naming the array,
    instead of reading or writing out of bounds in the core."""
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60)
    path = tmp_path / "m.npz"
    p.save(path)
    bad = ecmaps.load(path)
    bad.base_vertex_origin[0] = len(V) + 7
    with pytest.raises(ValueError, match="base_vertex_origin"):
        bad.to_surface(np.array([0]), np.array([[1.0, 0, 0]]))
    bad = ecmaps.load(path)
    bad.vertex_face[bad.faces[0, 0]] = -1
    with pytest.raises(ValueError, match="no base face"):
        bad.to_surface(np.array([0]), np.array([[1.0, 0, 0]]))
    bad = ecmaps.load(path)
    bad.base_constraint_edges = np.array([[0, len(bad.base_vertices) + 3]], dtype=np.int32)
    with pytest.raises(ValueError, match="constraint edge"):
        ecmaps.remesh(bad, levels=1)


def test_the_readmes_python_example_runs_as_written(tmp_path, monkeypatch):
    """A new user pasting the README's block met NameError: faces, barys, uv
    and face_uv were never defined."""
    import os
    import re

    from conftest import ROOT

    block = re.search(r"## Python API.*?```python\n(.*?)```", open(os.path.join(ROOT, "README.md")).read(), re.S)
    os.symlink(os.path.join(ROOT, "data"), tmp_path / "data")
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(block.group(1), "README.md", "exec"), scope)
    assert scope["corner_uv"].shape == (len(scope["r"].faces), 3, 2)
    assert (tmp_path / "fandisk_map.npz").is_file()

"""Every argument a user can get wrong is refused with a message that names it,
before any work; every result that is not what was asked says so. Each case
here was met by someone trying EC-MAPS as a new user (they were accepted
silently, truncated, or answered by a numpy or pybind11 internal)."""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import ecmaps

from conftest import octahedron, torus


@pytest.fixture(scope="module")
def p():
    V, F = torus()
    return ecmaps.parameterize(V, F, target_faces=60)


@pytest.mark.parametrize("bad", [float("inf"), float("nan"), -0.5, "0.1", True])
def test_ratio_must_be_a_finite_non_negative_number(bad):
    V, F = torus()
    with pytest.raises(ValueError, match="^ratio must be a finite number >= 0"):
        ecmaps.parameterize(V, F, ratio=bad)


@pytest.mark.parametrize("bad", [2 ** 70, 10 ** 400, float("inf"), 250.7, "250", True, -1])
def test_target_faces_must_be_a_whole_number(bad):
    """2**70 raised pybind11's TypeError printing both arrays, inf a raw
    OverflowError, and 250.7 was cut to 250."""
    V, F = torus()
    with pytest.raises(ValueError, match="^target_faces must be a whole number from 0"):
        ecmaps.parameterize(V, F, target_faces=bad)


def test_numbers_numpy_gives_are_still_numbers():
    """numpy scalars, 0-d arrays and whole-number floats stay valid wherever
    Python numbers are."""
    V, F = torus()
    a = ecmaps.parameterize(V, F, target_faces=np.int64(60), relax=np.int32(2), threads=np.uint8(1))
    b = ecmaps.parameterize(V, F, target_faces=60.0, relax=2, threads=1)
    assert np.array_equal(a.base_faces, b.base_faces)
    assert len(ecmaps.parameterize(V, F, ratio=np.array(0.1)).base_faces) == \
        len(ecmaps.parameterize(V, F, ratio=np.float32(0.1)).base_faces)
    r = ecmaps.remesh(a, levels=np.int64(1), smooth="none", smooth_levels=99)  # read with "refine" only
    assert len(r.faces) == 4 * len(a.base_faces)
    faces = np.array([0.0, 1.0])
    assert np.array_equal(a.to_surface(faces, [[1, 0, 0], [0, 1, 0]]),
                          a.to_surface(np.array([0, 1], dtype=np.uint16), [[1, 0, 0], [0, 1, 0]]))


def test_a_target_at_or_above_the_mesh_is_said():
    V, F = torus()
    for options in (dict(target_faces=10 ** 7), dict(ratio=2.0), dict(ratio=1.0)):
        p = ecmaps.parameterize(V, F, **options)
        assert len(p.base_faces) == len(F)
        assert p.stats["warnings"] == ["target of %d faces is not below the input's %d: nothing was collapsed, "
                                       "the base is the input mesh" % (p.stats["target_faces"], len(F))]


def test_a_missed_target_says_where_it_stopped_and_no_contradicting_estimate():
    V, F = octahedron()
    p = ecmaps.parameterize(V, F, target_faces=1)
    assert len(p.base_faces) == 4 and not p.stats["target_reached"]
    (w,) = p.stats["warnings"]
    assert w == "target of 1 face not reached: 4 faces are the fewest a closed surface of genus 0 can have", w


def test_a_target_from_a_ratio_says_so():
    """The panel's default ratio on the default cube warned of a 'target of 0
    faces', which read like a bug."""
    V, F = octahedron()
    (w,) = ecmaps.parameterize(V, F, ratio=0.01).stats["warnings"]
    assert w.startswith("target of 0 faces (ratio 0.01 of 8) not reached: 4 faces are the fewest"), w
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=1)
    (w,) = p.stats["warnings"]
    assert w.startswith("target of 1 face not reached: at %d faces the collapse rules" % len(p.base_faces)), w


@pytest.mark.parametrize("option, bad", [("levels", 2.5), ("levels", "3"), ("levels", -1), ("levels", 99),
                                         ("smooth_levels", 1.5)])
def test_remesh_levels_must_be_whole_numbers_in_range(p, option, bad):
    options = {option: bad, "smooth": "refine" if option == "smooth_levels" else "none"}
    with pytest.raises(ValueError, match="^%s must be a whole number from" % option):
        ecmaps.remesh(p, **options)


@pytest.mark.parametrize("face, bary, words", [
    ([0], [[1.0, 1.0, 0.0]], "sum to 1"), ([0], [[-5.0, 3.0, 3.0]], "each >= 0"),
    ([0], [[np.nan, 0.5, 0.5]], "finite"), ([0.7], [[1.0, 0.0, 0.0]], "whole numbers"),
    ([-1], [[1.0, 0.0, 0.0]], "out of range"), ([0, 1], [[1.0, 0.0, 0.0]], "2 base faces but 1")])
def test_a_parameter_point_off_the_base_is_refused(p, face, bary, words):
    """[1, 1, 0] and [-5, 3, 3] returned points, [nan, .5, .5] the origin, and
    face 0.7 was read as face 0."""
    with pytest.raises(ValueError, match=words):
        p.to_surface(face, bary)
    assert p.to_surface([0], [[0.25, 0.25, 0.5]]).shape == (1, 3)


def test_transfer_refuses_a_remesh_of_another_map(p):
    V, F = octahedron()
    other = ecmaps.parameterize(V, F, target_faces=8)
    r = ecmaps.remesh(other, levels=1)
    with pytest.raises(ValueError, match="made from another parameterization"):
        ecmaps.transfer(p, r, p.vertices)
    with pytest.raises(ValueError, match="made from another parameterization"):
        ecmaps.transfer_corners(p, r, np.zeros((len(p.faces), 3, 2)))
    assert ecmaps.transfer(p, ecmaps.remesh(p, levels=1), p.vertices).shape[1] == 3


def test_load_of_a_file_that_is_no_map_names_it(tmp_path):
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    (tmp_path / "text.npz").write_text("not a map\n")
    np.save(tmp_path / "one.npy", np.zeros(3))
    (tmp_path / "empty.npz").write_bytes(b"")
    V, F = torus()
    p = ecmaps.parameterize(V, F, target_faces=60)
    p.save(tmp_path / "map.npz")
    with np.load(tmp_path / "map.npz") as z:
        np.savez(tmp_path / "no_kind.npz", **{k: z[k] for k in z.files if k != "vertex_kind"})
    with pytest.raises(ValueError, match="it has no vertex_kind"):
        ecmaps.load(tmp_path / "no_kind.npz")
    for name in ("other.npz", "text.npz", "one.npy", "empty.npz"):
        with pytest.raises(ValueError, match="is not an EC-MAPS map"):
            ecmaps.load(tmp_path / name)
    with pytest.raises(FileNotFoundError):
        ecmaps.load(tmp_path / "nothing.npz")


def test_a_repair_that_leaves_nothing_says_so():
    """mesh_with_border at repair_tolerance 0.5 merged every vertex, and the
    refusal said the (user's) mesh was empty."""
    V, F = torus()
    with pytest.raises(ecmaps.InvalidMeshError, match="^repair left no faces: at repair_tolerance 0.5"):
        ecmaps.parameterize(V, F, target_faces=20, repair=True, repair_tolerance=0.5)


def test_without_the_compiled_core_the_api_says_why(tmp_path):
    """import ecmaps worked and ecmaps.parameterize was an AttributeError."""
    pkg = os.path.dirname(ecmaps.__file__)
    copy = tmp_path / "ecmaps"
    shutil.copytree(pkg, copy, ignore=shutil.ignore_patterns("_core*", "libs", "__pycache__"))
    code = ("import ecmaps\nassert ecmaps.core_import_error() is not None\n"
            "assert not hasattr(ecmaps, 'parameterize')\n"
            "try:\n    ecmaps.parameterize\nexcept AttributeError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(tmp_path)))
    assert out.returncode == 0, out.stderr
    assert "the compiled core (ecmaps/_core) could not be loaded" in out.stdout, out.stdout


def test_transfer_refuses_a_remesh_of_another_map_of_as_many_faces():
    """Two maps of one mesh with as many base faces (other shape weights)
    passed the counts check; the transfer was up to 0.84 off on a 1.45
    diagonal, silently."""
    V, F = torus()
    p1 = ecmaps.parameterize(V, F, target_faces=60)
    p2 = ecmaps.parameterize(V, F, target_faces=60, shape_weight=0.2)
    assert len(p1.base_faces) == len(p2.base_faces) and not np.array_equal(p1.base_vertices, p2.base_vertices)
    with pytest.raises(ValueError, match="made from another parameterization"):
        ecmaps.transfer(p1, ecmaps.remesh(p2, levels=1), V)
    ecmaps.transfer(p1, ecmaps.remesh(p1, levels=1), V)  # its own remesh goes through


def test_a_remesh_of_a_saved_and_loaded_map_still_transfers(p, tmp_path):
    path = str(tmp_path / "m.npz")
    p.save(path)
    q = ecmaps.load(path)
    ecmaps.transfer(p, ecmaps.remesh(q, levels=1), p.vertices)


@pytest.mark.parametrize("name", ["fandisk.map", "m.NPZ", "m.npz"])
def test_save_writes_the_name_given_and_load_reads_it(p, tmp_path, name):
    """numpy appended .npz to 'fandisk.map': load('fandisk.map') then found nothing."""
    path = tmp_path / name
    p.save(str(path))
    assert sorted(os.listdir(tmp_path)) == [name]
    assert np.array_equal(ecmaps.load(str(path)).base_faces, p.base_faces)


@pytest.mark.parametrize("shift", [2 ** 31, 2 ** 32])
def test_feature_edges_past_int32_are_refused_not_wrapped(shift):
    """[[a + 2**32, b + 2**32]] gave exactly the result of [[a, b]]."""
    V, F = torus()
    a, b = int(F[0, 0]), int(F[0, 1])
    with pytest.raises(ecmaps.InvalidMeshError, match=r"out of range \(first: \(%d, %d\)\)" % (a + shift, b + shift)):
        ecmaps.parameterize(V, F, target_faces=60, feature_edges=[[a + shift, b + shift]])


def test_a_progress_that_is_no_function_or_returns_no_bool_is_named():
    """A string result raised pybind11's 'Unable to cast Python instance of
    type str to C++ type ?'; progress=5 failed only when first called."""
    V, F = torus()
    with pytest.raises(TypeError, match="^progress must be a function"):
        ecmaps.parameterize(V, F, target_faces=60, progress=5)
    with pytest.raises(TypeError, match="^progress must return True to go on or False to cancel, got 'ok'"):
        ecmaps.parameterize(V, F, target_faces=60, progress=lambda stage, fraction: "ok")
    seen = []
    ecmaps.parameterize(V, F, target_faces=60, progress=lambda stage, fraction: seen.append(stage))  # None: go on
    assert "hierarchy" in seen
    with pytest.raises(ecmaps.CancelledError):
        ecmaps.parameterize(V, F, target_faces=60, progress=lambda stage, fraction: np.bool_(False))


@pytest.mark.parametrize("name", ["corner_angle", "feature_angle"])
def test_an_angle_that_is_no_number_is_named(name):
    V, F = torus()
    words = r"^%s must be a number from 0 to 180 \(degrees\), or None for off, got 'x'" % name
    with pytest.raises(ValueError, match=words):
        ecmaps.parameterize(V, F, target_faces=60, **{name: "x"})


@pytest.mark.parametrize("name, bad", [("corner_angle", 400), ("feature_angle", 181), ("feature_angle", -1)])
def test_an_angle_past_a_half_turn_is_refused(name, bad):
    """feature_angle=400 was accepted: no two face normals differ by more than
    180 degrees, so it silently meant "no features"."""
    V, F = torus()
    with pytest.raises(ValueError, match=r"^%s must be a number from 0 to 180 \(degrees\)" % name):
        ecmaps.parameterize(V, F, target_faces=60, **{name: bad})
    assert len(ecmaps.parameterize(V, F, target_faces=60, **{name: 180}).base_faces)


def test_faces_of_different_lengths_are_named():
    """A ragged face list gave numpy's "inhomogeneous shape" error."""
    V, F = octahedron()
    with pytest.raises(ecmaps.InvalidMeshError, match="^bad face array: rows of different lengths"):
        ecmaps.parameterize(V, [list(f) for f in F[:-1]] + [[0, 1]], target_faces=8)
    with pytest.raises(ecmaps.InvalidMeshError, match="^bad vertex array: rows of different lengths"):
        ecmaps.parameterize([list(v) for v in V[:-1]] + [[0.0, 1.0]], F, target_faces=8)


@pytest.mark.parametrize("bary", [[[0.5, 0.5]], [0.5, 0.5], [[[1.0, 0.0, 0.0]]]])
def test_a_parameter_point_of_the_wrong_shape_is_named(p, bary):
    """[[0.5, 0.5]] gave numpy's "cannot reshape array of size 2"."""
    with pytest.raises(ValueError, match=r"^barycentrics must have shape \(k, 3\)"):
        p.to_surface([0], bary)


@pytest.mark.parametrize("bad, words", [
    (3.0, "an array"), (None, "an array"), (["u", "v"], "real or complex numbers"),
    ([[1.0], [2.0, 3.0]], "rows of different lengths")])
def test_values_to_transfer_that_are_no_array_of_numbers_are_named(p, bad, words):
    """A float gave a TypeError about len(), and an object array of None came
    back as NaN without a word."""
    r = ecmaps.remesh(p, levels=1)
    with pytest.raises(ValueError, match="^transfer: expected .*%s" % words):
        ecmaps.transfer(p, r, bad)
    with pytest.raises(ValueError, match="^transfer_corners: expected .*%s" % words):
        ecmaps.transfer_corners(p, r, bad)
    nones = np.full(len(p.vertices), None, dtype=object)
    with pytest.raises(ValueError, match="^transfer: expected real or complex numbers, got dtype object"):
        ecmaps.transfer(p, r, nones)


def test_complex_values_keep_their_imaginary_part(p):
    """Complex values were cast to real silently."""
    r = ecmaps.remesh(p, levels=1)
    z = p.vertices[:, 0] + 1j * p.vertices[:, 1]
    out = ecmaps.transfer(p, r, z)
    assert np.iscomplexobj(out)
    assert np.allclose(out.real, ecmaps.transfer(p, r, p.vertices[:, 0]))
    assert np.allclose(out.imag, ecmaps.transfer(p, r, p.vertices[:, 1]))
    zc = z[p.faces]
    outc = ecmaps.transfer_corners(p, r, zc)
    assert np.allclose(outc.imag, ecmaps.transfer_corners(p, r, p.vertices[p.faces][:, :, 1]))


@pytest.mark.parametrize("call", ["remesh", "transfer", "transfer_corners"])
def test_a_map_that_is_no_parameterization_is_named(p, call):
    """remesh("hello") raised an AttributeError about _inverse_map."""
    args = {"remesh": ("hello",), "transfer": ("hello", None, None), "transfer_corners": ("hello", None, None)}[call]
    with pytest.raises(TypeError, match="^%s: expected a Parameterization .*got str" % call):
        getattr(ecmaps, call)(*args)
    if call != "remesh":
        with pytest.raises(TypeError, match="^%s: expected a Remesh .*got int" % call):
            getattr(ecmaps, call)(p, 3, p.vertices)


def test_no_values_and_no_points_give_empty_answers(p):
    """Found in review: zero columns to transfer_corners and no points to
    to_surface raised (a reduction of a zero-size array, a shape error)."""
    r = ecmaps.remesh(p, levels=1)
    assert ecmaps.transfer_corners(p, r, np.zeros((len(p.faces), 3, 0))).shape == (len(r.faces), 3, 0)
    assert ecmaps.transfer(p, r, np.zeros((len(p.vertices), 0))).shape == (len(r.vertices), 0)
    assert p.to_surface([], []).shape == (0, 3)

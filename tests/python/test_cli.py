"""python3 -m ecmaps: exit codes 0 / 2 / 1, outputs, formats, bad inputs."""
import json
import os
import struct
import subprocess
import sys

import numpy as np
import pytest

import ecmaps
from ecmaps import cli, meshio
from conftest import MESHES, octahedron, torus

ENV = dict(os.environ)


def run(*args):
    r = subprocess.run([sys.executable, "-m", "ecmaps", *map(str, args)], capture_output=True, text=True, env=ENV)
    return r.returncode, r.stdout, r.stderr


def write_off(path, V, F):
    meshio.write_mesh(str(path), V, F)
    return path


def test_success_writes_base_map_and_report(tmp_path):
    V, F = torus()
    src = write_off(tmp_path / "t.off", V, F)
    code, _, err = run(src, "--faces", 60, "--base-out", tmp_path / "b.obj", "--map-out", tmp_path / "m.npz",
                       "--report", tmp_path / "r.json")
    assert code == 0, err
    assert "hierarchy" in err  # progress on stderr
    BV, BF = meshio.read_mesh(str(tmp_path / "b.obj"))
    assert 57 <= len(BF) <= 60
    p = ecmaps.load(tmp_path / "m.npz")
    assert np.array_equal(p.base_faces, BF) and np.allclose(p.base_vertices, BV)
    report = json.load(open(tmp_path / "r.json"))
    assert report["stats"]["base_faces"] == len(BF)
    assert sum(report["inverse"]["cases"].values()) == report["inverse"]["edges"]
    with np.load(tmp_path / "m.npz") as z:  # the inverse direction is in the map file too
        for name in ("base_vertex_face", "base_vertex_bary", "patch_of_face", "base_edge_curve_points"):
            assert name in z.files


def test_curves_out_writes_one_polyline_per_base_edge(tmp_path):
    V, F = torus()
    src = write_off(tmp_path / "t.off", V, F)
    code, _, err = run(src, "--faces", 60, "--curves-out", tmp_path / "c.obj", "--base-out", tmp_path / "b.obj",
                       "--quiet")
    assert code == 0, err
    text = (tmp_path / "c.obj").read_text().splitlines()
    lines = [l for l in text if l.startswith("l ")]
    BV, BF = meshio.read_mesh(str(tmp_path / "b.obj"))
    edges = {tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))) for t in BF for k in range(3)}
    assert len(lines) == len(edges)
    assert all(len(l.split()) >= 3 for l in lines)  # each joins at least its two ends


def test_quiet_and_ratio(tmp_path):
    V, F = torus()
    code, out, err = run(write_off(tmp_path / "t.off", V, F), "--ratio", 0.1, "--quiet")
    assert code == 0 and err == "" and out == ""


def test_feature_file_and_feature_angle(tmp_path):
    src = os.path.join(MESHES, "fandisk.off")
    V, F = meshio.read_mesh(src)
    far = int(np.argmax(np.linalg.norm(V - V[0], axis=1)))  # certainly not a neighbour of 0
    (tmp_path / "e.txt").write_text("# two edges\n%d %d\n%d, %d\n" % (F[0][0], F[0][1], 0, far))
    code, _, err = run(src, "--ratio", 0.05, "--feature-angle", 40, "--report", tmp_path / "r.json", "--quiet")
    assert code == 0, err
    assert json.load(open(tmp_path / "r.json"))["stats"]["feature_edges"] > 500
    code, _, err = run(src, "--ratio", 0.05, "--features", tmp_path / "e.txt", "--quiet")
    assert code == 2 and "invalid feature edge" in err and "(0, %d)" % far in err
    edge = F[0][:2]
    (tmp_path / "ok.txt").write_text("%d %d\n" % tuple(edge))
    code, _, err = run(src, "--ratio", 0.05, "--features", tmp_path / "ok.txt", "--quiet",
                       "--report", tmp_path / "r2.json")
    assert code == 0, err
    assert json.load(open(tmp_path / "r2.json"))["stats"]["feature_edges"] == 1


@pytest.mark.parametrize("fmt", ["obj_quads", "ply_ascii", "ply_binary"])
def test_formats(tmp_path, fmt):
    V, F = torus()
    if fmt == "obj_quads":  # quads made from pairs of the torus triangles: fan-triangulated back
        path = tmp_path / "q.obj"
        quads = np.stack([F[0::2, 0], F[0::2, 1], F[0::2, 2], F[1::2, 2]], axis=1)
        with open(path, "w") as f:
            for v in V:
                f.write("v %r %r %r\n" % tuple(v))
            for q in quads:
                f.write("f %d/1 %d/1 %d/1 %d/1\n" % tuple(q + 1))
    elif fmt == "ply_ascii":
        path = tmp_path / "a.ply"
        meshio.write_ply(str(path), V, F)
    else:
        path = tmp_path / "b.ply"
        with open(path, "wb") as f:
            f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\n"
                    b"property float y\nproperty float z\nelement face %d\n"
                    b"property list uchar int vertex_indices\nend_header\n" % (len(V), len(F)))
            f.write(V.astype("<f4").tobytes())
            for t in F:
                f.write(struct.pack("<B3i", 3, *t))
    RV, RF = meshio.read_mesh(str(path))
    assert len(RF) == len(F) and np.allclose(RV, V, atol=1e-6)
    code, _, err = run(path, "--faces", 60, "--quiet")
    assert code == 0, err


@pytest.mark.parametrize("case", ["missing", "garbage", "truncated", "nonmanifold", "nan", "empty", "badext"])
def test_bad_input_exits_2_with_one_line(tmp_path, case):
    V, F = octahedron()
    path = tmp_path / "m.off"
    if case == "missing":
        path = tmp_path / "nothing.off"
    elif case == "garbage":
        path.write_bytes(b"\x00\x01garbage")
    elif case == "truncated":
        path.write_text("OFF\n6 8 0\n1 0 0\n")
    elif case == "nonmanifold":
        write_off(path, np.vstack([V, [[0.3, 0.3, 3]]]), np.vstack([F, [[0, 2, 6]]]))
    elif case == "nan":
        V = V.copy()
        V[2, 2] = np.nan
        write_off(path, V, F)
    elif case == "empty":
        path.write_text("OFF\n0 0 0\n")
    elif case == "badext":
        path = tmp_path / "m.stl"
        path.write_text("solid")
    code, out, err = run(path, "--faces", 4)
    assert code == 2, (code, err)
    lines = [l for l in err.splitlines() if l.startswith("ecmaps: error")]
    assert len(lines) == 1 and "Traceback" not in err, err
    expected = {"missing": "no such file", "garbage": "not an OFF", "truncated": "truncated",
                "nonmanifold": "non-manifold edge", "nan": "NaN/Inf", "empty": "empty mesh",
                "badext": "unknown mesh format"}[case]
    assert expected in lines[0]


@pytest.mark.parametrize("option, value, expected", [
    ("--threads", -2, "threads must be 0"), ("--threads", 2**31, "threads must be 0"),
    ("--relax", -1, "relax must be a whole number from 0"), ("--shape-weight", "nan", "shape_weight must be"),
    ("--shape-weight", -1, "shape_weight must be"), ("--feature-angle", 400, "feature_angle must be a number from 0 to 180"),
    ("--corner-angle", -1, "corner_angle must be a number from 0 to 180")])
def test_a_bad_option_value_is_bad_input_not_an_internal_error(tmp_path, option, value, expected):
    """An option's value the API refuses exits 2 with its one line (it was
    reported as an internal error, exit 1, asking for the mesh to be sent in;
    --shape-weight nan or -1 was not refused at all)."""
    V, F = octahedron()
    path = tmp_path / "m.off"
    write_off(path, V, F)
    code, _, err = run(path, "--faces", 4, option, value, "--quiet")
    assert code == 2, (code, err)
    lines = [l for l in err.splitlines() if l.startswith("ecmaps: ")]
    assert lines == [l for l in lines if l.startswith("ecmaps: error: ")] and len(lines) == 1, err
    assert expected in lines[0] and "internal" not in err, err


@pytest.mark.parametrize("option, name, expected", [
    ("--remesh-out", "a.stl", "expected a file name ending in .obj or .ply or .off"),
    ("--remesh-out", "noext", "expected a file name ending in .obj"),
    ("--curves-out", "c.ply", "expected a file name ending in .obj"),
    ("--base-out", "b.txt", "expected a file name ending in .obj"),
    ("--map-out", "m.obj", "expected a file name ending in .npz"),
    ("--report", "r.txt", "expected a file name ending in .json"),
    ("--remesh-out", "", "is a folder")])
def test_an_output_name_it_cannot_write_is_bad_input_before_any_work(tmp_path, option, name, expected):
    """a.stl got OBJ text and m.obj a zip, silently; a folder as the name was
    an internal error after all the work."""
    V, F = octahedron()
    src = write_off(tmp_path / "m.off", V, F)
    target = tmp_path / name if name else tmp_path
    if option == "--remesh-out" and name == "":
        target = tmp_path / "folder.obj"
        target.mkdir()
    code, _, err = run(src, "--faces", 4, option, target, "--quiet")
    assert code == 2, (code, err)
    assert expected in err and "internal" not in err, err
    assert not (tmp_path / name).is_file() if name else True


def test_an_output_that_fails_while_written_is_bad_input(tmp_path):
    """--map-out /proc/x.npz (as root: the folder passes the check, the write
    fails) was an internal error naming a FileNotFoundError. Here the map's
    temporary file name is taken by a folder, for any user."""
    V, F = octahedron()
    src = write_off(tmp_path / "m.off", V, F)
    (tmp_path / "m.npz.tmp.npz").mkdir()
    code, _, err = run(src, "--faces", 4, "--map-out", tmp_path / "m.npz", "--quiet")
    assert code == 2, (code, err)
    assert err.startswith("ecmaps: error: cannot write ") and "internal" not in err, err


def test_options_this_run_ignores_are_noted(tmp_path):
    V, F = octahedron()
    src = write_off(tmp_path / "m.off", V, F)
    code, _, err = run(src, "--faces", 4, "--levels", 2, "--smooth", "limit", "--repair-tolerance", 0.1, "--quiet")
    assert code == 0, err
    notes = [l for l in err.splitlines() if l.startswith("ecmaps: note: ")]
    assert notes == ["ecmaps: note: --levels has no effect without --remesh-out",
                     "ecmaps: note: --smooth has no effect without --remesh-out",
                     "ecmaps: note: --repair-tolerance has no effect without --repair"], err
    code, _, err = run(src, "--faces", 4, "--remesh-out", tmp_path / "r.obj", "--smooth-levels", 3, "--quiet")
    assert code == 0 and "ecmaps: note: --smooth-levels has no effect without --smooth refine" in err, err
    code, _, err = run(src, "--faces", 4, "--quiet")
    assert code == 0 and "note" not in err, err


def test_a_cut_off_file_is_named_as_such_not_by_numpy(tmp_path):
    src = os.path.join(MESHES, "fandisk.off")
    cut = tmp_path / "cut.off"
    cut.write_bytes(open(src, "rb").read()[:3000])
    code, _, err = run(cut, "--faces", 10)
    assert code == 2 and "is the file cut short?" in err and "inhomogeneous" not in err, err


def test_an_infinite_ratio_is_bad_input(tmp_path):
    code, _, err = run(os.path.join(MESHES, "fandisk.off"), "--ratio", "inf", "--quiet")
    assert code == 2 and "ratio must be a finite number" in err, err


def test_usage_errors_exit_2(tmp_path):
    code, _, err = run(os.path.join(MESHES, "cow.off"))  # neither --faces nor --ratio
    assert code == 2 and "required" in err
    code, _, err = run(os.path.join(MESHES, "cow.off"), "--faces", -3)
    assert code == 2 and "non-negative" in err
    code, _, err = run(os.path.join(MESHES, "cow.off"), "--faces", 10, "--base-out", tmp_path / "no" / "b.obj")
    assert code == 2 and "does not exist" in err


def test_internal_error_exits_1(monkeypatch, capsys, tmp_path):
    V, F = torus()
    src = write_off(tmp_path / "t.off", V, F)

    def broken(*a, **k):
        raise RuntimeError("simulated bug")

    monkeypatch.setattr(ecmaps.api, "parameterize", broken)
    assert cli.main([str(src), "--faces", "60", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "internal error" in err and "simulated bug" in err and "Traceback" not in err


def test_failed_run_leaves_no_half_written_output(tmp_path):
    V, F = octahedron()
    src = write_off(tmp_path / "bad.off", np.vstack([V, [[0.3, 0.3, 3]]]), np.vstack([F, [[0, 2, 6]]]))
    code, _, _ = run(src, "--faces", 4, "--base-out", tmp_path / "b.obj", "--map-out", tmp_path / "m.npz")
    assert code == 2
    assert sorted(os.listdir(tmp_path)) == ["bad.off"]


@pytest.mark.parametrize("smooth", ["none", "limit", "refine"])
def test_remesh_out(tmp_path, smooth):
    V, F = torus()
    src = write_off(tmp_path / "t.off", V, F)
    out = tmp_path / ("r.ply" if smooth == "limit" else "r.obj")
    code, _, err = run(src, "--faces", 60, "--levels", 2, "--smooth", smooth, "--smooth-levels", 1,
                       "--remesh-out", out, "--base-out", tmp_path / "b.obj", "--quiet")
    assert code == 0, err
    RV, RF = meshio.read_mesh(str(out))
    BV, BF = meshio.read_mesh(str(tmp_path / "b.obj"))
    assert len(RF) == 4 ** (2 + (smooth == "refine")) * len(BF)
    code, _, err = run(src, "--faces", 60, "--levels", 12, "--remesh-out", out)
    assert code == 2 and "--levels" in err


def test_corner_angle_flag_keeps_or_frees_boundary_corners(tmp_path):
    """--corner-angle reaches the core: the square patch's four corners are base
    corners (kept, and corners for Loop smoothing) by default and not all of
    them with the rule off. (With it off the boundary-reach rule may still keep
    them as base vertices, since a straight boundary would cut a corner off.)"""
    src = os.path.join(MESHES, "mesh_with_border.off")
    V, _ = meshio.read_mesh(src)
    corners = [V[i] for i in range(4)]  # the file's first four vertices are its right-angle corners
    kept = []
    for flag in ("80", "off"):
        code, _, err = run(src, "--faces", 40, "--corner-angle", flag, "--map-out", tmp_path / "m.npz", "--quiet")
        assert code == 0, err
        m = np.load(str(tmp_path / "m.npz"))
        BC = m["base_vertices"][m["base_corners"]]
        kept.append(sum(len(BC) > 0 and np.min(np.linalg.norm(BC - c, axis=1)) < 1e-9 for c in corners))
    assert kept[0] == 4 and kept[1] < 4


def test_relax_flag_reaches_the_core(tmp_path):
    src = os.path.join(MESHES, "cow.off")
    moves = []
    for flag in ("0", "3"):
        code, _, err = run(src, "--faces", 300, "--relax", flag, "--report", tmp_path / "r.json", "--quiet")
        assert code == 0, err
        moves.append(json.load(open(tmp_path / "r.json"))["stats"]["relax_moves"])
    assert moves[0] == 0 < moves[1]


@pytest.mark.parametrize("case", ["base over input", "remesh over input", "two outputs", "features file"])
def test_an_output_that_would_destroy_the_input_or_another_output_is_refused(tmp_path, case):
    """--base-out mine.off over the input mine.off exited 0 with the input
    replaced by the base; --base-out and --remesh-out on one name kept only
    the remesh. Refused before any work, the input untouched."""
    V, F = octahedron()
    src = write_off(tmp_path / "mine.off", V, F)
    feats = tmp_path / "f.txt"
    feats.write_text("0 1\n")
    before = src.read_bytes()
    args = {"base over input": ["--base-out", src],
            "remesh over input": ["--remesh-out", tmp_path / "." / "mine.off"],
            "two outputs": ["--base-out", tmp_path / "same.obj", "--remesh-out", tmp_path / "same.obj"],
            "features file": ["--features", feats, "--report", tmp_path / "f.txt"]}[case]
    if case == "features file":
        args[-1] = tmp_path / "f.json"
        os.symlink(feats, args[-1])  # the same file under a name the report may have
    code, _, err = run(src, "--faces", 4, "--quiet", *args)
    assert code == 2, (code, err)
    expected = {"base over input": "is the input", "remesh over input": "is the input",
                "two outputs": "one would overwrite the other", "features file": "is the --features file"}[case]
    assert expected in err and len(err.strip().splitlines()) == 1, err
    assert src.read_bytes() == before and feats.read_text() == "0 1\n"
    assert not (tmp_path / "same.obj").exists()


def test_a_concave_polygon_keeps_its_shape_and_facing(tmp_path):
    """An L-shaped hexagon was fan-triangulated into 4 triangles of total
    area 4 (the L has 3), one facing the other way, and accepted."""
    path = tmp_path / "L.obj"
    path.write_text("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
                    "v 0.5 0.5 0.25\nf 1 2 3 4 5 6\nf 7 4 3\n")
    V, F = meshio.read_mesh(str(path))
    P = V[F[:4]]
    z = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])[:, 2] / 2
    assert len(F) == 5 and (z > 0).all() and z.sum() == pytest.approx(3.0)
    # A dart (a concave quad) is split along its inner diagonal (a fan from
    # its first corner, (2, 0), crosses the outside and turns one triangle over).
    path.write_text("v 0 0 0\nv 2 0 0\nv 0.5 0.5 0\nv 0 2 0\nf 2 3 4 1\n")
    V, F = meshio.read_mesh(str(path))
    P = V[F]
    z = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])[:, 2] / 2
    assert (z > 0).all() and z.sum() == pytest.approx(1.0)


def test_obj_byte_order_mark_and_continued_lines(tmp_path):
    """A BOM before the first 'v' dropped that vertex (every index shifted:
    'faces refer to missing vertices'); a '\\' line continuation was 'malformed'."""
    V, F = octahedron()
    text = "".join("v %r %r %r\n" % tuple(v) for v in V) + "".join("f %d %d \\\n  %d\n" % tuple(t + 1) for t in F)
    path = tmp_path / "m.obj"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    RV, RF = meshio.read_mesh(str(path))
    assert np.array_equal(RV, V) and np.array_equal(RF, F)


@pytest.mark.parametrize("header, expected", [
    (b"element vertex abc\n", "malformed PLY header line 'element vertex abc'"),
    (b"property float x\n", "a property before any element")])
def test_a_malformed_ply_header_is_bad_input(tmp_path, header, expected):
    """Both were internal errors asking for the mesh to be sent in."""
    path = tmp_path / "m.ply"
    path.write_bytes(b"ply\nformat ascii 1.0\n" + header + b"end_header\n")
    code, _, err = run(path, "--faces", 4)
    assert code == 2 and expected in err and "internal" not in err, err


def test_feature_files_with_a_byte_order_mark_or_binary(tmp_path):
    """Notepad's BOM: 'vertex indices must be integers, got \\ufeff0 1'; a
    binary file: an internal UnicodeDecodeError."""
    V, F = octahedron()
    src = write_off(tmp_path / "m.off", V, F)
    feats = tmp_path / "f.txt"
    feats.write_bytes(b"\xef\xbb\xbf%d %d\n" % (F[0, 0], F[0, 1]))
    code, _, err = run(src, "--faces", 4, "--features", feats, "--quiet")
    assert code == 0, err
    feats.write_bytes(bytes(range(256)))
    code, _, err = run(src, "--faces", 4, "--features", feats, "--quiet")
    assert code == 2 and "not a text file" in err and "internal" not in err, err


def test_the_vectorised_readers_agree_with_the_line_by_line_ones(tmp_path):
    """Files of the common layout are read vectorised (an 828k-face OFF took
    8.9 s, now 2.3 s); the same mesh in a layout that only the line-by-line
    reader takes (indented elements, a colour per vertex) reads the same."""
    V, F = torus(24, 12)
    for ext in ("off", "obj", "ply"):
        fast = tmp_path / ("fast." + ext)
        meshio.write_mesh(str(fast), V, F)
        RV, RF = meshio.read_mesh(str(fast))
        assert np.array_equal(RV, V) and np.array_equal(RF, F), ext
    slow = tmp_path / "slow.off"
    slow.write_text("OFF\n%d %d 0\n" % (len(V), len(F)) + "".join("%r %r %r 0.5 0.5 0.5 1\n" % tuple(v) for v in V)
                    + "".join("3 %d %d %d\n" % tuple(t) for t in F))
    RV, RF = meshio.read_mesh(str(slow))
    assert np.array_equal(RV, V) and np.array_equal(RF, F)
    slow = tmp_path / "slow.obj"
    slow.write_text("".join("  v %r %r %r\n" % tuple(v) for v in V) + "".join("f %d %d %d\n" % tuple(t + 1) for t in F))
    RV, RF = meshio.read_mesh(str(slow))
    assert np.array_equal(RV, V) and np.array_equal(RF, F)
    quads = tmp_path / "quads.obj"  # all quads: vectorised too, and split by the convexity rule
    quads.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 3\n")
    assert meshio.read_mesh(str(quads))[1].tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]]


def test_a_count_that_only_adds_up_is_not_read_as_a_mesh(tmp_path):
    """A vertex line of two numbers beside one of four holds as many numbers as
    two good lines: the fast reader must not take it."""
    path = tmp_path / "m.off"
    path.write_text("OFF\n4 2 0\n0 0\n0 1 0 7\n1 1 0\n1 0 0\n3 0 1 2\n3 0 2 3\n")
    with pytest.raises(meshio.MeshFileError, match="vertex 0 has 2 coordinates"):
        meshio.read_mesh(str(path))

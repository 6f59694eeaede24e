"""Runs inside real Blender (make test):

    BLENDER_USER_SCRIPTS=<tmp> blender -b --factory-startup --python-exit-code 1 \\
        --python tests/blender/test_addon.py -- build/ecmaps-<version>-legacy.zip
    <python with bpy 4.5 or 5.2> tests/blender/test_addon.py -- build/ecmaps-<version>-extension.zip --extension

Installs the zip as a user would, enables it, and drives every operator. Each
test asserts names, face counts and transforms of what is created, that the
source mesh is byte-identical afterwards, and that bad meshes create nothing.
"""
import math
import sys
import traceback

import bpy
import numpy as np

ARGS = sys.argv[sys.argv.index("--") + 1:]
ZIP = ARGS[0]
AS_EXTENSION = "--extension" in ARGS  # Blender 4.2+: install the zip as an extension
MODULE = "bl_ext.user_default.ecmaps" if AS_EXTENSION else "ecmaps"


def install():
    if AS_EXTENSION:
        bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default", enable_on_install=True)
    else:
        bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
        bpy.ops.preferences.addon_enable(module=MODULE)
    assert MODULE in bpy.context.preferences.addons, "the add-on did not enable as %s" % MODULE
    assert hasattr(bpy.types.Scene, "ecmaps")


def fresh_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_enable(module=MODULE)


def snapshot(ob):
    me = ob.data
    co = np.empty(3 * len(me.vertices))
    me.vertices.foreach_get("co", co)
    loops = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", loops)
    seams = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seams)
    return co.tobytes(), loops.tobytes(), seams.tobytes()


def refused(op, words):
    """Runs op and checks it was refused with an error naming `words` (a script
    sees an operator's ERROR report as RuntimeError)."""
    try:
        result = op()
    except RuntimeError as e:
        assert words in str(e), str(e)
        return
    raise AssertionError("expected a refusal naming %r, got %r" % (words, result))


def activate(ob):
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)


def add_torus():
    bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16)
    ob = bpy.context.active_object
    ob.location = (1.0, 2.0, 3.0)
    ob.rotation_euler = (0.3, 0.0, 0.7)
    bpy.context.view_layer.update()
    return ob


def test_torus_base_domain_remesh_and_patches():
    fresh_scene()
    ob = add_torus()
    before = snapshot(ob)
    s = bpy.context.scene.ecmaps
    s.target_faces, s.use_ratio = 100, False
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    assert 95 <= len(base.data.polygons) <= 100, len(base.data.polygons)
    assert np.allclose(np.array(base.matrix_world), np.array(ob.matrix_world))
    s.levels = 2
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    remesh = bpy.data.objects[ob.name + ".remesh"]
    assert len(remesh.data.polygons) == 16 * len(base.data.polygons)
    assert np.allclose(np.array(remesh.matrix_world), np.array(ob.matrix_world))
    assert remesh.data.uv_layers.active is not None, "the torus's UV map was not carried over"
    s.smooth = "LIMIT"
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}  # replaces the earlier remesh
    assert len([o for o in bpy.data.objects if o.name.startswith(ob.name + ".remesh")]) == 1
    assert bpy.ops.ecmaps.show_patches() == {"FINISHED"}
    patches = bpy.data.objects[ob.name + ".patches"]
    assert "ecmaps_patch" in patches.data.attributes
    curves = bpy.data.objects[ob.name + ".curves"]
    assert len(curves.data.splines) > len(base.data.polygons)
    assert snapshot(ob) == before, "the source mesh changed"
    assert '"base_faces"' in bpy.context.scene.ecmaps.last_stats


def test_uv_seams_stay_seams_on_the_remesh():
    """The torus's UV map wraps around twice; with its UV seams marked as mesh
    seams (features), no remesh face crosses one, and with per-corner UVs a
    remesh face takes its corners' UVs from its own side of the seam."""
    fresh_scene()
    ob = add_torus()
    me = ob.data
    # UV seams: edges whose two faces give their ends different UVs.
    n = len(me.loops)
    lv, le = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    me.loops.foreach_get("vertex_index", lv)
    me.loops.foreach_get("edge_index", le)
    luv = np.empty(2 * n)
    me.uv_layers.active.data.foreach_get("uv", luv)
    luv = luv.reshape(-1, 2)
    starts = np.empty(len(me.polygons), dtype=np.int64)
    totals = np.empty(len(me.polygons), dtype=np.int64)
    me.polygons.foreach_get("loop_start", starts)
    me.polygons.foreach_get("loop_total", totals)
    seen, seams = {}, np.zeros(len(me.edges), dtype=bool)
    for start, total in zip(starts, totals):
        for k in range(total):
            l, m = start + k, start + (k + 1) % total  # loop l runs along edge le[l] to loop m's vertex
            ends = {int(lv[l]): tuple(np.round(luv[l], 6)), int(lv[m]): tuple(np.round(luv[m], 6))}
            e = int(le[l])
            if e in seen and seen[e] != ends:
                seams[e] = True
            seen.setdefault(e, ends)
    me.edges.foreach_set("use_seam", seams)
    assert seams.sum() > 0
    s = bpy.context.scene.ecmaps
    s.target_faces, s.use_ratio, s.use_seams, s.levels, s.smooth = 200, False, True, 2, "NONE"
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    rm = bpy.data.objects[ob.name + ".remesh"].data
    uv = np.empty(2 * len(rm.loops))
    rm.uv_layers.active.data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 3, 2)  # triangles: three loops each
    extent = (uv.max(axis=1) - uv.min(axis=1)).max(axis=1)
    # A face whose UVs span a jump (~1) mixes two sides of a seam. Per-vertex
    # UVs did that on 208 of these 3200 faces; per-corner UVs leave 9, all
    # where the two seams cross (the inverse map near a feature corner, #4).
    spanning = int((extent >= 0.25).sum())
    assert spanning <= 0.005 * len(extent), (spanning, len(extent))


def test_suzanne_subdivided_open_with_several_parts():
    fresh_scene()
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    mod = ob.modifiers.new("sub", "SUBSURF")
    mod.levels = 2
    bpy.ops.object.modifier_apply(modifier=mod.name)
    before = snapshot(ob)
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.ratio = True, 0.05
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    assert len(base.data.polygons) > 0
    s.levels, s.smooth = 1, "NONE"
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    assert len(bpy.data.objects[ob.name + ".remesh"].data.polygons) == 4 * len(base.data.polygons)
    assert snapshot(ob) == before


def test_quad_cube_with_seams_from_mark_features():
    fresh_scene()
    bpy.ops.mesh.primitive_cube_add()
    ob = bpy.context.active_object
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.subdivide(number_cuts=5)
    bpy.ops.object.mode_set(mode="OBJECT")
    assert all(len(p.vertices) == 4 for p in ob.data.polygons)
    assert bpy.ops.ecmaps.mark_features(angle=math.radians(40)) == {"FINISHED"}
    assert sum(e.use_seam for e in ob.data.edges) == 12 * 6  # the cube's 12 edges, 6 segments each
    before = snapshot(ob)
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.use_seams = False, 40, True
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    assert snapshot(ob) == before
    assert bpy.ops.ecmaps.mark_features(clear=True, angle=math.pi) == {"FINISHED"}
    assert sum(e.use_seam for e in ob.data.edges) == 0  # cleared


def test_non_manifold_mesh_is_refused_and_nothing_created():
    fresh_scene()
    me = bpy.data.meshes.new("fin")
    me.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)], [],
                   [(0, 1, 2), (1, 0, 3), (0, 1, 4)])  # three faces on edge (0, 1)
    ob = bpy.data.objects.new("fin", me)
    bpy.context.scene.collection.objects.link(ob)
    activate(ob)
    count, before = len(bpy.data.objects), snapshot(ob)
    refused(bpy.ops.ecmaps.build_base_domain, "non-manifold edge")
    refused(bpy.ops.ecmaps.remesh, "non-manifold edge")
    refused(bpy.ops.ecmaps.show_patches, "non-manifold edge")
    assert len(bpy.data.objects) == count and snapshot(ob) == before


TETRA_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TETRA_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def defect_meshes():
    """name -> (vertices, faces, the defect the error names, whether Repair mends it)."""
    shifted = [(x + 1, y, z) for x, y, z in TETRA_V[1:]]  # a second tetrahedron on vertex 1
    second = [tuple({0: 1, 1: 4, 2: 5, 3: 6}[i] for i in f) for f in TETRA_F]
    flipped = TETRA_F[:1] + [TETRA_F[1][::-1]] + TETRA_F[2:]
    return {
        "non-manifold vertex": (TETRA_V + shifted, TETRA_F + second, "non-manifold vertex", True),
        "inconsistent orientation": (TETRA_V, flipped, "inconsistent orientation", True),
        "degenerate face": (TETRA_V + [(0.5, 0.5, 0)], TETRA_F + [(1, 4, 2)], "degenerate face", True),
        "non-manifold edge": (TETRA_V + [(0.5, 0.5, -1)], TETRA_F + [(0, 1, 4)], "non-manifold edge", True),
        "NaN coordinate": ([(float("nan"), 0, 0)] + TETRA_V[1:], TETRA_F, "NaN/Inf coordinate", False),
    }


# The vertices select_defects must select for each mesh of defect_meshes().
EXPECTED_SELECTION = {
    "non-manifold vertex": {1},  # where the two tetrahedra touch
    "inconsistent orientation": {0, 1, 3},  # the turned face's edges' ends
    "degenerate face": {1, 2, 4},
    "non-manifold edge": {0, 1},
    "NaN coordinate": {0},
}


def test_each_defect_class_through_the_operators():
    for name, (verts, faces, words, mendable) in defect_meshes().items():
        fresh_scene()
        me = bpy.data.meshes.new(name)
        me.from_pydata(verts, [], faces)
        ob = bpy.data.objects.new(name, me)
        bpy.context.scene.collection.objects.link(ob)
        activate(ob)
        count, before = len(bpy.data.objects), snapshot(ob)
        refused(bpy.ops.ecmaps.build_base_domain, words)
        refused(bpy.ops.ecmaps.remesh, words)
        refused(bpy.ops.ecmaps.show_patches, words)
        assert len(bpy.data.objects) == count and snapshot(ob) == before, name
        # The panel's offer: select what is wrong, in Edit Mode.
        assert bpy.context.scene.ecmaps.last_error.startswith(words), bpy.context.scene.ecmaps.last_error
        assert bpy.ops.ecmaps.select_defects() == {"FINISHED"}, name
        assert ob.mode == "EDIT"
        bpy.ops.object.mode_set(mode="OBJECT")
        selected = np.zeros(len(ob.data.vertices), dtype=bool)
        ob.data.vertices.foreach_get("select", selected)
        assert set(np.flatnonzero(selected).tolist()) == EXPECTED_SELECTION[name], (name, np.flatnonzero(selected))
        assert snapshot(ob) == before, name
        bpy.context.scene.ecmaps.repair = True
        if mendable:
            assert bpy.ops.ecmaps.build_base_domain(target_faces=4) == {"FINISHED"}, name
            assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}, name
            assert bpy.ops.ecmaps.show_patches() == {"FINISHED"}, name
            assert name + ".base" in bpy.data.objects and name + ".patches" in bpy.data.objects
        else:
            refused(bpy.ops.ecmaps.build_base_domain, words)
            assert len(bpy.data.objects) == count
        assert snapshot(ob) == before, name  # the source is never changed


def test_empty_mesh_is_refused():
    fresh_scene()
    ob = bpy.data.objects.new("empty", bpy.data.meshes.new("empty"))
    bpy.context.scene.collection.objects.link(ob)
    activate(ob)
    count = len(bpy.data.objects)
    refused(bpy.ops.ecmaps.build_base_domain, "empty mesh")
    refused(bpy.ops.ecmaps.remesh, "empty mesh")
    assert len(bpy.data.objects) == count


def test_panel_draws():
    fresh_scene()
    add_torus()
    panel = bpy.types.VIEW3D_PT_ecmaps

    class Layout:  # records what draw() asks for; a headless Blender has no UI regions
        def __getattr__(self, name):
            return lambda *a, **k: self

    class Fake:
        layout = Layout()

    panel.draw(Fake(), bpy.context)
    bpy.context.scene.ecmaps.last_stats = '{"input_faces": 1, "base_faces": 1, "levels": 1, "seconds": 0, ' \
                                          '"refused": 0, "min_angle_mean": 1, "warnings": ["w"]}'
    panel.draw(Fake(), bpy.context)


def test_panel_and_operator_defaults_are_the_cores():
    """Every option the panel and the operators' redo panels show starts at the
    native options struct's default (api.DEFAULTS), with off as an unticked box."""
    import importlib

    D = importlib.import_module(MODULE + ".api").DEFAULTS
    fresh_scene()
    settings = bpy.context.scene.ecmaps.bl_rna.properties
    build = bpy.ops.ecmaps.build_base_domain.get_rna_type().properties
    remesh = bpy.ops.ecmaps.remesh.get_rna_type().properties
    for props in (settings, build):
        assert abs(props["ratio"].default - D["ratio"]) < 1e-7, (props["ratio"].default, D["ratio"])
        assert props["use_ratio"].default == (D["target_faces"] is None)
        assert abs(props["shape_weight"].default - D["shape_weight"]) < 1e-7
        assert props["use_corner_angle"].default == (D["corner_angle"] is not None)
        if D["corner_angle"] is not None:
            assert abs(math.degrees(props["corner_angle"].default) - D["corner_angle"]) < 1e-4
    for props in (settings, remesh):
        assert props["levels"].default == D["levels"]
        assert props["smooth"].default == D["smooth"].upper()
        assert props["smooth_levels"].default == D["smooth_levels"]


def main():
    install()
    tests = [v for k, v in sorted(globals().items()) if k.startswith("test_")]
    failed = 0
    for t in tests:
        try:
            t()
            print("ecmaps blender test: PASS %s" % t.__name__)
        except Exception:  # noqa: BLE001
            failed += 1
            print("ecmaps blender test: FAIL %s\n%s" % (t.__name__, traceback.format_exc()))
    print("%d passed, %d failed" % (len(tests) - failed, failed))
    if failed:
        sys.exit(1)


main()

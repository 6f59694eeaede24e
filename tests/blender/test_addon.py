"""Runs inside real Blender (make test):

    BLENDER_USER_SCRIPTS=<tmp> blender -b --factory-startup --python-exit-code 1 \\
        --python tests/blender/test_addon.py -- build/ecmaps-<version>-legacy.zip
    <python with bpy 4.5 or 5.2> tests/blender/test_addon.py -- build/ecmaps-<version>-extension.zip --extension

Installs the zip as a user would, enables it, and drives every operator. Each
test asserts names, face counts and transforms of what is created, that the
source mesh is byte-identical afterwards, and that bad meshes create nothing.
"""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import AS_EXTENSION, MODULE, ZIP, fresh_scene, install, run  # noqa: E402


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
    with _Reports() as said:  # Loop refine cannot mark them (found by a user: dropped silently)
        activate(ob)
        assert bpy.ops.ecmaps.remesh(levels=1, smooth="REFINE") == {"FINISHED"}
    assert any("not carried over" in m and "the feature marks" in m for m in said), said
    assert not any("cannot carry UVs" in m for m in said), said  # not asked for: the panel's, greyed
    with _Reports() as said:  # asked for: said why not
        activate(ob)
        assert bpy.ops.ecmaps.remesh(levels=1, smooth="REFINE", transfer_uv=True) == {"FINISHED"}
    assert any("cannot carry UVs" in m for m in said), said
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=2, smooth="NONE") == {"FINISHED"}
    # The seams, the features kept, are seams on the base and the remesh too
    # (they were dropped): each marked edge runs along a source seam, and the
    # source's seam length is all there.
    E = np.empty(2 * len(me.edges), dtype=np.int64)
    me.edges.foreach_get("vertices", E)
    S = _vertex_co(me)[E.reshape(-1, 2)[seams]]  # (k, 2 ends, 3)
    for suffix in (".base", ".remesh"):
        out = bpy.data.objects[ob.name + suffix].data
        marked = np.zeros(len(out.edges), dtype=bool)
        out.edges.foreach_get("use_seam", marked)
        RE = np.empty(2 * len(out.edges), dtype=np.int64)
        out.edges.foreach_get("vertices", RE)
        M = _vertex_co(out)[RE.reshape(-1, 2)[marked]]
        length = lambda seg: float(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum())  # noqa: E731
        assert abs(length(M) / length(S) - 1) < 0.05, (suffix, length(M), length(S))
        # Its ends (and a remesh edge's middle: it is short) on a seam, off it by less than a sliver.
        points = [M[:, 0], M[:, 1]] + ([M.mean(axis=1)] if suffix == ".remesh" else [])
        ab = S[:, 1] - S[:, 0]
        for X in points:
            t = np.clip(np.einsum("kij,ij->ki", X[:, None] - S[None, :, 0], ab) / (ab * ab).sum(1), 0, 1)
            gap = np.linalg.norm(X[:, None] - (S[None, :, 0] + t[..., None] * ab[None]), axis=2).min(axis=1)
            assert gap.max() < 0.02, (suffix, gap.max())


def _uv_triangles(me):
    """(faces, 3, 2) UVs of the active map of a mesh of triangles."""
    uv = np.empty(2 * len(me.loops))
    me.uv_layers.active.data.foreach_get("uv", uv)
    return uv.reshape(-1, 3, 2)


def _uv_area(me):
    """The total UV area of the active map (polygons as fans)."""
    uv = np.empty(2 * len(me.loops))
    me.uv_layers.active.data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    area = 0.0
    for poly in me.polygons:
        q = uv[poly.loop_start:poly.loop_start + poly.loop_total]
        area += 0.5 * float(np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1]))
    return area


def test_uv_breaks_that_are_no_seams_do_not_wrap_the_remesh():
    """Found by a user: a default UV sphere (its UV map breaks at u = 0 | 1,
    with no seam marked) gave 66 of 1,600 remesh faces spanning the whole
    texture, 62 turned over, and a UV area of 1.84 for the sphere's 0.94.
    A face across the break now takes its centre's side of it."""
    fresh_scene()
    bpy.ops.mesh.primitive_uv_sphere_add()
    ob = bpy.context.active_object
    assert bpy.ops.ecmaps.build_base_domain(target_faces=100) == {"FINISHED"}
    assert bpy.ops.ecmaps.remesh(levels=2) == {"FINISHED"}
    rm = bpy.data.objects[ob.name + ".remesh"].data
    uv = _uv_triangles(rm)
    extent = (uv.max(axis=1) - uv.min(axis=1)).max(axis=1)
    assert extent.max() < 0.25, int((extent >= 0.25).sum())
    a, b = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    twice = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]  # numpy 2 has no 2-D cross
    assert (twice < 0).sum() == 0, int((twice < 0).sum())  # the sphere's UVs all face one way
    assert abs(_uv_area(rm) / _uv_area(ob.data) - 1) < 0.03, (_uv_area(rm), _uv_area(ob.data))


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


def test_an_ngon_with_straight_runs_of_corners_is_built_not_refused():
    """A user's cube, subdivided with 2 cuts and its top 9 quads dissolved into
    one 12-gon: Blender fills that polygon with zero-area triangles (three
    corners on one side), and EC-MAPS refused the valid mesh as "degenerate
    face", naming triangles the user's mesh does not have."""
    import bmesh

    fresh_scene()
    bpy.ops.mesh.primitive_cube_add()
    ob = bpy.context.active_object
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=2, use_grid_fill=True)
    top = [f for f in bm.faces if f.calc_center_median().z > 0.99]
    assert len(top) == 9
    bmesh.ops.dissolve_faces(bm, faces=top)
    bm.to_mesh(ob.data)
    bm.free()
    me = ob.data
    assert sorted(len(p.vertices) for p in me.polygons)[-1] == 12
    me.calc_loop_triangles()
    areas = [t.area for t in me.loop_triangles]
    if bpy.app.version < (4, 0, 0):  # Blender 5.2's fill makes none here
        assert min(areas) < 1e-9, "Blender's fill no longer makes a flat triangle here: %r" % min(areas)
    before = snapshot(ob)
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces = False, 20
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    assert snapshot(ob) == before
    base = bpy.data.objects[ob.name + ".base"]
    assert 0 < len(base.data.polygons) <= 20
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    # The mend itself, on any Blender: a pentagon with corners 0, 1, 2 on one
    # side, filled with the flat (0, 1, 2), becomes two proper triangles there.
    import importlib

    mesh_bridge = importlib.import_module(MODULE + ".blender.mesh_bridge")
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]], dtype=np.int32)
    L = F + 10
    P = np.zeros(3, dtype=np.int32)
    mesh_bridge.mend_flat_triangles(V, F, L, P)
    z = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])[:, 2]
    assert (z > 0.5).all() and np.isclose(z.sum() / 2, 2.0), (F, z)
    assert (L == F + 10).all(), "the loops no longer follow their corners"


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


def test_a_rerun_into_a_hidden_result_shows_and_selects_it():
    """A user hid Suzanne.remesh (H) and ran Remesh again: the result was made
    in place but stayed hidden and unselected, the panel greyed out (the
    active object hidden), and it looked as if nothing happened."""
    fresh_scene()
    ob = add_torus()
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels = False, 60, 1
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    for kind in ("remesh", "base"):
        made = bpy.data.objects[ob.name + "." + kind]
        made.hide_set(True)
        made.hide_viewport = True
        activate(ob)
        op = bpy.ops.ecmaps.remesh if kind == "remesh" else bpy.ops.ecmaps.build_base_domain
        assert op() == {"FINISHED"}
        made = bpy.data.objects[ob.name + "." + kind]
        assert not made.hide_get() and not made.hide_viewport, kind
        assert made.select_get() and bpy.context.view_layer.objects.active == made, kind
        assert made.data.name == made.name, (made.data.name, made.name)


def test_results_land_where_they_show():
    """Found by a user: a source linked first to an excluded (or hidden)
    collection got its results there, invisible, though the run said it had
    made them; a rerun kept them there. Results go to a collection that shows."""
    for how in ("exclude", "hide"):
        fresh_scene()
        ob = add_torus()
        stash = bpy.data.collections.new("Stash")
        bpy.context.scene.collection.children.link(stash)
        bpy.context.scene.collection.objects.unlink(ob)
        stash.objects.link(ob)  # Stash first ...
        bpy.context.scene.collection.objects.link(ob)  # ... and the scene's own collection second
        layer = bpy.context.view_layer.layer_collection.children["Stash"]
        setattr(layer, "exclude" if how == "exclude" else "hide_viewport", True)
        activate(ob)
        s = bpy.context.scene.ecmaps
        s.target_faces, s.use_ratio = 100, False
        assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
        for role in ("base", "remesh"):
            made = bpy.data.objects[ob.name + "." + role]
            assert made.name in bpy.context.view_layer.objects and made.visible_get(), (how, role)
        # A result whose collection is excluded later shows again on a rerun.
        made = bpy.data.objects[ob.name + ".remesh"]
        hidden = bpy.data.collections.new("Later")
        bpy.context.scene.collection.children.link(hidden)
        for c in list(made.users_collection):
            c.objects.unlink(made)
        hidden.objects.link(made)
        bpy.context.view_layer.layer_collection.children["Later"].exclude = True
        activate(ob)
        assert bpy.ops.ecmaps.remesh(levels=2) == {"FINISHED"}
        made = bpy.data.objects[ob.name + ".remesh"]
        assert made.name in bpy.context.view_layer.objects and made.visible_get(), how


def test_a_refusal_names_blenders_polygons_too():
    """The core counts Blender's triangles: "degenerate face ... (first: 2, 3)"
    on a mesh of two quads named faces the user does not have."""
    fresh_scene()
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (1, 2, 0), (1, 3, 0)]
    me = bpy.data.meshes.new("flat_quad")
    me.from_pydata(verts, [], [(0, 1, 2, 3), (2, 1, 4, 5)])  # the second quad lies on one line
    ob = bpy.data.objects.new("flat_quad", me)
    bpy.context.scene.collection.objects.link(ob)
    activate(ob)
    refused(bpy.ops.ecmaps.build_base_domain, "; in Blender's numbering: polygon 1")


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


def _panel_lines():
    """The labels the Sidebar panel draws now."""
    texts = []

    class Layout:  # records the labels; a headless Blender has no UI regions
        def label(self, text="", **_):
            texts.append(text)
            return self

        def __getattr__(self, name):
            return lambda *a, **k: self

    class Fake:
        layout = Layout()

    bpy.types.VIEW3D_PT_ecmaps.draw(Fake(), bpy.context)
    return " ".join(texts)


def test_the_panel_says_a_source_changed_only_when_it_did():
    """Found by a user: right after a build with Evaluated mesh the panel said
    the source had changed (it compared the data's polygons with the evaluated
    mesh's), and pointed to a Rebuild tick the Sidebar does not have."""
    fresh_scene()
    for evaluated in (True, False):  # a second user: after an evaluated build, a real edit was not said
        ob = add_torus()
        ob.modifiers.new("sub", "SUBSURF").levels = 1
        assert bpy.ops.ecmaps.build_base_domain(target_faces=60, use_evaluated=evaluated) == {"FINISHED"}
        activate(ob)
        said = _panel_lines()
        assert "changed since" not in said, said
        assert "Last base: %s " % ob.name in said, said  # whose figures they are (found by a user)
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_all(action="SELECT")
        bpy.ops.mesh.subdivide()
        bpy.ops.object.mode_set(mode="OBJECT")
        said = _panel_lines()
        assert "changed since %s.base was built: Build Base Domain again" % ob.name in said, (evaluated, said)
    # A source disabled in viewports: no Hide Source button that would change nothing (found by a user).
    ob.hide_viewport = True
    activate(bpy.data.objects[ob.name + ".base"])
    assert "%s is disabled in viewports" % ob.name in _panel_lines()


def test_a_named_target_is_the_one_aimed_at():
    """The default target is the core's ratio; naming a face count (operator
    argument or panel field) aims at that count, and naming a ratio at that."""
    fresh_scene()
    ob = add_torus()  # 1536 triangles
    s = bpy.context.scene.ecmaps
    base = lambda: len(bpy.data.objects[ob.name + ".base"].data.polygons)  # noqa: E731
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    assert 50 <= base() <= 60, base()
    s.target_faces = 100
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    assert 90 <= base() <= 100, base()
    s.ratio = 0.05
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    assert 70 <= base() <= 77, base()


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

# --- #13: the base carries its map, results are the add-on's own, the look is kept ---------------------------


def _module(name):
    import importlib

    return importlib.import_module(MODULE + name)


def _faces(name):
    return len(bpy.data.objects[name].data.polygons)


def _results(source, role):
    return [o for o in bpy.data.objects if o.get("ecmaps_role") == role and o.get("ecmaps_source") == source]


def test_remesh_uses_the_base_that_was_built():
    """build_base_domain(target_faces=60) then remesh(levels=1): 4 x the base's faces,
    whichever of the source and its base is active; Show Patches colours that base."""
    fresh_scene()
    ob = add_torus()
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    nb = len(base.data.polygons)
    assert 55 <= nb <= 60, nb
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert _faces(ob.name + ".remesh") == 4 * nb, (_faces(ob.name + ".remesh"), nb)
    assert _results(ob.name, "base") == [base]
    activate(base)
    ob.select_set(False)
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}  # Repeat Last: the base active
    assert bpy.context.active_object == base and base.select_get() and not ob.select_get()
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=2) == {"FINISHED"}
    assert _faces(ob.name + ".remesh") == 16 * nb
    assert bpy.ops.ecmaps.show_patches() == {"FINISHED"}
    patches = bpy.data.objects[ob.name + ".patches"]
    colours = np.empty(4 * len(patches.data.loops), dtype=np.float32)
    patches.data.attributes["ecmaps_patch"].data.foreach_get("color", colours)
    assert len(np.unique(colours.reshape(-1, 4), axis=0)) == nb
    assert patches.data.materials[0] is not None, "no material shows the patch colours"
    assert bpy.data.objects[ob.name + ".curves"].data.bevel_depth > 0
    # Repeat Last's way: the same operator again with a result active.
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert _faces(ob.name + ".remesh") == 4 * nb
    assert len(_results(ob.name, "remesh")) == 1 and len(_results(ob.name, "base")) == 1


def test_the_map_survives_save_and_reload():
    import os
    import tempfile

    fresh_scene()
    ob = add_torus()
    name = ob.name
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    nb = _faces(name + ".base")
    path = os.path.join(tempfile.mkdtemp(), "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    held = _module(".blender.storage").cached_count() if hasattr(bpy.types, "ECMAPS_MT_menu") else None
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces = False, 200  # the panel's target changed: the base shown still counts
    assert bpy.context.active_object.name == name + ".base"
    assert bpy.ops.ecmaps.remesh(levels=2) == {"FINISHED"}
    assert _faces(name + ".remesh") == 16 * nb
    activate(bpy.data.objects[name])
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert _faces(name + ".remesh") == 4 * nb
    assert bpy.ops.ecmaps.show_patches() == {"FINISHED"}
    curves = bpy.data.objects[name + ".curves"]
    assert len(curves.data.splines) >= nb  # a curve per base edge: 3/2 per face on a closed mesh
    assert held == 0, "maps of the closed file were still held"


class _Reports:
    """Collects the lines an operator prints while it runs: in the background
    Blender prints each report ("Warning: EC-MAPS: ...") and keeps no log a
    script can read, so stdout and stderr go to a file meanwhile."""

    def __enter__(self):
        import tempfile

        self.file = tempfile.TemporaryFile()
        sys.stdout.flush(), sys.stderr.flush()
        self.saved = [os.dup(1), os.dup(2)]
        os.dup2(self.file.fileno(), 1), os.dup2(self.file.fileno(), 2)
        self.messages = []
        return self.messages

    def __exit__(self, *exc):
        sys.stdout.flush(), sys.stderr.flush()
        for fd, saved in zip((1, 2), self.saved):
            os.dup2(saved, fd)
            os.close(saved)
        self.file.seek(0)
        text = self.file.read().decode("utf-8", "replace")
        self.file.close()
        sys.stdout.write(text)  # still in the test's log
        self.messages += [line for line in text.splitlines() if "EC-MAPS" in line]


def test_a_remesh_in_edit_mode_is_not_replaced():
    """Found in review: a rerun gave a new mesh to the remesh object while it
    was in Edit Mode (Make Multires already refused that)."""
    fresh_scene()
    ob = add_torus()
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces = False, 60
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    rob = bpy.data.objects[ob.name + ".remesh"]
    mesh = rob.data.name
    activate(rob)
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        with _Reports() as said:
            refused(lambda: bpy.ops.ecmaps.remesh(levels=2), "is in Edit Mode: leave it for Object Mode first")
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
    assert rob.data.name == mesh and len(rob.data.polygons) == 4 * 60, said


def test_the_largest_angles_the_panel_allows_are_accepted():
    """Found in review: 180 degrees, the panel's largest feature and corner
    angle, came to the core as 180.000005 (float32 radians) and was refused."""
    fresh_scene()
    ob = add_torus()
    s = bpy.context.scene.ecmaps
    s.feature_source, s.feature_angle, s.use_corner_angle, s.corner_angle = "ANGLE", math.pi, True, math.pi
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    assert _faces(ob.name + ".base") == 60


def test_an_edited_base_is_said():
    """Found by a user: moving a vertex of <name>.base and remeshing gave the
    remesh of the base as built, without a word."""
    fresh_scene()
    ob = add_torus()
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    with _Reports() as said:
        activate(ob)
        assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert not any("edited" in m for m in said), said
    base.data.vertices[0].co.z += 0.05
    with _Reports() as said:
        activate(base)
        assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert any("%s was edited since it was built" % base.name in m for m in said), said


def test_a_changed_source_is_said_and_rebuilt_only_on_request():
    fresh_scene()
    ob = add_torus()
    name = ob.name
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    first = bpy.data.objects[name + ".base"].data["ecmaps_map"]["id"]
    nb = _faces(name + ".base")
    ob.data.vertices[0].co.z += 0.05
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert bpy.data.objects[name + ".base"].data["ecmaps_map"]["id"] == first, "rebuilt without being asked"
    assert _faces(name + ".remesh") == 4 * nb
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces = False, 200
    with _Reports() as said:
        assert bpy.ops.ecmaps.remesh(levels=1, rebuild=True) == {"FINISHED"}
    assert bpy.data.objects[name + ".base"].data["ecmaps_map"]["id"] != first
    assert _faces(name + ".base") == nb, "a rebuild keeps the base's own settings"
    # Said as Build Base Domain says it (found by a user: the rebuild went unsaid).
    quads = len(ob.data.polygons)  # the torus primitive is all quads
    want = ("EC-MAPS: %s: %d triangles (%d faces) -> %d base triangles (built again: %s had changed since %s.base "
            "was built)" % (name, 2 * quads, quads, nb, name, name))
    assert any(want in m for m in said), (want, said)


def test_the_build_says_triangles_and_blenders_faces():
    """Found by a user: "Suzanne: 968 faces -> 36 base faces", where Blender
    shows 500 faces: the count is of the triangles it was split into."""
    fresh_scene()
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    with _Reports() as said:
        assert bpy.ops.ecmaps.build_base_domain(target_faces=100) == {"FINISHED"}
    want = "EC-MAPS: %s: 968 triangles (500 faces) -> %d base triangles" % (ob.name, _faces(ob.name + ".base"))
    assert any(m.endswith(want) for m in said), (want, said)


def test_maps_held_in_memory_are_bounded_and_released():
    storage = _module(".blender.storage")
    fresh_scene()
    names = []
    for i in range(4):
        ob = add_torus()
        ob.location.x = 3 * i
        names.append(ob.name)
        assert bpy.ops.ecmaps.build_base_domain(target_faces=50 + i) == {"FINISHED"}
        assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    prefs = bpy.context.preferences.addons[MODULE].preferences
    assert storage.cached_count() <= prefs.maps_kept, storage.cached_count()
    for ob in [o for o in bpy.data.objects if o.get("ecmaps_role") == "base"]:
        bpy.data.objects.remove(ob)
    for me in [m for m in bpy.data.meshes if m.users == 0]:
        bpy.data.meshes.remove(me)
    storage.prune()
    assert storage.cached_count() == 0


def test_the_threads_preference_reaches_the_core():
    """Edit > Preferences > Add-ons > EC-MAPS > Threads: parameterize() gets the
    count (read on the main thread, used in the worker), a map loaded from the
    .blend builds its inverse map with it, and the base and map are the ones
    every core gives (the core's result does not depend on the count)."""
    api = _module(".api")
    storage = _module(".blender.storage")
    # Fetched again after each fresh_scene(): reading the factory settings
    # frees the preferences an earlier handle points to.
    prefs = lambda: bpy.context.preferences.addons[MODULE].preferences  # noqa: E731
    assert prefs().threads == api.DEFAULTS["threads"]
    asked, real = [], api.parameterize

    def spy(*args, **kwargs):
        asked.append(kwargs.get("threads"))
        return real(*args, **kwargs)

    maps = {}
    api.parameterize = spy
    try:
        for n in (1, 0):
            fresh_scene()
            prefs().threads = n
            ob = add_torus()
            assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
            me = bpy.data.objects[ob.name + ".base"].data
            storage._cache.clear()  # as after reopening the file
            p = storage.load(me)
            assert p.threads == n, (p.threads, n)
            prefs().threads = 3  # changed later: a map held in memory follows it too
            assert storage.load(me) is p and p.threads == 3
            prefs().threads = n
            maps[n] = (p.base_vertices, p.base_faces, p.vertex_face, p.vertex_bary)
    finally:
        api.parameterize = real
        prefs().threads = api.DEFAULTS["threads"]
    assert asked == [1, 0], asked
    assert all(np.array_equal(a, b) for a, b in zip(maps[1], maps[0]))


def test_a_remesh_past_the_largest_is_refused_before_any_work():
    """Suzanne subdivided twice as its own base at 6 levels is 32M faces: Remesh
    ran Blender past 10 minutes and 2.7 GB without a word. A remesh of more
    faces than Preferences > Largest remesh is refused at once, naming the
    count, and nothing is made; a base not built yet is judged by its target."""
    prefs = lambda: bpy.context.preferences.addons[MODULE].preferences  # noqa: E731
    props = _module(".blender.props")
    assert prefs().max_remesh_faces == props.MAX_REMESH_FACES
    fresh_scene()
    ob = add_torus()
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels = False, 100, 3
    try:
        prefs().max_remesh_faces = 6000
        names = set(bpy.data.objects.keys())
        refused(lambda: bpy.ops.ecmaps.remesh(), "6,400 faces (100 base faces x 4^3)")  # no base yet: the target
        assert set(bpy.data.objects.keys()) == names, "a refused remesh made objects"
        assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
        base_faces = len(bpy.data.objects[ob.name + ".base"].data.polygons)
        refused(lambda: bpy.ops.ecmaps.remesh(), "(%d base faces x 4^3)" % base_faces)
        assert ob.name + ".remesh" not in bpy.data.objects
        # Make Multires builds as many faces: the same limit (it built 20M faces in 718 s unasked).
        refused(lambda: bpy.ops.ecmaps.multires(levels=3), "the Multires of %s would have" % ob.name)
        assert ob.name + ".multires" not in bpy.data.objects
        prefs().max_remesh_faces = 64 * base_faces
        assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
        assert len(bpy.data.objects[ob.name + ".remesh"].data.polygons) == 64 * base_faces
        # A base built in the same run may stop well above its target: judged again once built.
        fresh_scene()
        ob = add_torus()
        s = bpy.context.scene.ecmaps
        s.use_ratio, s.target_faces, s.levels = False, 1, 1  # the torus stops far above 1 face
        prefs().max_remesh_faces = 8
        names = set(bpy.data.objects.keys())
        refused(lambda: bpy.ops.ecmaps.remesh(), "Largest remesh")
        assert set(bpy.data.objects.keys()) == names, "a refused remesh made objects"
    finally:
        prefs().max_remesh_faces = props.MAX_REMESH_FACES


def test_a_renamed_source_keeps_its_base():
    """Renaming the source cut it off from its base: the next Remesh quietly
    built a new base from the panel's settings (an unexpected full rebuild),
    leaving the old results behind. A source whose mesh is exactly the one a
    base was built from follows its results under its new name; an edited
    one does not (it is another mesh now)."""
    fresh_scene()
    ob = add_torus()
    old = ob.name
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    base = bpy.data.objects[old + ".base"]
    nb = len(base.data.polygons)
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces = False, 200  # the panel now asks for another base
    ob.name = "Renamed"
    activate(ob)
    names = set(bpy.data.objects.keys())
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert set(bpy.data.objects.keys()) - names == {"Renamed.remesh"}, set(bpy.data.objects.keys()) - names
    assert _faces("Renamed.remesh") == 4 * nb
    assert _results("Renamed", "base") == [base] and _results(old, "base") == []
    assert bpy.ops.ecmaps.remesh(levels=2) == {"FINISHED"}  # into the same result
    assert _faces("Renamed.remesh") == 16 * nb and len(_results("Renamed", "remesh")) == 1
    # Renamed and edited: not that source any more; a base of its own is built.
    ob.name = "Edited"
    ob.data.vertices[0].co.x += 0.05
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert len(_results("Edited", "base")) == 1 and _results("Edited", "base")[0] != base
    assert _results("Renamed", "base") == [base]


def test_results_of_a_parented_object_follow_its_parent():
    """The results got the source's world matrix but no parent: moving the rig
    left them behind."""
    fresh_scene()
    bpy.ops.object.empty_add(location=(5.0, 0.0, 0.0))
    rig = bpy.context.active_object
    ob = add_torus()
    ob.parent = rig
    ob.matrix_parent_inverse = rig.matrix_world.inverted()
    bpy.context.view_layer.update()
    activate(ob)
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    made = [bpy.data.objects[ob.name + suffix] for suffix in (".base", ".remesh")]
    for r in made:
        assert r.parent == rig, r.name
        assert np.allclose(np.array(r.matrix_world), np.array(ob.matrix_world), atol=1e-6), r.name
    rig.location.x += 3.0
    bpy.context.view_layer.update()
    for r in made:
        assert np.allclose(np.array(r.matrix_world), np.array(ob.matrix_world), atol=1e-6), r.name


def test_results_take_the_sources_rotation_mode():
    """Found by a user: a source rotated by quaternion gave results whose
    rotation read in Euler angles (the same world matrix, other numbers in
    the N panel)."""
    fresh_scene()
    ob = add_torus()
    ob.rotation_mode = "QUATERNION"
    ob.rotation_quaternion = (0.9, 0.1, 0.3, 0.2)
    bpy.context.view_layer.update()
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    for suffix in (".base", ".remesh"):
        r = bpy.data.objects[ob.name + suffix]
        assert r.rotation_mode == "QUATERNION", (suffix, r.rotation_mode)
        assert np.allclose(np.array(r.matrix_world), np.array(ob.matrix_world), atol=1e-6), suffix
        q, want = np.array(r.rotation_quaternion), np.array(ob.rotation_quaternion)
        assert np.allclose(q / np.linalg.norm(q), want / np.linalg.norm(want), atol=1e-5), suffix


def test_esc_while_the_last_of_the_work_runs_is_honoured():
    """Esc sets the cancel flag; when the worker had already finished by the
    next timer event, the results were made anyway, with no word that the
    cancel was dropped."""
    operators = _module(".blender.operators")
    reports = []

    class Run(operators._LongRunning):  # the modal logic, without Blender's operator around it
        bl_idname = "ecmaps.test_run"

        def report(self, kinds, message):
            reports.append(message)

    class Event:
        def __init__(self, type_, value="NOTHING"):
            self.type, self.value = type_, value

    run = Run()
    run._jobs, run._timer = [], None
    run._worker = operators._Worker(lambda progress: [])
    run._worker.thread.start()
    run._worker.thread.join()  # the work is done ...
    assert run.modal(bpy.context, Event("ESC", "PRESS")) == {"RUNNING_MODAL"}  # ... when Esc comes in
    shown = []  # the status bar says it too (found by a user: a cancelled modal's reports are not shown)
    status, operators._status = operators._status, lambda context, text, seconds: shown.append(text)
    try:
        assert run.modal(bpy.context, Event("TIMER")) == {"CANCELLED"}
    finally:
        operators._status = status
    assert reports == ["EC-MAPS: cancelled; nothing was created"], reports
    assert shown == ["EC-MAPS: cancelled; nothing was created"], shown


def test_the_redo_panel_greys_uvs_for_loop_refine():
    """Found by a user: the Sidebar greys Carry UVs over for Loop refine, the
    redo panel offered it, and every redo then warned that it could not."""
    operators = _module(".blender.operators")
    rows = []

    class Row:
        active = True

        def prop(self, owner, name, **_):
            rows.append((name, self.active))

    class Layout:
        use_property_split = False

        def row(self):
            return Row()

        def prop(self, owner, name, **_):
            rows.append((name, True))

    class Remesh:  # the operator's properties, as the redo panel has them
        layout = Layout()
        OPTIONS = operators.ECMAPS_OT_remesh.OPTIONS
        levels, smooth, smooth_levels, transfer_uv, rebuild = 2, "REFINE", 1, True, False

    operators.ECMAPS_OT_remesh.draw(Remesh(), bpy.context)
    assert ("transfer_uv", False) in rows and ("levels", True) in rows and ("smooth_levels", True) in rows, rows
    rows.clear()
    Remesh.smooth = "LIMIT"
    operators.ECMAPS_OT_remesh.draw(Remesh(), bpy.context)
    assert ("transfer_uv", True) in rows and all(name != "smooth_levels" for name, _ in rows), rows


def test_mark_features_keeps_the_users_seams_and_reads_the_panel():
    fresh_scene()
    bpy.ops.mesh.primitive_cube_add()
    ob = bpy.context.active_object
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.subdivide(number_cuts=5)
    bpy.ops.object.mode_set(mode="OBJECT")
    me = ob.data
    flat = [e.index for e in me.edges
            if abs(me.vertices[e.vertices[0]].co.z - 1) < 1e-6 and abs(me.vertices[e.vertices[1]].co.z - 1) < 1e-6
            and max(max(abs(me.vertices[v].co.x), abs(me.vertices[v].co.y)) for v in e.vertices) < 0.9][:3]
    for e in flat:  # the user's own UV seams on the flat top
        me.edges[e].use_seam = True
    s = bpy.context.scene.ecmaps
    s.feature_angle = math.radians(100)  # the cube's edges (90 degrees) are not features at this angle
    assert bpy.ops.ecmaps.mark_features() == {"FINISHED"}
    assert sum(e.use_seam for e in me.edges) == len(flat), "the panel's angle was not used"
    s.feature_angle = math.radians(40)
    assert bpy.ops.ecmaps.mark_features() == {"FINISHED"}
    assert all(me.edges[e].use_seam for e in flat), "the user's seams were erased"
    assert sum(e.use_seam for e in me.edges) == 72 + len(flat)
    # Marks of their own: the attribute, seams untouched.
    s.feature_source = "ATTRIBUTE"
    for e in me.edges:
        e.use_seam = e.index in flat
    assert bpy.ops.ecmaps.mark_features() == {"FINISHED"}
    assert sum(e.use_seam for e in me.edges) == len(flat)
    attr = me.attributes["ecmaps_feature"]
    assert attr.domain == "EDGE" and sum(d.value for d in attr.data) == 72
    assert bpy.ops.ecmaps.build_base_domain(target_faces=40) == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    meta = __import__("json").loads(base.data["ecmaps_map"]["meta"])
    assert meta["settings"]["feature_source"] == "ATTRIBUTE"
    # Sharp edges as the home.
    s.feature_source = "SHARP"
    activate(ob)
    assert bpy.ops.ecmaps.mark_features() == {"FINISHED"}
    assert sum(e.use_edge_sharp for e in me.edges) == 72


def test_objects_the_addon_did_not_make_are_never_touched():
    fresh_scene()
    ob = add_torus()
    name = ob.name
    theirs = {}
    for role in ("base", "remesh", "patches"):
        mine = bpy.data.objects.new(name + "." + role, bpy.data.meshes.new("user_" + role))
        mine.data.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
        bpy.context.scene.collection.objects.link(mine)
        theirs[role] = mine.data.name
    activate(ob)
    for _ in range(2):  # a rerun replaces the add-on's results only
        assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
        assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
        assert bpy.ops.ecmaps.show_patches() == {"FINISHED"}
        activate(ob)
    for role, data in theirs.items():
        kept = bpy.data.objects.get(name + "." + role)
        assert kept is not None and kept.data.name == data and len(kept.data.polygons) == 1, role
        ours = _results(name, role)
        assert len(ours) == 1 and ours[0].name != name + "." + role, (role, [o.name for o in ours])
    # A result the user moved keeps its place on a rerun.
    remesh = _results(name, "remesh")[0]
    remesh.location.x += 5
    bpy.context.view_layer.update()
    moved = np.array(remesh.matrix_world)
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=2) == {"FINISHED"}
    assert np.allclose(np.array(_results(name, "remesh")[0].matrix_world), moved)
    assert len(_results(name, "remesh")[0].data.polygons) == 16 * len(_results(name, "base")[0].data.polygons)
    # Long names (the result's name is cut at 63 bytes): a rerun still finds its own result.
    for o in bpy.context.selected_objects:
        o.select_set(False)
    ob = add_torus()
    ob.name = "L" * 60
    activate(ob)
    for _ in range(3):
        assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
        activate(ob)
    assert len(_results(ob.name, "base")) == 1, [o.name for o in bpy.data.objects]


def test_the_remesh_keeps_the_look():
    """Materials per face, smooth shading and two UV maps reach the base and the remesh."""
    fresh_scene()
    ob = add_torus()
    me = ob.data
    for n in ("red", "blue"):
        mat = bpy.data.materials.new(n)
        me.materials.append(mat)
    centres = np.array([p.center.z for p in me.polygons])
    mat_index = (centres > 0).astype(np.int32)
    me.polygons.foreach_set("material_index", mat_index)
    me.polygons.foreach_set("use_smooth", np.ones(len(me.polygons), dtype=bool))
    first = np.empty(2 * len(me.loops), dtype=np.float32)
    me.uv_layers.active.data.foreach_get("uv", first)
    second = me.uv_layers.new(name="Second")
    second.data.foreach_set("uv", 0.5 * first)
    me.uv_layers.active = me.uv_layers[0]
    me.update()
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels, s.smooth = False, 100, 2, "NONE"
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    for suffix in (".base", ".remesh"):
        rm = bpy.data.objects[ob.name + suffix]
        assert [m.name for m in rm.data.materials] == ["red", "blue"], suffix
        idx = np.empty(len(rm.data.polygons), dtype=np.int32)
        rm.data.polygons.foreach_get("material_index", idx)
        assert 0.3 < idx.mean() < 0.7, (suffix, idx.mean())
        assert all(p.use_smooth for p in rm.data.polygons), suffix
    rm = bpy.data.objects[ob.name + ".remesh"]
    assert bpy.context.active_object == rm and rm.select_get()
    # Each remesh face's material is the one of the source face its centre lies on.
    idx = np.empty(len(rm.data.polygons), dtype=np.int32)
    rm.data.polygons.foreach_get("material_index", idx)
    z = np.array([p.center.z for p in rm.data.polygons])
    assert ((z > 0.02) == (idx == 1))[np.abs(z) > 0.02].mean() > 0.98
    names = [l.name for l in rm.data.uv_layers]
    assert names == [me.uv_layers[0].name, "Second"], names
    a = np.empty(2 * len(rm.data.loops), dtype=np.float32)
    b = np.empty(2 * len(rm.data.loops), dtype=np.float32)
    rm.data.uv_layers[0].data.foreach_get("uv", a)
    rm.data.uv_layers["Second"].data.foreach_get("uv", b)
    assert np.allclose(b, 0.5 * a, atol=1e-5) and np.ptp(a) > 0.5
    # Flat in, flat out.
    me.polygons.foreach_set("use_smooth", np.zeros(len(me.polygons), dtype=bool))
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert not any(p.use_smooth for p in bpy.data.objects[ob.name + ".remesh"].data.polygons)


def _vertex_co(me):
    co = np.empty(3 * len(me.vertices))
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def test_the_remesh_keeps_attributes_and_vertex_groups():
    """Found by a user: a remesh dropped colour attributes, other attributes
    and vertex groups. Values that are linear in the position come back as
    that function of the remesh vertex's position (it lies on the original);
    flags and whole numbers are the nearest vertex's or the face's own; what
    cannot be carried (edge attributes) is named."""
    fresh_scene()
    ob = add_torus()
    me = ob.data
    V = _vertex_co(me)
    lo, hi = V.min(axis=0), V.max(axis=0)
    unit = (V - lo) / (hi - lo)
    color = me.attributes.new("scan", "FLOAT_COLOR", "POINT")
    color.data.foreach_set("color", np.column_stack([unit, np.ones(len(V))]).astype(np.float32).ravel())
    me.attributes.new("height", "FLOAT", "POINT").data.foreach_set("value", V[:, 2].astype(np.float32))
    me.attributes.new("up", "BOOLEAN", "POINT").data.foreach_set("value", V[:, 2] > 0)
    loops = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("vertex_index", loops)
    me.attributes.new("flat", "FLOAT2", "CORNER").data.foreach_set("vector", V[loops, :2].astype(np.float32).ravel())
    me.attributes.new("part", "INT", "FACE").data.foreach_set("value", np.arange(len(me.polygons), dtype=np.int32))
    # A corner colour (generic in every Blender; a corner float2 is a UV map from 3.5 on) and a byte colour.
    wear = np.column_stack([unit[loops], np.full(len(loops), 0.5)]).astype(np.float32)
    me.attributes.new("wear", "FLOAT_COLOR", "CORNER").data.foreach_set("color", wear.ravel())
    me.attributes.new("paint", "BYTE_COLOR", "POINT").data.foreach_set(
        "color", np.column_stack([unit, np.ones(len(V))]).astype(np.float32).ravel())
    side = (np.array([p.center.x for p in me.polygons]) > 0).astype(np.int32)
    me.attributes.new("side", "INT8", "FACE").data.foreach_set("value", side)
    me.attributes.new("edge_wear", "FLOAT", "EDGE")
    # Marks cleared (in Blender 5 a layer of nothing but False stays): not named (found by a user).
    me.edges.foreach_set("use_seam", np.zeros(len(me.edges), dtype=bool))
    me.edges.foreach_set("use_edge_sharp", np.zeros(len(me.edges), dtype=bool))
    me.color_attributes.active_color = me.color_attributes["scan"]
    ramp = ob.vertex_groups.new(name="ramp")
    for i, w in enumerate(unit[:, 0]):
        ramp.add([i], float(w), "REPLACE")
    right = ob.vertex_groups.new(name="right")
    right.add([int(i) for i in np.flatnonzero(V[:, 0] > 0)], 1.0, "REPLACE")
    # Members of weight 0 (a mask's; found by a user: dropped).
    ob.vertex_groups.new(name="mask").add([int(i) for i in np.flatnonzero(V[:, 1] > 0)], 0.0, "REPLACE")
    me.update()
    before = snapshot(ob)
    carried, left = _module(".blender.mesh_bridge").read_attributes(me, {l.name for l in me.uv_layers})
    assert left == ["edge_wear (edge float)"], left
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels, s.smooth = False, 100, 2, "NONE"
    with _Reports() as said:
        assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    assert any("not carried over: edge_wear (edge float)" in m for m in said), said
    assert snapshot(ob) == before
    rob = bpy.data.objects[ob.name + ".remesh"]
    rm = rob.data
    R = _vertex_co(rm)
    got = np.empty(4 * len(R), dtype=np.float32)
    rm.attributes["scan"].data.foreach_get("color", got)
    want = (R - lo) / (hi - lo)
    assert np.abs(got.reshape(-1, 4)[:, :3] - want).max() < 1e-4
    assert rm.color_attributes.active_color.name == "scan"
    height = np.empty(len(R), dtype=np.float32)
    rm.attributes["height"].data.foreach_get("value", height)
    assert np.abs(height - R[:, 2]).max() < 1e-4
    up = np.empty(len(R), dtype=bool)
    rm.attributes["up"].data.foreach_get("value", up)
    clear = np.abs(R[:, 2]) > 0.1  # farther from z = 0 than an original edge is long
    assert clear.sum() > len(R) / 4 and (up == (R[:, 2] > 0))[clear].all()
    rloops = np.empty(len(rm.loops), dtype=np.int64)
    rm.loops.foreach_get("vertex_index", rloops)
    flat = np.empty(2 * len(rm.loops), dtype=np.float32)
    rm.attributes["flat"].data.foreach_get("vector", flat)
    assert rm.attributes["flat"].domain == "CORNER"
    assert np.abs(flat.reshape(-1, 2) - R[rloops, :2]).max() < 1e-4
    got = np.empty(4 * len(rm.loops), dtype=np.float32)
    rm.attributes["wear"].data.foreach_get("color", got)
    assert rm.attributes["wear"].domain == "CORNER"
    assert np.abs(got.reshape(-1, 4)[:, :3] - want[rloops]).max() < 1e-4
    got = np.empty(4 * len(R), dtype=np.float32)
    rm.attributes["paint"].data.foreach_get("color", got)
    assert rm.attributes["paint"].data_type == "BYTE_COLOR"
    assert np.abs(got.reshape(-1, 4)[:, :3] - want).max() < 0.02  # 8 bits, stored as sRGB
    side = np.empty(len(rm.polygons), dtype=np.int32)
    rm.attributes["side"].data.foreach_get("value", side)
    assert rm.attributes["side"].data_type == "INT8"
    x = np.array([p.center.x for p in rm.polygons])
    assert (side == (x > 0))[np.abs(x) > 0.2].all()  # its face's side, away from where the sides meet
    part = np.empty(len(rm.polygons), dtype=np.int32)
    rm.attributes["part"].data.foreach_get("value", part)
    centres = np.array([list(p.center) for p in me.polygons])
    rcentres = np.array([list(p.center) for p in rm.polygons])
    assert np.linalg.norm(centres[part] - rcentres, axis=1).max() < 0.25  # its own face's, nearby
    assert len(np.unique(part)) > len(rm.polygons) / 4
    assert "edge_wear" not in rm.attributes
    assert [g.name for g in rob.vertex_groups] == ["ramp", "right", "mask"]
    weights, member = np.zeros((len(R), 3)), np.zeros((len(R), 3), dtype=bool)
    for v in rm.vertices:
        for g in v.groups:
            weights[v.index, g.group], member[v.index, g.group] = g.weight, True
    clear = np.abs(R[:, 1]) > 0.2  # farther from y = 0 than an original edge is long
    assert (member[:, 2] == (R[:, 1] > 0))[clear].all() and not weights[:, 2].any()
    assert np.abs(weights[:, 0] - (R[:, 0] - lo[0]) / (hi[0] - lo[0])).max() < 1e-3
    away = np.abs(R[:, 0]) > 0.2  # farther from x = 0 than an original edge is long
    assert (weights[:, 1] == (R[:, 0] > 0))[away].all()
    # A rerun keeps one set of groups.
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert [g.name for g in bpy.data.objects[ob.name + ".remesh"].vertex_groups] == ["ramp", "right", "mask"]
    # Loop limit: the same points of the original, so everything is carried.
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1, smooth="LIMIT") == {"FINISHED"}
    rm = bpy.data.objects[ob.name + ".remesh"].data
    assert {"scan", "height", "up", "wear", "paint", "part", "side"} <= set(rm.attributes.keys())
    # Loop refine: its new vertices have no point of the original; face values still come.
    activate(ob)
    with _Reports() as said:
        assert bpy.ops.ecmaps.remesh(levels=1, smooth="REFINE") == {"FINISHED"}
    rob = bpy.data.objects[ob.name + ".remesh"]
    assert {"part", "side"} <= set(rob.data.attributes.keys()) and "scan" not in rob.data.attributes
    assert len(rob.vertex_groups) == 0
    assert any("not carried over" in m and "scan" in m and "vertex groups" in m and "Loop refine" in m
               for m in said), said


def test_a_reordered_source_carries_nothing_by_index():
    """Found by a user: Sort Mesh Elements (or Rotate Edge) keeps the counts,
    and the next remesh over the stale base read every colour and weight of
    the wrong vertex (1600 of 1600 wrong). Now nothing is carried, and said."""
    fresh_scene()
    ob = add_torus()
    me = ob.data
    me.attributes.new("height", "FLOAT", "POINT").data.foreach_set("value", _vertex_co(me)[:, 2].astype(np.float32))
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels, s.smooth = False, 100, 1, "NONE"
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    bpy.ops.object.select_all(action="DESELECT")
    activate(ob)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.sort_elements(type="REVERSE", elements={"VERT", "FACE"})
    bpy.ops.object.mode_set(mode="OBJECT")
    activate(ob)
    with _Reports() as said:
        assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    assert any("faces no longer match" in m for m in said), said
    rm = bpy.data.objects[ob.name + ".remesh"].data
    assert "height" not in rm.attributes
    # Only moved (the same vertices and faces): still carried, and right.
    me.vertices[0].co.x += 0.01
    activate(ob)
    assert bpy.ops.ecmaps.remesh(rebuild=True) == {"FINISHED"}
    me.vertices[0].co.x -= 0.02
    activate(ob)
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    rm = bpy.data.objects[ob.name + ".remesh"].data
    height = np.empty(len(rm.vertices), dtype=np.float32)
    rm.attributes["height"].data.foreach_get("value", height)
    assert np.abs(height - _vertex_co(rm)[:, 2]).max() < 1e-4


def test_the_remesh_of_a_rigged_mesh_follows_the_rig():
    """Found by a user: the remesh was parented to the armature but had no
    Armature modifier, so posed it was up to 1.79 away from the posed source."""
    fresh_scene()
    # An open tube of 21 rings (fine along its length, so that the source
    # itself bends smoothly with the bone).
    around, rings = 24, 21
    t = 2 * np.pi * np.arange(around) / around
    V = [(0.5 * math.cos(a), 0.5 * math.sin(a), -1.0 + 2.0 * k / (rings - 1)) for k in range(rings) for a in t]
    F = []
    for k in range(rings - 1):
        for i in range(around):
            a, b = k * around + i, k * around + (i + 1) % around
            F += [(a, b, b + around), (a, b + around, a + around)]
    me = bpy.data.meshes.new("Tube")
    me.from_pydata(V, [], F)
    me.update()
    ob = bpy.data.objects.new("Tube", me)
    bpy.context.scene.collection.objects.link(ob)
    arm_data = bpy.data.armatures.new("Rig")
    rig = bpy.data.objects.new("Rig", arm_data)
    bpy.context.scene.collection.objects.link(rig)
    activate(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    lower = arm_data.edit_bones.new("Lower")
    lower.head, lower.tail = (0.0, 0.0, -1.0), (0.0, 0.0, 0.0)
    bone = arm_data.edit_bones.new("Bone")
    bone.head, bone.tail = (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    bpy.ops.object.mode_set(mode="OBJECT")
    # Weights that sum to 1 over the bones, as a rig's do (Blender divides by the sum).
    up = np.clip(_vertex_co(ob.data)[:, 2] + 0.5, 0.0, 1.0)
    for name, weights in (("Bone", up), ("Lower", 1.0 - up)):
        group = ob.vertex_groups.new(name=name)
        for i, w in enumerate(weights):
            if w > 0:
                group.add([i], float(w), "REPLACE")
    ob.vertex_groups.new(name="locked").lock_weight = True
    ob.vertex_groups.active_index = 0
    mod = ob.modifiers.new("Armature", "ARMATURE")
    mod.object = rig
    ob.parent = rig
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels, s.smooth, s.use_evaluated = False, 60, 2, "NONE", False
    activate(ob)
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    rob = bpy.data.objects[ob.name + ".remesh"]
    assert [(m.type, m.object) for m in rob.modifiers] == [("ARMATURE", rig)]
    assert [g.lock_weight for g in rob.vertex_groups] == [False, False, True] and rob.vertex_groups.active_index == 0
    rig.pose.bones["Bone"].rotation_mode = "XYZ"
    rig.pose.bones["Bone"].rotation_euler = (0.8, 0.0, 0.0)
    bpy.context.view_layer.update()
    from mathutils.bvhtree import BVHTree

    depsgraph = bpy.context.evaluated_depsgraph_get()
    posed = ob.evaluated_get(depsgraph)
    tree = BVHTree.FromObject(posed, depsgraph)
    moved = rob.evaluated_get(depsgraph).to_mesh()
    try:
        gap = max(tree.find_nearest(v.co)[3] for v in moved.vertices)
    finally:
        rob.evaluated_get(depsgraph).to_mesh_clear()
    assert gap < 0.05, gap  # posed, the remesh lies on the posed source (was 1.79 off)
    activate(ob)
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}  # a rerun keeps one modifier
    assert [m.type for m in bpy.data.objects[ob.name + ".remesh"].modifiers] == ["ARMATURE"]


def test_the_remesh_keeps_shape_keys():
    """Found by a user: a remesh of a mesh with shape keys had none. Each key
    comes back with its settings, as the remesh's vertices plus the key's
    offset there; offsets linear in the position come back exactly."""
    fresh_scene()
    ob = add_torus()
    V = _vertex_co(ob.data)
    ob.vertex_groups.new(name="mask")
    ob.shape_key_add(name="Basis", from_mix=False)
    up = ob.shape_key_add(name="Up", from_mix=False)
    lift = np.column_stack([0 * V[:, 0], 0 * V[:, 0], 0.2 * V[:, 0]])
    up.data.foreach_set("co", (V + lift).astype(np.float32).ravel())
    wide = ob.shape_key_add(name="Wide", from_mix=False)
    wide.data.foreach_set("co", (V * [1.5, 1.0, 1.0]).astype(np.float32).ravel())
    wide.relative_key = up
    wide.slider_min, wide.slider_max, wide.value, wide.vertex_group = -1.0, 2.0, 1.5, "mask"
    up.value, up.mute = 0.25, True
    ob.active_shape_key_index = 1
    # Wide animated from 0 to 2 (found by a user: in Blender 5.2 the remesh's keys stood still).
    for frame, value in ((1, 0.0), (21, 2.0)):
        wide.value = value
        wide.keyframe_insert("value", frame=frame)
    bpy.context.scene.frame_set(11)
    before = snapshot(ob)
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels, s.smooth, s.use_evaluated = False, 120, 2, "NONE", False
    activate(ob)
    assert bpy.ops.ecmaps.remesh() == {"FINISHED"}
    assert snapshot(ob) == before
    rob = bpy.data.objects[ob.name + ".remesh"]
    blocks = rob.data.shape_keys.key_blocks
    assert [b.name for b in blocks] == ["Basis", "Up", "Wide"]
    assert [b.relative_key.name for b in blocks] == ["Basis", "Basis", "Up"]
    assert (blocks["Wide"].slider_min, blocks["Wide"].slider_max) == (-1.0, 2.0)
    assert abs(blocks["Wide"].value - 1.0) < 1e-5, blocks["Wide"].value  # the value at frame 11
    assert blocks["Wide"].vertex_group == "mask" and blocks["Up"].mute and abs(blocks["Up"].value - 0.25) < 1e-6
    assert rob.active_shape_key_index == 1
    for frame, value in ((1, 0.0), (21, 2.0), (11, 1.0)):  # it plays the source's action
        bpy.context.scene.frame_set(frame)
        assert abs(blocks["Wide"].value - value) < 1e-5 and abs(wide.value - value) < 1e-5, (frame, blocks["Wide"].value)
    R = _vertex_co(rob.data)
    for b, expect in (("Basis", R), ("Up", R + np.column_stack([0 * R[:, 0], 0 * R[:, 0], 0.2 * R[:, 0]])),
                      ("Wide", R * [1.5, 1.0, 1.0])):
        co = np.empty(3 * len(R))
        blocks[b].data.foreach_get("co", co)
        assert np.abs(co.reshape(-1, 3) - expect).max() < 1e-4, b  # linear offsets, exact on the surface
    with _Reports() as said:  # Loop refine's new vertices have no points: said
        assert bpy.ops.ecmaps.remesh(smooth="REFINE") == {"FINISHED"}
    assert any("shape keys" in line and "not carried" in line for line in said), said
    assert bpy.data.objects[ob.name + ".remesh"].data.shape_keys is None
    # Strips in the NLA come too (found by a user: dropped without a word): pushed down, at twice
    # the speed from frame 1, the key reaches 2 at frame 11.
    track = ob.data.shape_keys.animation_data.nla_tracks.new()
    track.name = "Wide track"
    strip = track.strips.new("wide", 1, ob.data.shape_keys.animation_data.action)
    strip.scale = 0.5
    ob.data.shape_keys.animation_data.action = None
    assert bpy.ops.ecmaps.remesh(smooth="NONE") == {"FINISHED"}
    anim = bpy.data.objects[ob.name + ".remesh"].data.shape_keys.animation_data
    assert [t.name for t in anim.nla_tracks] == ["Wide track"] and anim.action is None
    got = [(st.name, st.scale, st.frame_start) for st in anim.nla_tracks[0].strips]
    assert got == [(strip.name, 0.5, 1.0)], got
    remesh_wide = bpy.data.objects[ob.name + ".remesh"].data.shape_keys.key_blocks["Wide"]
    for frame, value in ((1, 0.0), (11, 2.0), (6, 1.0)):
        bpy.context.scene.frame_set(frame)
        assert abs(remesh_wide.value - value) < 1e-4 and abs(wide.value - value) < 1e-4, (frame, remesh_wide.value)
    # The evaluated mesh has the keys applied: said too.
    activate(ob)
    assert bpy.ops.ecmaps.build_base_domain(use_evaluated=True) == {"FINISHED"}
    activate(ob)
    with _Reports() as said:
        assert bpy.ops.ecmaps.remesh(smooth="NONE") == {"FINISHED"}
    assert any("shape keys are applied as shown" in line for line in said), said
    assert bpy.data.objects[ob.name + ".remesh"].data.shape_keys is None


def test_an_evaluated_source_blender_did_not_evaluate_is_refused():
    """Found by a user: with Evaluated mesh ticked, a source disabled in
    viewports (the monitor icon) was read without its modifiers, silently,
    then called changed, and its UVs and groups were not carried."""
    fresh_scene()
    ob = add_torus()
    ob.modifiers.new("sub", "SUBSURF").levels = 1
    with _Reports() as said:
        assert bpy.ops.ecmaps.build_base_domain(target_faces=60, use_evaluated=True) == {"FINISHED"}
    assert not any("disabled in viewports" in line for line in said), said
    ob.hide_viewport = True  # the source put away; its base remeshed: refused, nothing made
    activate(bpy.data.objects[ob.name + ".base"])
    refused(lambda: bpy.ops.ecmaps.remesh(levels=1), "is disabled in viewports (or its collection is excluded)")
    assert ob.name + ".remesh" not in bpy.data.objects


def test_the_panels_reading_ticks_on_a_built_base_are_said():
    """Found by a user: with a base built, ticking Evaluated mesh (or Repair)
    in the panel and remeshing used the base as built without a word."""
    fresh_scene()
    ob = add_torus()
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.use_evaluated = False, 60, False
    assert bpy.ops.ecmaps.build_base_domain() == {"FINISHED"}
    s.use_evaluated = True
    activate(ob)
    with _Reports() as said:
        assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    s.use_evaluated = False
    assert any("was built with Evaluated mesh off, not as the panel says" in m for m in said), said


def test_an_edit_mode_edit_is_used_and_the_mode_kept():
    import bmesh

    fresh_scene()
    ob = add_torus()
    bpy.ops.object.mode_set(mode="EDIT")
    bm = bmesh.from_edit_mesh(ob.data)
    for v in bm.verts:
        v.co *= 2.0
    bmesh.update_edit_mesh(ob.data)
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    assert ob.mode == "EDIT" and bpy.context.active_object == ob
    base = bpy.data.objects[ob.name + ".base"]
    co = np.empty(3 * len(base.data.vertices))
    base.data.vertices.foreach_get("co", co)
    assert np.abs(co).max() > 2.0, "the edit in progress was not read"  # the torus reaches 1.25, scaled 2.5
    # The result is not selected: Tab out and in would make it edited too (found by a user).
    assert not base.select_get() and not base.hide_get()
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert not bpy.data.objects[ob.name + ".remesh"].select_get()
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.object.mode_set(mode="EDIT")
    assert bpy.data.objects[ob.name + ".remesh"].mode == "OBJECT" and base.mode == "OBJECT"
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}
    assert bpy.ops.ecmaps.mark_features(angle=math.radians(10)) == {"FINISHED"}
    assert ob.mode == "EDIT", "Mark Features left Edit Mode"
    bpy.ops.object.mode_set(mode="OBJECT")
    assert sum(e.use_seam for e in ob.data.edges) > 0


def test_several_selected_objects_are_each_processed():
    fresh_scene()
    a = add_torus()
    b = add_torus()
    b.location.x += 4
    a.select_set(True)
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    assert len(_results(a.name, "base")) == 1 and len(_results(b.name, "base")) == 1
    assert bpy.context.active_object == _results(b.name, "base")[0]
    assert bpy.ops.ecmaps.remesh(levels=1) == {"FINISHED"}  # the two bases selected: both remeshed
    assert len(_results(a.name, "remesh")) == 1 and len(_results(b.name, "remesh")) == 1


def test_the_evaluated_mesh_on_request():
    fresh_scene()
    ob = add_torus()
    ob.modifiers.new("sub", "SUBSURF").levels = 1
    import json

    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    meta = json.loads(bpy.data.objects[ob.name + ".base"].data["ecmaps_map"]["meta"])
    assert meta["input_triangles"] == 2 * len(ob.data.polygons)  # the data as is
    activate(ob)
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60, use_evaluated=True) == {"FINISHED"}
    meta = json.loads(bpy.data.objects[ob.name + ".base"].data["ecmaps_map"]["meta"])
    assert meta["input_triangles"] == 8 * len(ob.data.polygons)  # subdivided once: 4 quads, 8 triangles each


def test_findable_poll_menus_descriptions_preferences():
    fresh_scene()
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    bpy.context.scene.collection.objects.link(cam)
    activate(cam)
    for op in (bpy.ops.ecmaps.build_base_domain, bpy.ops.ecmaps.remesh, bpy.ops.ecmaps.show_patches,
               bpy.ops.ecmaps.mark_features, bpy.ops.ecmaps.select_defects, bpy.ops.ecmaps.toggle_source):
        assert not op.poll(), op
    add_torus()
    assert bpy.ops.ecmaps.build_base_domain.poll() and bpy.ops.ecmaps.mark_features.poll()
    for menu in ("VIEW3D_MT_object", "VIEW3D_MT_edit_mesh"):
        drawn = getattr(bpy.types, menu)._dyn_ui_initialize()
        assert any(getattr(f, "__name__", "") == "menu_entry" for f in drawn), menu
    assert hasattr(bpy.types, "ECMAPS_MT_menu")
    for op in ("build_base_domain", "remesh", "show_patches", "mark_features", "select_defects", "toggle_source"):
        rna = getattr(bpy.ops.ecmaps, op).get_rna_type()
        assert rna.description, op
        for p in rna.properties:
            if p.identifier != "rna_type":
                assert p.description, (op, p.identifier)
    for p in bpy.context.scene.ecmaps.bl_rna.properties:
        if p.identifier not in ("rna_type", "name"):
            assert p.description, p.identifier
    prefs = bpy.context.preferences.addons[MODULE].preferences
    assert prefs is not None and prefs.maps_kept >= 1 and prefs.curve_bevel > 0


def test_the_refusal_is_about_its_object():
    fresh_scene()
    me = bpy.data.meshes.new("fin")
    me.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)], [],
                   [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    fin = bpy.data.objects.new("fin", me)
    bpy.context.scene.collection.objects.link(fin)
    activate(fin)
    refused(bpy.ops.ecmaps.build_base_domain, "non-manifold edge")
    s = bpy.context.scene.ecmaps
    assert s.last_error_object == "fin"
    ob = add_torus()  # another object: its run does not clear fin's refusal, fin's fixed run does
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    assert s.last_error_object == "fin"
    activate(fin)
    assert bpy.ops.ecmaps.build_base_domain(repair=True, target_faces=4) == {"FINISHED"}
    assert s.last_error == "" and s.last_error_object == ""
    assert ob.name + ".base" in bpy.data.objects


def main():
    install()
    assert hasattr(bpy.types.Scene, "ecmaps")
    run([v for k, v in sorted(globals().items()) if k.startswith("test_")], "blender")


main()

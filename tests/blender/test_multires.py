"""Make Multires (ecmaps.multires) in real Blender, installed as test_addon.py does:

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_multires.py -- LEGACY_ZIP
    <python with bpy 4.5 or 5.2> tests/blender/test_multires.py -- ZIP [--extension]

Suzanne subdivided twice, a 200-face base, 3 levels: the top level lies on
the original surface and covers it, facing its way; a Multires with no
displacements (the base's Catmull-Clark surface) is shown to fail the same
check. Fandisk with 40-degree features: level 1 keeps the feature edges sharp,
and the same mesh without creases does not."""
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree
from mathutils.kdtree import KDTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import AS_EXTENSION, MODULE, ZIP, fresh_scene, install, run  # noqa: E402
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def activate(ob):
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)


def arrays(me):
    """(vertices (n,3), polygons as lists, polygon normals (m,3)) of a mesh."""
    co = np.empty(3 * len(me.vertices))
    me.vertices.foreach_get("co", co)
    normals = np.empty(3 * len(me.polygons))
    me.polygons.foreach_get("normal", normals)
    return co.reshape(-1, 3), [tuple(p.vertices) for p in me.polygons], normals.reshape(-1, 3)


def triangles(me):
    """The original surface as the add-on reads it (Blender's loop triangles): (vertices, triangles, normals)."""
    me.calc_loop_triangles()
    co = np.empty(3 * len(me.vertices))
    me.vertices.foreach_get("co", co)
    tris = np.empty(3 * len(me.loop_triangles), dtype=np.int64)
    me.loop_triangles.foreach_get("vertices", tris)
    normals = np.empty(3 * len(me.loop_triangles))
    me.loop_triangles.foreach_get("normal", normals)
    return co.reshape(-1, 3), tris.reshape(-1, 3).tolist(), normals.reshape(-1, 3)


def level(ob, n):
    """The mesh of ob's Multires at level n (viewport levels), as arrays."""
    mod = next(m for m in ob.modifiers if m.type == "MULTIRES")
    keep = mod.levels
    mod.levels = n
    dg = bpy.context.evaluated_depsgraph_get()
    dg.update()
    ev = ob.evaluated_get(dg)
    me = ev.to_mesh()
    try:
        out = arrays(me)
    finally:
        ev.to_mesh_clear()
        mod.levels = keep
    return out


def diagonal(V):
    return float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))


def bvh(V, P):
    return BVHTree.FromPolygons(np.asarray(V).tolist(), [[int(i) for i in p] for p in P], epsilon=0.0)


def distances_to(tree, points):
    return np.array([(tree.find_nearest(Vector(p))[3]) for p in points])


def surface_checks(src_me, V, P, N):
    """(max distance of V to the original, max distance of the original's
    vertices to (V, P), fraction of faces facing against the original)."""
    SV, SP, SN = triangles(src_me)
    original = bvh(SV, SP)
    on = distances_to(original, V)
    cover = distances_to(bvh(V, P), SV)
    centres = np.array([V[list(p)].mean(axis=0) for p in P])
    nearest = [original.find_nearest(Vector(c))[2] for c in centres]
    against = (np.einsum("ij,ij->i", N, SN[nearest]) < 0).mean()
    return on.max(), cover.max(), against


def test_suzanne_multires_reproduces_the_original():
    fresh_scene()
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    sub = ob.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = 2
    bpy.ops.object.modifier_apply(modifier=sub.name)
    assert bpy.ops.ecmaps.multires(levels=3, target_faces=200) == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    mr = bpy.data.objects[ob.name + ".multires"]
    assert mr.get("ecmaps_role") == "multires" and mr.get("ecmaps_source") == ob.name
    mods = [m for m in mr.modifiers if m.type == "MULTIRES"]
    assert len(mods) == 1 and mods[0].total_levels == 3 and mods[0].levels == 3, mods
    BV, BP, _ = arrays(base.data)
    MV, MP, _ = arrays(mr.data)
    assert 150 <= len(BP) <= 200 and MP == BP and np.allclose(MV, BV), (len(BP), len(MP))
    V, P, N = level(mr, 3)
    assert len(P) == 3 * 16 * len(BP), (len(P), len(BP))
    diag = diagonal(arrays(ob.data)[0])
    on, cover, against = surface_checks(ob.data, V, P, N)
    print("suzanne: top level %d faces: on the original within %.2e diag, covers it within %.2e diag, "
          "%.3f%% facing against" % (len(P), on / diag, cover / diag, 100 * against))
    assert on <= 1e-4 * diag, on / diag
    assert cover <= 0.01 * diag, cover / diag
    assert against <= 0.005, against
    # The lower levels differ from the top (smooth, coarser), level 0 is the base.
    V0, P0, _ = level(mr, 0)
    assert len(P0) == len(BP) and np.allclose(V0, BV, atol=1e-5)
    # Without displacements (a Multires subdivided alone) the top level is the
    # base's Catmull-Clark surface, far off the original: the check above fails.
    plain = bpy.data.objects.new("plain", base.data.copy())
    bpy.context.scene.collection.objects.link(plain)
    mod = plain.modifiers.new("Multires", "MULTIRES")
    with bpy.context.temp_override(object=plain, active_object=plain, selected_objects=[plain],
                                   selected_editable_objects=[plain]):
        for _ in range(3):
            bpy.ops.object.multires_subdivide(modifier=mod.name, mode="CATMULL_CLARK")
    V, P, N = level(plain, 3)
    off = surface_checks(ob.data, V, P, N)[0]
    print("suzanne: with no displacements the top level is %.2e diag off" % (off / diag))
    assert off > 100 * 1e-4 * diag, off / diag
    # Run again: replaces the object in place, still one Multires.
    assert bpy.ops.ecmaps.multires(levels=2) == {"FINISHED"}
    assert len([o for o in bpy.data.objects if o.get("ecmaps_role") == "multires"]) == 1
    mods = [m for m in bpy.data.objects[ob.name + ".multires"].modifiers if m.type == "MULTIRES"]
    assert len(mods) == 1 and mods[0].total_levels == 2


def read_off(path):
    with open(path) as f:
        words = [w for line in f for w in line.split("#")[0].split()]
    assert words[0] == "OFF"
    nv, nf = int(words[1]), int(words[2])
    at = 4
    V = np.array(words[at:at + 3 * nv], dtype=float).reshape(-1, 3)
    at += 3 * nv
    F = []
    for _ in range(nf):
        k = int(words[at])
        F.append(tuple(int(w) for w in words[at + 1:at + 1 + k]))
        at += 1 + k
    return V, F


def feature_dihedrals(ob):
    """Dihedral angles (degrees) at level 1 across the halves of the base's creased edges."""
    me = ob.data
    if bpy.app.version >= (4, 0, 0):
        crease = np.zeros(len(me.edges))
        me.attributes["crease_edge"].data.foreach_get("value", crease)
    else:
        crease = np.empty(len(me.edges))
        me.edges.foreach_get("crease", crease)
    BV = arrays(me)[0]
    edges = [tuple(e.vertices) for e, c in zip(me.edges, crease) if c > 0.99]
    # The level-1 vertex of each base vertex and edge midpoint, from a flat (Simple) copy of the same topology.
    flat = bpy.data.objects.new("flat", me.copy())
    bpy.context.scene.collection.objects.link(flat)
    mod = flat.modifiers.new("Multires", "MULTIRES")
    with bpy.context.temp_override(object=flat, active_object=flat, selected_objects=[flat],
                                   selected_editable_objects=[flat]):
        bpy.ops.object.multires_subdivide(modifier=mod.name, mode="SIMPLE")
    FV = level(flat, 1)[0]
    kd = KDTree(len(FV))
    for i, v in enumerate(FV):
        kd.insert(Vector(v), i)
    kd.balance()

    def at(p):
        return kd.find(Vector(p))[1]

    V, P, N = level(ob, 1)
    faces_of = {}
    for f, poly in enumerate(P):
        for a, b in zip(poly, poly[1:] + poly[:1]):
            faces_of.setdefault(frozenset((a, b)), []).append(f)
    angles = []
    for a, b in edges:
        m = at((BV[a] + BV[b]) / 2)
        for half in ((at(BV[a]), m), (m, at(BV[b]))):
            fs = faces_of.get(frozenset(half), [])
            if len(fs) == 2:
                c = float(np.clip(np.dot(N[fs[0]], N[fs[1]]), -1.0, 1.0))
                angles.append(math.degrees(math.acos(c)))
    bpy.data.objects.remove(flat)
    return np.array(angles), len(edges)


def test_fandisk_feature_edges_stay_sharp_at_level_1():
    fresh_scene()
    V, F = read_off(os.path.join(ROOT, "data", "fandisk.off"))
    me = bpy.data.meshes.new("fandisk")
    me.from_pydata(V.tolist(), [], F)
    me.update()
    ob = bpy.data.objects.new("fandisk", me)
    bpy.context.scene.collection.objects.link(ob)
    activate(ob)
    s = bpy.context.scene.ecmaps
    s.use_seams, s.feature_source = True, "ATTRIBUTE"
    assert bpy.ops.ecmaps.mark_features(angle=math.radians(40.0), target="ATTRIBUTE") == {"FINISHED"}
    assert bpy.ops.ecmaps.multires(levels=3, target_faces=300) == {"FINISHED"}
    mr = bpy.data.objects["fandisk.multires"]
    angles, creased = feature_dihedrals(mr)
    print("fandisk: %d creased base edges, level-1 dihedral across them: min %.1f, median %.1f degrees"
          % (creased, angles.min(), np.median(angles)))
    assert creased >= 30 and len(angles) >= 0.95 * 2 * creased, (creased, len(angles))
    assert angles.min() > 30.0, angles.min()
    diag = diagonal(V)
    TV, TP, TN = level(mr, 3)
    on = surface_checks(ob.data, TV, TP, TN)[0]
    print("fandisk: top level on the original within %.2e diag" % (on / diag))
    assert on <= 1e-4 * diag, on / diag
    # Without the creases level 1 rounds the features off.
    mod = next(m for m in mr.modifiers if m.type == "MULTIRES")
    mod.use_creases = False
    soft = feature_dihedrals(mr)[0]
    print("fandisk: without creases: min %.1f, median %.1f degrees" % (soft.min(), np.median(soft)))
    assert soft.min() < 30.0, soft.min()


def test_a_refused_mesh_creates_nothing():
    fresh_scene()
    me = bpy.data.meshes.new("fin")  # three faces on one edge: non-manifold
    me.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)], [],
                   [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    fin = bpy.data.objects.new("fin", me)
    bpy.context.scene.collection.objects.link(fin)
    activate(fin)
    try:
        bpy.ops.ecmaps.multires()
    except RuntimeError as e:
        assert "non-manifold edge" in str(e), str(e)
    else:
        raise AssertionError("the non-manifold mesh was not refused")
    assert [o.name for o in bpy.data.objects] == ["fin"]


def test_the_base_that_is_built_is_used():
    fresh_scene()
    bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16)
    ob = bpy.context.active_object
    assert bpy.ops.ecmaps.build_base_domain(target_faces=60) == {"FINISHED"}
    base = bpy.data.objects[ob.name + ".base"]
    nb, map_id = len(base.data.polygons), base.data["ecmaps_map"]["id"]
    activate(ob)
    assert bpy.ops.ecmaps.multires(levels=1, target_faces=200) == {"FINISHED"}  # the target is for a new base
    mr = bpy.data.objects[ob.name + ".multires"]
    assert len(mr.data.polygons) == nb and base.data["ecmaps_map"]["id"] == map_id
    assert len([o for o in bpy.data.objects if o.get("ecmaps_role") == "base"]) == 1


def test_edit_mode():
    """From the source in Edit Mode it works and Edit Mode stays; with the multires itself in Edit Mode
    (both selected when Tab was pressed) the rerun is refused, not crashed, and runs once it is left."""
    fresh_scene()
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    bpy.ops.object.mode_set(mode="EDIT")
    assert bpy.ops.ecmaps.multires(levels=2, target_faces=200) == {"FINISHED"}
    assert bpy.context.active_object == ob and ob.mode == "EDIT"
    bpy.ops.object.mode_set(mode="OBJECT")
    mr = bpy.data.objects[ob.name + ".multires"]
    mr.select_set(True)
    activate(ob)
    mr.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    assert mr.mode == "EDIT"
    try:
        bpy.ops.ecmaps.multires(levels=3)
    except RuntimeError as e:
        assert "Edit Mode" in str(e), str(e)
    else:
        raise AssertionError("the rerun into a multires in Edit Mode was not refused")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert bpy.ops.ecmaps.multires(levels=3) == {"FINISHED"}
    assert [m.total_levels for m in mr.modifiers if m.type == "MULTIRES"] == [3]


def test_multires_is_in_the_menu_and_described():
    fresh_scene()
    rna = bpy.ops.ecmaps.multires.get_rna_type()
    assert rna.description
    assert rna.properties["levels"].default == 3 and rna.properties["levels"].hard_max == 6
    import importlib
    ops = importlib.import_module(MODULE + ".blender.operators")
    import inspect
    assert '"ecmaps.multires"' in inspect.getsource(ops.ECMAPS_MT_menu.draw)


def main():
    install()
    run([v for k, v in sorted(globals().items()) if k.startswith("test_")], "blender")


main()

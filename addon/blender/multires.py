"""Make Multires: the base domain as a mesh with a Multires modifier whose top
level reproduces the original surface through the map (issue #17).

Multires splits each base triangle into three quads and each quad into a
2^(L-1) grid. Subdivided with Simple, the top level's vertices lie on the flat
base faces, so each is a parameter point (base face + barycentrics), and
Parameterization.to_surface() gives its point on the original surface:

1. a temporary copy of the base, Multires subdivided `levels` times with
   Simple; its evaluated top level is read (topology and flat positions);
2. each top-level quad's centre is located on the base (a BVH of the flat
   base triangles; a quad lies inside one base triangle), its vertices take
   that triangle and their barycentrics in it;
3. the result: the base mesh, its feature edges creased (so the lower levels
   keep them sharp), a Multires modifier subdivided `levels` times with
   Catmull-Clark (smooth lower levels), then reshaped from a mesh with the top
   level's topology and vertex order holding the points on the surface.

Everything here runs in the main thread (bpy operators), after the worker
has built the map."""
import bpy
import numpy as np

from . import mesh_bridge

MODIFIER = "Multires"


def _override(context, ob, others=()):
    obs = [ob] + list(others)
    return context.temp_override(object=ob, active_object=ob, selected_objects=obs,
                                 selected_editable_objects=obs)


def _subdivide(context, ob, levels, mode):
    mod = ob.modifiers.new(MODIFIER, "MULTIRES")
    with _override(context, ob):
        for _ in range(levels):
            if bpy.ops.object.multires_subdivide(modifier=mod.name, mode=mode) != {"FINISHED"}:
                raise RuntimeError("Multires subdivide (%s) failed" % mode)
    return mod


def _coords(me):
    co = np.empty(3 * len(me.vertices), dtype=np.float64)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def set_creases(me, pairs):
    """Edge crease 1 on the edges of me joining the vertex pairs (k,2); 0 elsewhere."""
    crease = mesh_bridge.edges_between(me, pairs).astype(np.float32)
    if bpy.app.version >= (4, 0, 0):
        a = me.attributes.get("crease_edge")
        if a is None:
            a = me.attributes.new("crease_edge", "FLOAT", "EDGE")
        a.data.foreach_set("value", crease)
    else:
        me.edges.foreach_set("crease", crease)
    me.update()
    return int(crease.sum())


def _barycentric(P, A, B, C):
    """(k,3) barycentrics of points P in triangles (A, B, C), clamped into the triangle."""
    v0, v1, v2 = B - A, C - A, P - A
    d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
    d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
    den = d00 * d11 - d01 * d01
    den = np.where(np.abs(den) > 0, den, 1.0)
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    bary = np.clip(np.stack([1.0 - v - w, v, w], axis=1), 0.0, None)
    s = bary.sum(axis=1, keepdims=True)
    return np.where(s > 0, bary / np.where(s > 0, s, 1.0), 1.0 / 3.0)


def top_level_parameter_points(context, me, levels):
    """(top-level mesh with flat positions, base face (n,), barycentrics (n,3)) for
    the top level of a Multires of `levels` levels on me (triangles)."""
    from mathutils import Vector
    from mathutils.bvhtree import BVHTree

    tmp = bpy.data.objects.new("ecmaps.multires.tmp", me.copy())
    context.scene.collection.objects.link(tmp)
    try:
        _subdivide(context, tmp, levels, "SIMPLE")
        dg = context.evaluated_depsgraph_get()
        dg.update()
        top = bpy.data.meshes.new_from_object(tmp.evaluated_get(dg))
    finally:
        tmp_me = tmp.data
        bpy.data.objects.remove(tmp)
        bpy.data.meshes.remove(tmp_me)
    BV = _coords(me)
    tri = np.empty(3 * len(me.polygons), dtype=np.int64)
    me.polygons.foreach_get("vertices", tri)
    tri = tri.reshape(-1, 3)
    bvh = BVHTree.FromPolygons(BV.tolist(), tri.tolist(), epsilon=0.0)  # plain lists: numpy ints crash 3.4
    starts = np.empty(len(top.polygons), dtype=np.int64)
    totals = np.empty(len(top.polygons), dtype=np.int64)
    top.polygons.foreach_get("loop_start", starts)
    top.polygons.foreach_get("loop_total", totals)
    lv = np.empty(len(top.loops), dtype=np.int64)
    top.loops.foreach_get("vertex_index", lv)
    P = _coords(top)
    centre = np.add.reduceat(P[lv], starts, axis=0) / totals[:, None]
    quad_face = np.empty(len(centre), dtype=np.int64)
    for i, c in enumerate(centre):
        hit = bvh.find_nearest(Vector(c))
        quad_face[i] = hit[2] if hit[2] is not None else 0
    face = np.zeros(len(P), dtype=np.int64)
    face[lv] = np.repeat(quad_face, totals)
    bary = _barycentric(P, BV[tri[face, 0]], BV[tri[face, 1]], BV[tri[face, 2]])
    return top, face, bary


def drop(ob):
    """Removes ob's Multires modifiers (ob may be None): a rerun gives the object a new mesh, and a
    Multires left over the old mesh's displacements must not meet the new one."""
    for mod in [m for m in ob.modifiers if m.type == "MULTIRES"] if ob is not None else []:
        ob.modifiers.remove(mod)


def build(context, ob, p, levels):
    """Gives ob (the base mesh, linked in the scene) a Multires of `levels`
    levels whose top level lies on p's original surface. Returns the number
    of creased edges."""
    drop(ob)  # a rerun into the same object: a fresh one
    creased = set_creases(ob.data, p.base_constraint_edges)
    top, face, bary = top_level_parameter_points(context, ob.data, levels)
    target = bpy.data.objects.new("ecmaps.multires.target", top)
    context.scene.collection.objects.link(target)
    try:
        points = p.to_surface(face, bary)
        top.vertices.foreach_set("co", points.astype(np.float32).ravel())
        top.update()
        mod = _subdivide(context, ob, levels, "CATMULL_CLARK")
        if len(ob.modifiers) > 1 and ob.modifiers[0] != mod:  # Multires first: it reads the mesh data
            with _override(context, ob):
                bpy.ops.object.modifier_move_to_index(modifier=mod.name, index=0)
        context.evaluated_depsgraph_get().update()
        with _override(context, ob, [target]):
            if bpy.ops.object.multires_reshape(modifier=mod.name) != {"FINISHED"}:
                raise RuntimeError("Multires reshape failed")
    finally:
        bpy.data.objects.remove(target)
        bpy.data.meshes.remove(top)
    return creased

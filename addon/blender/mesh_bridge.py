"""Mesh data between Blender and numpy, in bulk (foreach_get / foreach_set).
Nothing here modifies the source mesh."""
import numpy as np


def triangles(me):
    """(V (n,3) float64 in object space, F (m,3) int32, loop index of each
    triangle corner (m,3)): quads and n-gons triangulated by Blender's loop
    triangles, on the way in."""
    me.calc_loop_triangles()
    V = np.empty(3 * len(me.vertices), dtype=np.float64)
    me.vertices.foreach_get("co", V)
    F = np.empty(3 * len(me.loop_triangles), dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", F)
    L = np.empty(3 * len(me.loop_triangles), dtype=np.int32)
    me.loop_triangles.foreach_get("loops", L)
    return V.reshape(-1, 3), F.reshape(-1, 3), L.reshape(-1, 3)


def seam_edges(me):
    """(k,2) vertex pairs of the edges marked as seams: the feature edges."""
    seams = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seams)
    E = np.empty(2 * len(me.edges), dtype=np.int32)
    me.edges.foreach_get("vertices", E)
    return E.reshape(-1, 2)[seams]


def active_uvs(me):
    """(loops, 2) of the active UV map, or None."""
    layer = me.uv_layers.active
    if layer is None:
        return None
    uv = np.empty(2 * len(me.loops), dtype=np.float64)
    layer.data.foreach_get("uv", uv)
    return uv.reshape(-1, 2)


def fingerprint(me):
    """A digest of the geometry and seams, to know when a cached map is stale."""
    import hashlib

    V, F, _ = triangles(me)
    h = hashlib.sha1(V.tobytes())
    h.update(F.tobytes())
    h.update(seam_edges(me).tobytes())
    return h.hexdigest()


def new_mesh_object(context, name, V, F, like):
    """A new object with mesh (V, F) beside `like`, with its transform."""
    import bpy

    me = bpy.data.meshes.new(name)
    me.vertices.add(len(V))
    me.vertices.foreach_set("co", np.asarray(V, dtype=np.float32).ravel())
    me.loops.add(3 * len(F))
    me.loops.foreach_set("vertex_index", np.asarray(F, dtype=np.int32).ravel())
    me.polygons.add(len(F))
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * len(F), 3, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(len(F), 3, dtype=np.int32))
    me.update()
    me.validate()
    ob = bpy.data.objects.new(name, me)
    ob.matrix_world = like.matrix_world.copy()
    collection = like.users_collection[0] if like.users_collection else context.scene.collection
    collection.objects.link(ob)
    return ob


def replace_object(name):
    """Removes an earlier result of the same name, so a rerun replaces it."""
    import bpy

    old = bpy.data.objects.get(name)
    if old is not None:
        data, kind = old.data, old.type  # read before the object is gone
        bpy.data.objects.remove(old, do_unlink=True)
        if data is not None and data.users == 0:
            (bpy.data.meshes if kind == "MESH" else bpy.data.curves).remove(data)

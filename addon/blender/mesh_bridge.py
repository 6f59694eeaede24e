"""Mesh data between Blender and numpy, in bulk (foreach_get / foreach_set).
Nothing here modifies the source mesh."""
import numpy as np

from . import props


def triangles(me):
    """(V (n,3) float64 in object space, F (m,3) int32, loop index of each
    triangle corner (m,3)): quads and n-gons triangulated by Blender's loop
    triangles, on the way in, and flat triangles inside an n-gon mended
    (mend_flat_triangles)."""
    me.calc_loop_triangles()
    V = np.empty(3 * len(me.vertices), dtype=np.float64)
    me.vertices.foreach_get("co", V)
    F = np.empty(3 * len(me.loop_triangles), dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", F)
    L = np.empty(3 * len(me.loop_triangles), dtype=np.int32)
    me.loop_triangles.foreach_get("loops", L)
    P = np.empty(len(me.loop_triangles), dtype=np.int32)
    me.loop_triangles.foreach_get("polygon_index", P)
    V, F, L = V.reshape(-1, 3), F.reshape(-1, 3), L.reshape(-1, 3)
    mend_flat_triangles(V, F, L, P)
    return V, F, L


# A triangle this flat (shape quality 4 sqrt(3) area / sum of squared edges;
# 1 equilateral) inside an n-gon is one Blender's fill made of three corners
# on one straight side; the core refuses those of zero area.
FLAT_QUALITY = 1e-6


def _quality(V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    twice_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    edges2 = ((b - a) ** 2).sum(1) + ((c - b) ** 2).sum(1) + ((a - c) ** 2).sum(1)
    return np.where(edges2 > 0, 2 * np.sqrt(3) * twice_area / np.where(edges2 > 0, edges2, 1), 0.0)


def mend_flat_triangles(V, F, L, P):
    """Blender fills an n-gon with straight runs of corners (a 3x3 grid of quads
    dissolved into one 12-gon) with zero-area triangles, which the core refuses
    as degenerate although the polygon is fine. Each such triangle's longest
    edge, a diagonal inside the polygon, is flipped with the polygon's other
    triangle on it where both new triangles are better and face the polygon's
    way (its other triangles' normal). In place; F and L keep their rows per
    polygon (P: each triangle's polygon); a polygon that is flat itself stays
    as it is, for the core to name."""
    q = _quality(V, F)
    bad = np.flatnonzero(q < FLAT_QUALITY)
    if not len(bad):
        return
    order = np.argsort(P, kind="stable")
    sorted_p = P[order]
    for poly in np.unique(P[bad]):
        rows = order[np.searchsorted(sorted_p, poly):np.searchsorted(sorted_p, poly, side="right")]
        if len(rows) < 2:
            continue
        loop_of = {int(v): int(l) for r in rows for v, l in zip(F[r], L[r])}
        corners = V[F[rows]]
        normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]).sum(0)
        # Directed edge (u, w) -> the row holding it: the triangle across an edge in O(1).
        row_of = {(int(F[r][k]), int(F[r][(k + 1) % 3])): int(r) for r in rows for k in range(3)}
        for _ in range(4 * len(rows)):
            flat = rows[q[rows] < FLAT_QUALITY].tolist()
            if not flat or not _flip_one(V, F, L, q, flat, normal, loop_of, row_of):
                break


def _flip_one(V, F, L, q, flat, normal, loop_of, row_of):
    """One improving flip of a flat triangle's edge, longest edge first."""
    for t in flat:
        a = [int(x) for x in F[t]]
        lengths = [np.sum((V[a[(k + 1) % 3]] - V[a[k]]) ** 2) for k in range(3)]
        for k in np.argsort(lengths)[::-1]:
            u, w, m = a[k], a[(k + 1) % 3], a[(k + 2) % 3]
            s = row_of.get((w, u))  # the polygon's triangle across (u, w), if any
            if s is None:
                continue
            b = [int(x) for x in F[s]]
            c = b[(b.index(u) + 1) % 3]
            # The quad u, c, w, m: diagonal (u, w) becomes (c, m).
            new = np.array([[u, c, m], [c, w, m]], dtype=F.dtype)
            nq = _quality(V, new)
            n = np.cross(V[new[:, 1]] - V[new[:, 0]], V[new[:, 2]] - V[new[:, 0]])
            if nq.min() > min(q[t], q[s]) and (n @ normal > 0).all():
                for r in (t, s):
                    for i in range(3):
                        del row_of[(int(F[r][i]), int(F[r][(i + 1) % 3]))]
                F[t], F[s] = new
                L[t] = [loop_of[int(x)] for x in new[0]]
                L[s] = [loop_of[int(x)] for x in new[1]]
                q[t], q[s] = nq
                for r in (t, s):
                    for i in range(3):
                        row_of[(int(F[r][i]), int(F[r][(i + 1) % 3]))] = r
                return True
    return False


def _edge_pairs(me, flags):
    E = np.empty(2 * len(me.edges), dtype=np.int32)
    me.edges.foreach_get("vertices", E)
    return E.reshape(-1, 2)[flags]


def edge_flags(me, kind):
    """(edges,) bool: the edges marked as seams, sharp, or in the ecmaps_feature attribute."""
    flags = np.zeros(len(me.edges), dtype=bool)
    if kind == "SEAM":
        me.edges.foreach_get("use_seam", flags)
    elif kind == "SHARP":
        me.edges.foreach_get("use_edge_sharp", flags)
    elif kind == "ATTRIBUTE":
        a = me.attributes.get(props.FEATURE_ATTRIBUTE)
        if a is not None and a.domain == "EDGE" and a.data_type == "BOOLEAN":
            a.data.foreach_get("value", flags)
    return flags


def set_edge_flags(me, kind, flags):
    if kind == "SEAM":
        me.edges.foreach_set("use_seam", flags)
    elif kind == "SHARP":
        me.edges.foreach_set("use_edge_sharp", flags)
    else:
        a = me.attributes.get(props.FEATURE_ATTRIBUTE)
        if a is not None and (a.domain != "EDGE" or a.data_type != "BOOLEAN"):
            me.attributes.remove(a)
            a = None
        if a is None:
            a = me.attributes.new(props.FEATURE_ATTRIBUTE, "BOOLEAN", "EDGE")
        a.data.foreach_set("value", flags)
    me.update()


def edges_between(me, pairs):
    """(edges,) bool: the edges of me that join one of the vertex pairs (k, 2)."""
    E = np.empty(2 * len(me.edges), dtype=np.int64)
    me.edges.foreach_get("vertices", E)
    E = np.sort(E.reshape(-1, 2), axis=1)
    pairs = np.sort(np.asarray(pairs, dtype=np.int64).reshape(-1, 2), axis=1)
    n = max(len(me.vertices), 1)
    return np.isin(E[:, 0] * n + E[:, 1], pairs[:, 0] * n + pairs[:, 1])


def mark_features(me, pairs, kind):
    """Marks the interior edges of me between the vertex pairs (k, 2) (the
    feature chains a base or remesh kept) the way the source's features were
    marked: seams, sharp edges or the ecmaps_feature attribute (nothing for
    features by angle, which no mark holds), so they can be run again."""
    if kind not in ("SEAM", "SHARP", "ATTRIBUTE") or not len(me.edges):
        return
    flags = edges_between(me, pairs)
    on_edge = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("edge_index", on_edge)
    flags &= np.bincount(on_edge, minlength=len(me.edges)) == 2  # a boundary needs no mark
    set_edge_flags(me, kind, flags)


def seam_edges(me):
    """(k,2) vertex pairs of the edges marked as seams."""
    return _edge_pairs(me, edge_flags(me, "SEAM"))


def uv_maps(me):
    """{name: (loops, 2) float64} for every UV map, and the active one's name."""
    maps = {}
    for layer in me.uv_layers:
        uv = np.empty(2 * len(me.loops), dtype=np.float64)
        layer.data.foreach_get("uv", uv)
        maps[layer.name] = uv.reshape(-1, 2)
    active = me.uv_layers.active.name if me.uv_layers.active is not None else None
    return maps, active


# How each attribute type is read and written (its foreach field, its
# components) and whether its values blend (interpolated across a remesh face)
# or are picked (whole numbers and flags: the nearest original's value).
ATTRIBUTE_FIELDS = {"FLOAT": ("value", 1, True), "FLOAT2": ("vector", 2, True), "FLOAT_VECTOR": ("vector", 3, True),
                    "FLOAT_COLOR": ("color", 4, True), "BYTE_COLOR": ("color", 4, True),
                    "INT": ("value", 1, False), "INT8": ("value", 1, False), "BOOLEAN": ("value", 1, False)}
# Blender's own layers (positions, materials, shading; UV maps are read apart)
# and the add-on's, by domain and type: not carried as attributes (a user's
# attribute of such a name on another domain is).
_BUILTIN = {"position": ("POINT", "FLOAT_VECTOR"), "material_index": ("FACE", "INT"),
            "sharp_face": ("FACE", "BOOLEAN"), props.FEATURE_ATTRIBUTE: ("EDGE", "BOOLEAN"),
            props.PATCH_ATTRIBUTE: ("CORNER", "FLOAT_COLOR")}
# Blender's marks, as attributes (Blender 4 and later): named when they are not
# carried and mark something (Blender keeps layers of nothing but False, 0).
_MARKS = {"sharp_edge": ("EDGE", "sharp edges"), "uv_seam": ("EDGE", "seams"), "crease_edge": ("EDGE", "edge creases"),
          "crease_vert": ("POINT", "vertex creases"), "bevel_weight_edge": ("EDGE", "bevel weights"),
          "bevel_weight_vert": ("POINT", "bevel weights"), "freestyle_edge": ("EDGE", "Freestyle marks"),
          "freestyle_face": ("FACE", "Freestyle marks"), "custom_normal": ("CORNER", "custom split normals")}


def _buffer_type(data_type):
    """The numpy type Blender's foreach_get / foreach_set take for an attribute type."""
    return np.float32 if ATTRIBUTE_FIELDS[data_type][2] else bool if data_type == "BOOLEAN" else np.int32


class Attribute:
    """One generic attribute of the source: values (domain size, width) in its own order."""

    def __init__(self, name, domain, data_type, values):
        self.name, self.domain, self.data_type, self.values = name, domain, data_type, values
        self.blends = ATTRIBUTE_FIELDS[data_type][2]


def read_attributes(me, uv_names, kept_marks=()):
    """([Attribute] the remesh carries over, [names of what it cannot]): point
    and face attributes of every type above, corner ones that blend. Edge
    attributes, Blender's marks other than kept_marks (the features, which
    are marked again: "seams", "sharp edges") and custom split normals are
    not carried."""
    carried, left = [], []

    def leave(what):
        if what not in left and what not in kept_marks:
            left.append(what)
    for a in me.attributes:
        if (a.name.startswith(".") or a.name in uv_names or _BUILTIN.get(a.name) == (a.domain, a.data_type)
                or getattr(a, "is_internal", False) or getattr(a, "is_required", False)):
            continue
        how = ATTRIBUTE_FIELDS.get(a.data_type)
        if a.name in _MARKS and _MARKS[a.name][0] == a.domain:
            if how is None or _values(a).any():  # custom normals are there or not
                leave(_MARKS[a.name][1])
            continue
        if how is None or a.domain not in ("POINT", "FACE", "CORNER") or a.domain == "CORNER" and not how[2]:
            leave("%s (%s %s)" % (a.name, a.domain.lower(), a.data_type.lower()))
            continue
        carried.append(Attribute(a.name, a.domain, a.data_type, _values(a)))
    if getattr(me, "has_custom_normals", False):
        leave("custom split normals")
    # Marks as edge properties (Blender 3 has no attributes for them).
    for field, what, dtype in (("use_seam", "seams", bool), ("use_edge_sharp", "sharp edges", bool),
                               ("crease", "edge creases", np.float32), ("bevel_weight", "bevel weights", np.float32)):
        if len(me.edges) and hasattr(me.edges[0], field):
            values = np.zeros(len(me.edges), dtype=dtype)
            me.edges.foreach_get(field, values)
            if values.any():
                leave(what)
    return carried, left


def _values(a):
    """(domain size, width) values of attribute a, of a type in ATTRIBUTE_FIELDS."""
    field, width, _ = ATTRIBUTE_FIELDS[a.data_type]
    values = np.empty(len(a.data) * width, dtype=_buffer_type(a.data_type))
    a.data.foreach_get(field, values)
    return values.reshape(len(a.data), width)


def color_names(me):
    """(active, render) colour attribute names, or None."""
    colors = getattr(me, "color_attributes", None)
    if colors is None:
        return None, None
    active = colors.active_color.name if colors.active_color is not None else None
    render = colors[colors.render_color_index].name if 0 <= colors.render_color_index < len(colors) else None
    return active, render


# What a shape key passes on to the remesh's (its data is carried apart).
SHAPE_KEY_SETTINGS = ("slider_min", "slider_max", "value", "mute", "vertex_group", "interpolation")


def shape_keys(ob):
    """The shape keys of object ob as (key settings, [(settings of each key block,
    its (n, 3) positions)]), or None: a key's positions are its mesh's vertices'
    when it is at rest, so a remesh can take each key's offsets from the basis."""
    if not _has_shape_keys(ob):
        return None
    key, blocks = ob.data.shape_keys, []
    for b in key.key_blocks:
        co = np.empty(3 * len(b.data), dtype=np.float32)
        b.data.foreach_get("co", co)
        blocks.append((dict({k: getattr(b, k) for k in SHAPE_KEY_SETTINGS}, name=b.name,
                            relative_key=b.relative_key.name), co.reshape(-1, 3)))
    anim = key.animation_data
    action = anim.action.name if anim is not None and anim.action is not None else None
    # Blender 4.4 and later play an action through its slot (found by a user: a remesh's keys stood still).
    slot = getattr(anim, "action_slot", None) if action else None
    left = ["the shape keys' drivers"] if anim is not None and len(anim.drivers) else []
    tracks = [] if anim is None else [
        dict({k: getattr(t, k) for k in NLA_TRACK_SETTINGS},
             strips=[dict({k: getattr(st, k) for k in NLA_STRIP_SETTINGS}, action=st.action.name,
                          slot=_slot_name(st)) for st in t.strips if st.action is not None])
        for t in anim.nla_tracks]
    return dict(use_relative=key.use_relative, eval_time=key.eval_time, active=ob.active_shape_key_index,
                action=action, slot=slot.identifier if slot is not None else None, tracks=tracks,
                left=left), blocks


# What the keys' NLA tracks and their strips pass on (found by a user: dropped without a word).
NLA_TRACK_SETTINGS = ("name", "mute", "lock", "is_solo")
NLA_STRIP_SETTINGS = ("name", "frame_start", "action_frame_start", "action_frame_end", "scale", "repeat",
                      "blend_type", "extrapolation", "influence", "blend_in", "blend_out", "mute", "use_reverse")


def _slot_name(owner):
    """The identifier of the action slot owner (AnimData or an NLA strip) plays, or None (Blender before 4.4)."""
    slot = getattr(owner, "action_slot", None)
    return slot.identifier if slot is not None else None


def _give_slot(owner, action, name):
    slots = getattr(action, "slots", None)
    if name is not None and slots is not None and slots.get(name) is not None:
        owner.action_slot = slots[name]


def _has_shape_keys(ob):
    """Whether object ob's mesh has shape keys beyond its basis."""
    return ob.data.shape_keys is not None and len(ob.data.shape_keys.key_blocks) > 1


def give_shape_keys(ob, keys, offsets):
    """The source's shape keys (shape_keys()) on the remesh object ob, each
    key block at the remesh's vertices plus its carried offsets from the
    basis (offsets: [(r vertices, 3)] per key block)."""
    import bpy

    settings, blocks = keys
    rest = np.empty(3 * len(ob.data.vertices), dtype=np.float32)
    ob.data.vertices.foreach_get("co", rest)  # the remesh's vertices, read once
    rest = rest.reshape(-1, 3)
    made = []
    for (block, _), offset in zip(blocks, offsets):
        b = ob.shape_key_add(name=block["name"], from_mix=False)
        b.data.foreach_set("co", (rest + offset).astype(np.float32).ravel())
        made.append(b)
    key = ob.data.shape_keys
    for b, (block, _) in zip(made, blocks):
        b.relative_key = key.key_blocks.get(block["relative_key"], made[0])
        # The slider range before the value it clamps; the top first when the range moves up.
        b.slider_max = max(block["slider_max"], b.slider_max)
        for name in SHAPE_KEY_SETTINGS:
            setattr(b, name, block[name])
    key.use_relative, key.eval_time = settings["use_relative"], settings["eval_time"]
    if 0 <= settings["active"] < len(made):
        ob.active_shape_key_index = settings["active"]
    action = bpy.data.actions.get(settings["action"]) if settings["action"] else None
    if action is not None:  # the same key names, so the same paths
        anim = key.animation_data_create()
        anim.action = action
        _give_slot(anim, action, settings["slot"])
    for track in settings["tracks"]:
        anim = key.animation_data_create()
        made_track = anim.nla_tracks.new()
        for st in track["strips"]:
            strip_action = bpy.data.actions.get(st["action"])
            if strip_action is None:
                continue
            strip = made_track.strips.new(st["name"], int(st["frame_start"]), strip_action)
            _give_slot(strip, strip_action, st["slot"])
            for name in NLA_STRIP_SETTINGS:  # frame_end follows from the start, the range, scale and repeat
                setattr(strip, name, st[name])
        for name in NLA_TRACK_SETTINGS:
            setattr(made_track, name, track[name])


def vertex_weights(count, me):
    """The weights of the first `count` vertex groups (the object's) as
    (vertex, group, weight) arrays, one entry per vertex in a group."""
    vertex, group, weight = [], [], []
    if count:
        for v in me.vertices:  # Blender has no bulk access to weights
            for g in v.groups:
                if g.group < count:
                    vertex.append(v.index), group.append(g.group), weight.append(g.weight)
    return np.array(vertex, dtype=np.int64), np.array(group, dtype=np.int64), np.array(weight, dtype=np.float32)


class NotEvaluated(Exception):
    """The evaluated mesh was asked for and Blender has none (the object is not in the depsgraph)."""


class Source:
    """Everything a run needs from a source object, read in the main thread:
    arrays only, no bpy reference survives the read."""

    def __init__(self, context, ob, features, feature_angle, evaluated, carry=False):
        import math

        import bpy

        self.name = ob.name
        self.notes = []
        self.carry = carry  # read the attributes and the vertex weights too (a remesh carries them over)
        # The vertex groups (names, locks, the active one's index); their weights are the mesh's, read with it.
        self.group_names = [g.name for g in ob.vertex_groups] if carry else []
        self.groups = (self.group_names, [g.lock_weight for g in ob.vertex_groups] if carry else [],
                       ob.vertex_groups.active_index)
        # Its Armature modifiers, given to the remesh with the weights so that it follows the rig (not
        # with the evaluated mesh, where the pose is already applied).
        rigs = [m for m in ob.modifiers if m.type == "ARMATURE" and m.object is not None]
        self.armatures = [dict({key: getattr(m, key) for key in ARMATURE_SETTINGS}, name=m.name, object=m.object.name)
                          for m in rigs] if carry and not evaluated else []
        if ob.mode == "EDIT":
            ob.update_from_editmode()  # the edit in progress, not the mesh as it was on entering Edit Mode
        # The data's own polygon count, whatever is read: the panel's quick check of a changed source.
        self.data_polygons = len(ob.data.polygons)
        # Its shape keys, carried onto the remesh as offsets from the basis (the
        # evaluated mesh has them applied, and no keys).
        self.shape_keys = shape_keys(ob) if carry and not evaluated else None
        if carry and evaluated and _has_shape_keys(ob):
            self.notes.append("%s's shape keys are applied as shown (Evaluated mesh), not carried as shape keys"
                              % ob.name)
        if evaluated:
            depsgraph = context.evaluated_depsgraph_get()
            ob_eval = ob.evaluated_get(depsgraph)
            if not ob_eval.is_evaluated and (_has_shape_keys(ob) or any(m.show_viewport for m in ob.modifiers)):
                # Found by a user: read without its modifiers, silently, and then taken for a changed source.
                raise NotEvaluated("%s is disabled in viewports (or its collection is excluded), so Blender has "
                                   "no evaluated mesh of it: enable it in viewports, or untick Evaluated mesh"
                                   % ob.name)
            me = ob_eval.to_mesh()
            try:
                self._read(me, features, feature_angle)
            finally:
                ob_eval.to_mesh_clear()
        elif ob.mode == "EDIT":  # a copy: in Edit Mode the mesh's layers (UVs) are not readable
            me = ob.data.copy()
            try:
                self._read(me, features, feature_angle)
            finally:
                bpy.data.meshes.remove(me)
        else:
            self._read(ob.data, features, feature_angle)
        if not evaluated:
            if not carry and _has_shape_keys(ob):
                self.notes.append("%s has shape keys: its Basis shape is used (tick Evaluated mesh for the "
                                  "shape as shown)" % ob.name)
            if any(m.show_viewport for m in ob.modifiers):
                self.notes.append("%s's modifiers are not applied (tick Evaluated mesh to apply them)" % ob.name)
        # Names, not the materials: a run's plan outlives undo steps.
        self.materials = [slot.material.name if slot.material is not None else None for slot in ob.material_slots]
        from . import results

        self.placement = results.placement(ob)  # where its results go: its transform and parent
        d = ob.dimensions
        self.size = math.sqrt(d.x * d.x + d.y * d.y + d.z * d.z) or 1.0
        self.fingerprint = _fingerprint(self.V, self.F, self.E, self.core_angle)

    def _read(self, me, features, feature_angle):
        self.V, self.F, self.L = triangles(me)
        self.num_polygons = len(me.polygons)
        tri_poly = np.empty(len(me.loop_triangles), dtype=np.int32)
        me.loop_triangles.foreach_get("polygon_index", tri_poly)
        self.tri_poly = tri_poly
        mat = np.zeros(len(me.polygons), dtype=np.int32)
        me.polygons.foreach_get("material_index", mat)
        smooth = np.zeros(len(me.polygons), dtype=bool)
        me.polygons.foreach_get("use_smooth", smooth)
        self.tri_material, self.tri_smooth = mat[tri_poly], smooth[tri_poly]
        self.auto_smooth = (me.use_auto_smooth, me.auto_smooth_angle) if hasattr(me, "use_auto_smooth") else None
        self.uv, self.active_uv = uv_maps(me)
        self.attributes, self.not_carried, self.colors = [], [], (None, None)
        if self.carry:
            kept = {"SEAM": ("seams",), "SHARP": ("sharp edges",)}.get(features, ())
            self.attributes, self.not_carried = read_attributes(me, set(self.uv), kept)
            self.colors = color_names(me)
        self.weights = vertex_weights(len(self.group_names), me)
        self.core_angle = None
        if features is None:
            self.E = None
        elif features == "ANGLE":
            self.E, self.core_angle = None, props.degrees(feature_angle)
        else:
            self.E = _edge_pairs(me, edge_flags(me, features))


def _fingerprint(V, F, E, angle):
    from . import storage

    return storage.fingerprint(V, F, E, angle)


def build_mesh(name, V, F):
    """A new mesh datablock of triangles (V, F)."""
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
    return me


# Weights are written by value (Blender has no bulk weight access): interpolated
# ones to this step, so that one call adds every vertex of the same weight.
WEIGHT_STEP = 1.0 / 4096


def carry(p, r, src, face_tris, uv):
    """In the worker: the source's UV maps (uv: whether to), attributes,
    vertex weights and shape keys on remesh r: ({UV map: (faces, 3, 2)},
    {attribute: values in r's domain}, (r vertices, groups) weights or None
    (NaN: a member of weight 0),
    [(r vertices, 3) offsets from the basis per key block] or None, [what
    could not be carried]). Blending values are interpolated at each remesh vertex's or
    corner's point of the original (api.transfer, api.transfer_corners);
    picked ones (whole numbers, flags) are the nearest original vertex's;
    face values are those of the face's source triangle."""
    from .. import api

    corner_uv, out, weights, left = {}, {}, None, []
    points = (np.asarray(r.vertex_face) >= 0).all()  # none after Loop refine
    # A source whose vertices changed since (not its triangles) has no values
    # for the map's vertices (a base of an older version stored no vertex count).
    same_vertices = len(p.source_vertex) == 0 or p.source_vertex.max() < len(src.V)
    loops = src.L[p.source_face[:, None], p.source_corner]  # (m, 3) the source loop of each map corner
    if uv and points:
        # One map at a time: a face across one map's island border takes one
        # side of it, which must not bend another map that runs on across it.
        corner_uv = {n: api.transfer_corners(p, r, src.uv[n][loops]) for n in src.uv}
    for a in src.attributes:
        if a.domain == "FACE":
            known = face_tris >= 0
            rows = src.tri_poly[np.where(known, face_tris, 0)]
            out[a.name] = np.where(known[:, None], a.values[rows], 0)
        elif not points or a.domain == "POINT" and not same_vertices:
            left.append(a.name)
        elif a.domain == "POINT" and a.blends:
            out[a.name] = api.transfer(p, r, a.values[p.source_vertex])
        elif a.domain == "POINT":  # picked: the nearest original vertex's
            out[a.name] = api.transfer(p, r, a.values[p.source_vertex], interpolate=False)
        else:  # CORNER, blending: per map corner through its source loop
            out[a.name] = api.transfer_corners(p, r, a.values[loops]).reshape(-1, a.values.shape[1])
    if src.group_names:
        if points and same_vertices:
            vertex, group, weight = src.weights
            weights = np.zeros((len(r.vertices), len(src.group_names)), dtype=np.float32)
            for g0 in range(0, len(src.group_names), _GROUPS):  # a few groups at a time: a rig has many
                dense = np.zeros((len(src.V), min(_GROUPS, len(src.group_names) - g0)), dtype=np.float32)
                mine = (group >= g0) & (group < g0 + dense.shape[1])
                dense[vertex[mine], group[mine] - g0] = weight[mine]
                weights[:, g0:g0 + dense.shape[1]] = api.transfer(p, r, dense[p.source_vertex])
            # Members of weight 0 (a mask's, found by a user: they were dropped): a remesh vertex
            # whose nearest original vertex is such a member is one too, at weight 0 (NaN here).
            for g in np.unique(group[weight <= 0]):
                member = np.zeros(len(src.V), dtype=bool)
                member[vertex[group == g]] = True
                zero = api.transfer(p, r, member[p.source_vertex], interpolate=False) & (weights[:, g] <= 0)
                weights[zero, g] = np.nan
        else:
            left.append("vertex groups")
    offsets = None
    if src.shape_keys is not None:
        settings, blocks = src.shape_keys
        if points and same_vertices and all(len(co) == len(src.V) for _, co in blocks):
            # Offsets, not positions: under Loop limit the remesh's vertices are not on the original.
            offsets = [api.transfer(p, r, (co - blocks[0][1])[p.source_vertex]) for _, co in blocks]
        else:
            left.append("shape keys")
        left += settings["left"]
    return corner_uv, out, weights, offsets, left


_GROUPS = 16  # vertex groups carried at a time


def give_attributes(me, attributes, src):
    """Writes carried attributes (carry()) onto the remesh mesh me, as the
    source's types and domains, and makes the source's active and render
    colours the remesh's. Returns the names it could not write (a name
    Blender's own layers of the remesh already use, as "material_index")."""
    kinds = {a.name: a for a in src.attributes}
    skipped = []
    for name, values in attributes.items():
        a = kinds[name]
        field = ATTRIBUTE_FIELDS[a.data_type][0]
        if me.attributes.get(name) is not None:
            skipped.append("%s (a name Blender's own layer has)" % name)
            continue
        layer = me.attributes.new(name, a.data_type, a.domain)
        layer.data.foreach_set(field, np.ascontiguousarray(values, dtype=_buffer_type(a.data_type)).ravel())
    colors = getattr(me, "color_attributes", None)
    active, render = src.colors
    if colors is not None and active is not None and active in colors:
        colors.active_color = colors[active]
    if colors is not None and render is not None and render in colors:
        colors.render_color_index = list(colors.keys()).index(render)
    me.update()
    return skipped


# What an Armature modifier of the source passes on to the remesh's.
ARMATURE_SETTINGS = ("use_vertex_groups", "use_bone_envelopes", "use_deform_preserve_volume", "show_viewport",
                     "show_render")


def give_rig(ob, armatures):
    """The source's Armature modifiers (Source.armatures) on the remesh object
    ob, unless it has one for that armature already (a rerun keeps its own)."""
    import bpy

    have = {m.object.name for m in ob.modifiers if m.type == "ARMATURE" and m.object is not None}
    for a in armatures:
        rig = bpy.data.objects.get(a["object"])
        if rig is None or a["object"] in have:
            continue
        mod = ob.modifiers.new(a["name"], "ARMATURE")
        mod.object = rig
        for key in ARMATURE_SETTINGS:
            setattr(mod, key, a[key])


def give_weights(ob, groups, weights):
    """The source's vertex groups (groups: names, locks and the active one's
    index, as Source.groups) on object ob, with the carried weights (to
    WEIGHT_STEP; a vertex of weight 0 stays out of the group, one of NaN is
    in it at weight 0)."""
    ob.vertex_groups.clear()  # a rerun's object: the groups of its last mesh
    if weights is None:
        return
    steps = np.rint(np.clip(np.nan_to_num(weights), 0.0, 1.0) / WEIGHT_STEP).astype(np.int64)
    steps[np.isnan(weights)] = -1  # a member of weight 0
    names, locks, active = groups
    for g, name in enumerate(names):
        group = ob.vertex_groups.new(name=name)
        column = steps[:, g]
        order = np.argsort(column, kind="stable")
        values, starts = np.unique(column[order], return_index=True)
        for value, chunk in zip(values, np.split(order, starts[1:])):
            if value != 0:
                group.add(chunk.tolist(), float(max(value, 0) * WEIGHT_STEP), "REPLACE")
        group.lock_weight = locks[g]  # after the weights are in
    if 0 <= active < len(names):
        ob.vertex_groups.active_index = active


def built_as(me, V, F):
    """Whether mesh me still has the vertices V (to float32, as build_mesh
    wrote them) and the triangles F it was built with."""
    if len(me.vertices) != len(V) or len(me.polygons) != len(F) or len(me.loops) != 3 * len(F):
        return False
    co = np.empty(3 * len(V), dtype=np.float32)
    me.vertices.foreach_get("co", co)
    loops = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", loops)
    return (np.array_equal(co, np.asarray(V, dtype=np.float32).ravel())
            and np.array_equal(loops, np.asarray(F, dtype=np.int32).ravel()))


def give_look(me, src, tri, corner_uv=None):
    """The source's look on mesh me: its materials (each face the one of the
    source triangle `tri` it maps to; tri -1: unknown), its smooth or flat
    shading, and every UV map (corner_uv: {name: (faces, 3, 2)})."""
    import bpy

    for name in src.materials:
        me.materials.append(bpy.data.materials.get(name) if name is not None else None)
    tri = np.asarray(tri)
    known = tri >= 0
    if len(me.polygons) and len(tri) == len(me.polygons) and known.any():
        safe = np.where(known, tri, 0)
        me.polygons.foreach_set("material_index", np.where(known, src.tri_material[safe], 0).astype(np.int32))
        me.polygons.foreach_set("use_smooth", np.where(known, src.tri_smooth[safe], bool(src.tri_smooth.any())))
    if src.auto_smooth is not None:
        me.use_auto_smooth, me.auto_smooth_angle = src.auto_smooth
    for name, uv in (corner_uv or {}).items():
        layer = me.uv_layers.new(name=name)
        layer.data.foreach_set("uv", np.asarray(uv, dtype=np.float32).ravel())
    if corner_uv and src.active_uv in corner_uv:
        me.uv_layers.active = me.uv_layers[src.active_uv]
        if hasattr(me.uv_layers[src.active_uv], "active_render"):
            me.uv_layers[src.active_uv].active_render = True
    me.update()

"""The add-on's own objects. Each result carries custom properties:

    ob["ecmaps_role"]    "base", "remesh", "multires", "patches" or "curves"
    ob["ecmaps_source"]  the name of the object it was made from
    ob["ecmaps_name"]    the name it was given (renamed: it is the user's now)
    ob["ecmaps_placed"]  the transform it was given (moved: the user's choice);
                         a new result is parented as its source is

A source renamed since is followed where its mesh is exactly the one a base
was built from (operators.py `_renamed_base`: follow_rename).

Only an object with all of these, and still under the name it was given, is
ever replaced, and then in place (its data swapped), so a rerun keeps what
the user did to it; any other object is never touched, and a new result
takes a free name beside it."""
import bpy

ROLE, SOURCE, NAME, PLACED = "ecmaps_role", "ecmaps_source", "ecmaps_name", "ecmaps_placed"
ROLES = ("base", "remesh", "multires", "patches", "curves")


def role(ob):
    return ob.get(ROLE) if ob is not None and ob.get(ROLE) in ROLES else None


def source_name(ob):
    """The name of the object ob stands for: its source if it is a result of ours."""
    return ob.get(SOURCE) if role(ob) else ob.name


def find(source, kind):
    """The add-on's own `kind` result of the object named `source`, or None."""
    for ob in bpy.data.objects:
        if ob.get(ROLE) == kind and ob.get(SOURCE) == source and ob.get(NAME) == ob.name:
            return ob
    return None


def orphans():
    """Source names our results carry that no object has now (renamed or deleted)."""
    names = {ob.get(SOURCE) for ob in bpy.data.objects if role(ob)}
    return sorted(n for n in names if isinstance(n, str) and bpy.data.objects.get(n) is None)


def follow_rename(old, new):
    """Our results of the object once named `old` are now those of `new`."""
    for ob in bpy.data.objects:
        if role(ob) and ob.get(SOURCE) == old:
            ob[SOURCE] = new


def _flat(matrix):
    return [float(x) for row in matrix for x in row]


def placement(ob):
    """Where results of ob go, as plain values (a job's plan outlives undo
    steps): its world matrix (rows), its parent (name, type, bone and parent
    inverse) or None, so that they follow a rig as ob does, and its rotation
    mode (a new result's rotation reads as ob's: found by a user)."""
    parent = None
    if ob.parent is not None:
        parent = (ob.parent.name, ob.parent_type, ob.parent_bone, [list(r) for r in ob.matrix_parent_inverse])
    return [list(r) for r in ob.matrix_world], parent, ob.rotation_mode


def put(context, source, kind, data, placed, collection_of=None):
    """Puts `data` (a mesh or curve) in the scene as the `kind` result of
    `source` (a name), at `placed` (placement()): into the earlier result of
    ours if there is one (its transform and parent kept when the user moved
    it), else into a new object with a free name, parented as the source is.
    Returns the object's name."""
    from mathutils import Matrix

    matrix, parent, rotation_mode = placed
    matrix = Matrix(matrix)  # rows
    old = find(source, kind)
    flat = _flat(matrix)
    if old is not None and old.type == ("MESH" if isinstance(data, bpy.types.Mesh) else "CURVE"):
        previous = old.data
        old.data = data
        if previous is not None and previous.users == 0:
            (bpy.data.meshes if isinstance(previous, bpy.types.Mesh) else bpy.data.curves).remove(previous)
            data.name = old.name  # free again: not "Suzanne.remesh.001" beside the object "Suzanne.remesh"
        if not any(_shown(context, c) for c in old.users_collection):  # its collection excluded or hidden since
            _home(context, collection_of or source).objects.link(old)
        now = old.matrix_basis if old.parent is None else old.matrix_world  # basis: current before an update
        moved = [round(x, 5) for x in _flat(now)] != [round(x, 5) for x in old.get(PLACED, flat)]
        if not moved:
            old.matrix_world = matrix
            old[PLACED] = flat
        return old.name
    ob = bpy.data.objects.new("%s.%s" % (source, kind), data)
    if parent is not None and bpy.data.objects.get(parent[0]) is not None:
        ob.parent = bpy.data.objects[parent[0]]
        ob.parent_type = parent[1]
        if parent[2]:
            ob.parent_bone = parent[2]
        ob.matrix_parent_inverse = Matrix(parent[3])
    ob.rotation_mode = rotation_mode  # before the matrix, which is read into this mode's channels
    ob.matrix_world = matrix
    ob[ROLE], ob[SOURCE], ob[NAME], ob[PLACED] = kind, source, ob.name, flat
    _home(context, collection_of or source).objects.link(ob)
    return ob.name


def _path(layer_collection, collection):
    """The layer collections from the view layer's top down to `collection`'s, or None."""
    if layer_collection.collection == collection:
        return [layer_collection]
    for child in layer_collection.children:
        below = _path(child, collection)
        if below is not None:
            return [layer_collection] + below
    return None


def _shown(context, collection):
    """Whether objects in `collection` show in the viewport of this view layer
    (it and every collection above it neither excluded nor hidden)."""
    path = _path(context.view_layer.layer_collection, collection)
    return path is not None and not any(lc.exclude or lc.hide_viewport or lc.collection.hide_viewport
                                        for lc in path)


def _home(context, holder_name):
    """Where a new result goes: the first of the holder's collections that
    shows, else the active collection if it shows, else the scene's own (a
    result put in an excluded or hidden collection looked like nothing)."""
    holder = bpy.data.objects.get(holder_name)
    for collection in holder.users_collection if holder is not None else []:
        if _shown(context, collection):
            return collection
    active = context.view_layer.active_layer_collection.collection
    return active if _shown(context, active) else context.scene.collection

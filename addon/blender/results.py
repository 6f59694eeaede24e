"""The add-on's own objects. Each result carries custom properties:

    ob["ecmaps_role"]    "base", "remesh", "multires", "patches" or "curves"
    ob["ecmaps_source"]  the name of the object it was made from
    ob["ecmaps_name"]    the name it was given (renamed: it is the user's now)
    ob["ecmaps_placed"]  the transform it was given (moved: the user's choice)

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


def _flat(matrix):
    return [float(x) for row in matrix for x in row]


def put(context, source, kind, data, matrix, collection_of=None):
    """Puts `data` (a mesh or curve) in the scene as the `kind` result of
    `source` (a name): into the earlier result of ours if there is one (its
    transform kept when the user moved it), else into a new object with a
    free name. Returns the object's name."""
    from mathutils import Matrix

    matrix = Matrix(matrix)  # rows
    old = find(source, kind)
    flat = _flat(matrix)
    if old is not None and old.type == ("MESH" if isinstance(data, bpy.types.Mesh) else "CURVE"):
        previous = old.data
        old.data = data
        if previous is not None and previous.users == 0:
            (bpy.data.meshes if isinstance(previous, bpy.types.Mesh) else bpy.data.curves).remove(previous)
            data.name = old.name  # free again: not "Suzanne.remesh.001" beside the object "Suzanne.remesh"
        now = old.matrix_basis if old.parent is None else old.matrix_world  # basis: current before an update
        moved = [round(x, 5) for x in _flat(now)] != [round(x, 5) for x in old.get(PLACED, flat)]
        if not moved:
            old.matrix_world = matrix
            old[PLACED] = flat
        return old.name
    ob = bpy.data.objects.new("%s.%s" % (source, kind), data)
    ob.matrix_world = matrix
    ob[ROLE], ob[SOURCE], ob[NAME], ob[PLACED] = kind, source, ob.name, flat
    holder = bpy.data.objects.get(collection_of or source)
    collection = holder.users_collection[0] if holder is not None and holder.users_collection else None
    (collection or context.scene.collection).objects.link(ob)
    return ob.name

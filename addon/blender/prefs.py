"""Add-on preferences (Edit > Preferences > Add-ons > EC-MAPS): the settings
that hold for every file, not one scene."""
import bpy
from bpy.props import FloatProperty, IntProperty

from . import props
from .. import api

# The add-on's module: "ecmaps" as a legacy add-on; as an extension,
# "bl_ext.<repo>.ecmaps", which the extension's shim passes to register().
ADDON = __package__.rsplit(".", 1)[0]


class ECMAPS_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    maps_kept: IntProperty(name="Maps in memory", default=props.MAPS_KEPT, min=0, max=16,
                           description="base-domain maps kept ready in memory (with their inverse maps) for fast "
                                       "Remesh and Show Patches; the map itself is stored on each base object")
    curve_bevel: FloatProperty(name="Curve bevel", default=props.CURVE_BEVEL, min=0.0, max=0.05, precision=4,
                               description="bevel depth of the base-edge curves of Show Patches, as a fraction of "
                                           "the object's size")

    threads: IntProperty(name="Threads", default=api.DEFAULTS["threads"], min=0, max=1024,
                         description="CPU cores that building a base domain and remeshing use (0: every core); "
                                     "the base and the map are the same for any number")

    max_remesh_faces: IntProperty(name="Largest remesh (faces)", default=props.MAX_REMESH_FACES, min=1,
                                  description="Remesh refuses, before any work, a remesh of more faces than this "
                                              "(base faces x 4^levels): it would hold Blender for minutes and "
                                              "gigabytes")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "maps_kept")
        layout.prop(self, "curve_bevel")
        layout.prop(self, "threads")
        layout.prop(self, "max_remesh_faces")


def get(name, default):
    """A preference value; default when the add-on's preferences are not there."""
    try:
        addon = bpy.context.preferences.addons.get(ADDON)
        return getattr(addon.preferences, name) if addon is not None and addon.preferences else default
    except (AttributeError, RuntimeError):
        return default


def max_remesh_faces():
    """The largest remesh Remesh makes (props.MAX_REMESH_FACES unless the preferences say otherwise)."""
    return get("max_remesh_faces", props.MAX_REMESH_FACES)


def threads():
    """The cores the core may use, from the preferences (api.DEFAULTS' when they are not there)."""
    return get("threads", api.DEFAULTS["threads"])


classes = (ECMAPS_AddonPreferences,)

"""The Blender side of EC-MAPS: everything that imports bpy lives here."""
import bpy

from . import operators, panel, prefs, storage

_register, _unregister = bpy.utils.register_classes_factory(prefs.classes + panel.classes + operators.classes)

# Object menu (Object Mode) and Mesh menu (Edit Mode): F3 finds what they hold.
_MENUS = ("VIEW3D_MT_object", "VIEW3D_MT_edit_mesh")


@bpy.app.handlers.persistent
def _on_load(*_args):
    storage.clear()  # the maps of the file that was open


def register(addon_module=None):
    # Blender finds an add-on's preferences by its module name.
    prefs.ADDON = addon_module or prefs.ADDON
    prefs.ECMAPS_AddonPreferences.bl_idname = prefs.ADDON
    _register()
    bpy.types.Scene.ecmaps = bpy.props.PointerProperty(type=panel.ECMAPS_Settings)
    for menu in _MENUS:
        getattr(bpy.types, menu).append(operators.menu_entry)
    bpy.app.handlers.load_post.append(_on_load)


def unregister():
    if _on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_on_load)
    for menu in _MENUS:
        getattr(bpy.types, menu).remove(operators.menu_entry)
    storage.clear()
    del bpy.types.Scene.ecmaps
    _unregister()

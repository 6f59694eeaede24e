"""The Blender side of EC-MAPS: everything that imports bpy lives here."""
import bpy

from . import operators, panel

_register, _unregister = bpy.utils.register_classes_factory(panel.classes + operators.classes)


def register():
    _register()
    bpy.types.Scene.ecmaps = bpy.props.PointerProperty(type=panel.ECMAPS_Settings)


def unregister():
    del bpy.types.Scene.ecmaps
    _unregister()

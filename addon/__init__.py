"""EC-MAPS: mesh parameterization over an edge-collapse base domain, and
semi-regular remeshing (Qian, Ye, Fang, Zhang 2009, a variant of MAPS).

Importing this package never needs Blender. Inside Blender, register() adds
the operators and the Sidebar panel (View3D > Sidebar > EC-MAPS).
"""

bl_info = {
    "name": "EC-MAPS",
    "author": "EC-MAPS developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > EC-MAPS",
    "description": "Base domains and semi-regular remeshes by edge-collapse MAPS",
    "category": "Mesh",
}

__version__ = "0.1.0"

try:
    from .api import (  # noqa: F401
        DEFAULTS,
        CancelledError,
        InvalidMeshError,
        Parameterization,
        Remesh,
        Repaired,
        defects,
        load,
        parameterize,
        remesh,
        repair,
        transfer,
        transfer_corners,
    )

    _import_error = None
except ImportError as error:  # the compiled core is missing or built for another Python
    _import_error = error


_API_NAMES = ("DEFAULTS", "CancelledError", "InvalidMeshError", "Parameterization", "Remesh", "Repaired", "defects",
              "load", "parameterize", "remesh", "repair", "transfer", "transfer_corners")


class CoreMissingError(AttributeError):
    """ecmaps.parameterize and the rest without the compiled core: the message
    says why; an AttributeError, so that hasattr() and getattr(..., default)
    still answer (ImportError and AttributeError cannot both be its bases)."""


def __getattr__(name):
    # Without the compiled core, ecmaps.parameterize and the rest say why
    # (an AttributeError named only the missing name).
    if _import_error is not None and name in _API_NAMES:
        from .api_guard import core_missing_message

        raise CoreMissingError(core_missing_message(_import_error)) from _import_error
    raise AttributeError("module %r has no attribute %r" % (__name__, name))


def core_import_error():
    """The reason the compiled core could not be loaded, or None."""
    return _import_error


def register(addon_module=None):
    """addon_module: the add-on's module name when it is not this package's
    (the extension shim passes bl_ext.<repo>.ecmaps), for its preferences."""
    if _import_error is not None:
        from .api_guard import core_missing_message

        raise RuntimeError(core_missing_message(_import_error))
    from . import blender

    blender.register(addon_module)


def unregister():
    if _import_error is not None:
        return
    from . import blender

    blender.unregister()

"""EC-MAPS as a Blender extension (Blender 4.2 and newer).

This module is a shim. The add-on's code, with the compiled core and the
libraries it needs, is the `ecmaps` wheel listed in blender_manifest.toml:
Blender installs the wheel for its Python into the extensions' site-packages,
where it is the top-level package `ecmaps`, the same package `pip install`
gives API users. The extension itself is named ecmaps too, but lives at
bl_ext.<repository>.ecmaps (bl_ext.user_default.ecmaps when installed from
disk); this module registers the wheel's add-on and makes its names and
submodules this module's, so that bl_ext.user_default.ecmaps.api *is*
ecmaps.api (one compiled core, loaded once, whichever name a script uses).
"""
import importlib
import sys

_SUBMODULES = ("api", "api_guard", "meshio", "cli", "blender")

try:
    _package = importlib.import_module("ecmaps")
    _error = _package.core_import_error()
except ImportError as error:  # no wheel for this Python
    _package, _error = None, error

if _package is not None and _error is None:
    for _name in _SUBMODULES:
        if _name == "blender" and "bpy" not in sys.modules:
            continue  # imported by register() inside Blender
        importlib.import_module("ecmaps." + _name)
    # The package's API (ecmaps.parameterize, ...), except what is the add-on's
    # own: registration here is this module's, and the manifest replaces bl_info.
    globals().update({k: v for k, v in vars(_package).items()
                      if (not k.startswith("_") or k == "__version__")
                      and k not in ("bl_info", "register", "unregister")})


def _alias_submodules():
    """bl_ext.<repo>.ecmaps.X -> ecmaps.X for every ecmaps submodule imported so far."""
    me = sys.modules[__name__]
    for name, module in list(sys.modules.items()):
        if name.startswith("ecmaps.") and module is not None:
            sys.modules[__name__ + name[len("ecmaps"):]] = module
            if name.count(".") == 1:
                setattr(me, name.split(".", 1)[1], module)


def _message(error):
    if _package is None:
        return ("EC-MAPS: this extension has no ecmaps wheel for Python %d.%d (%s); it carries wheels for "
                "CPython 3.11 (Blender 4.2 to 4.5) and 3.13 (Blender 5.x) on linux-x64."
                % (sys.version_info[:2] + (error,)))
    from ecmaps.api_guard import core_missing_message

    return core_missing_message(error)


if _package is not None and _error is None:
    _alias_submodules()


def register():
    if _package is None or _error is not None:
        raise RuntimeError(_message(_error))
    _package.register(addon_module=__name__)  # its preferences are this add-on's
    _alias_submodules()  # ecmaps.blender and its modules, imported by register()


def unregister():
    if _package is None or _error is not None:
        return
    _package.unregister()

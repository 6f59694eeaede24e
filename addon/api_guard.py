"""The message shown when the compiled core cannot be imported."""
import sys


def core_missing_message(error: BaseException) -> str:
    version = "%d.%d" % sys.version_info[:2]
    return (
        "EC-MAPS: the compiled core (ecmaps/_core) could not be loaded for Python %s (%s). "
        "This add-on is built for CPython 3.11 on linux-x64 (Blender 3.4 to 4.5); rebuild it with "
        "`make build` or install the zip made for your Blender." % (version, error)
    )

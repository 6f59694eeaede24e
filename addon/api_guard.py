"""The message shown when the compiled core cannot be imported."""
import glob
import os
import re
import sys


def built_for():
    """The CPython versions this copy of the package has a compiled core for,
    from the _core files beside this module (a wheel has one, the legacy
    add-on zip one per Python it supports), e.g. ['3.10', '3.11']."""
    here = os.path.dirname(os.path.abspath(__file__))
    found = set()
    for path in glob.glob(os.path.join(here, "_core.cpython-*.so")):
        m = re.match(r"_core\.cpython-(\d)(\d+)", os.path.basename(path))
        if m:
            found.add((int(m.group(1)), int(m.group(2))))
    return ["%d.%d" % v for v in sorted(found)]


def core_missing_message(error: BaseException) -> str:
    version = "%d.%d" % sys.version_info[:2]
    versions = built_for()
    built = ("CPython %s on linux-x64" % " and ".join(versions)) if versions else "no Python at all (no _core file)"
    return (
        "EC-MAPS: the compiled core (ecmaps/_core) could not be loaded for Python %s (%s). "
        "This copy of EC-MAPS is built for %s. Blender 4.2 and newer: install the extension zip "
        "(ecmaps-<version>-extension.zip, Python 3.11 and 3.13); Blender 3.x to 4.1: the legacy zip "
        "(ecmaps-<version>-legacy.zip, Python 3.10 and 3.11); or rebuild with `make build`."
        % (version, error, built)
    )

"""What every script in tests/blender shares: its arguments (the zip, and
--extension for Blender 4.2+), installing the zip as a user would, a fresh
scene, and running the test functions with a pass/fail line each and the
closing 'N passed, N failed' line (exit code 1 on a failure)."""
import os
import sys
import traceback

import bpy

ARGS = sys.argv[sys.argv.index("--") + 1:]
ZIP = os.path.abspath(ARGS[0])
AS_EXTENSION = "--extension" in ARGS  # Blender 4.2+: install the zip as an extension
MODULE = "bl_ext.user_default.ecmaps" if AS_EXTENSION else "ecmaps"


def install():
    if AS_EXTENSION:
        bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default", enable_on_install=True)
    else:
        bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
        bpy.ops.preferences.addon_enable(module=MODULE)
    assert MODULE in bpy.context.preferences.addons, "the add-on did not enable as %s" % MODULE


def fresh_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_enable(module=MODULE)


def run(tests, label):
    failed = 0
    for t in tests:
        try:
            t()
            print("ecmaps %s test: PASS %s" % (label, t.__name__))
        except Exception:  # noqa: BLE001
            failed += 1
            print("ecmaps %s test: FAIL %s\n%s" % (label, t.__name__, traceback.format_exc()))
    print("%d passed, %d failed" % (len(tests) - failed, failed))
    if failed:
        sys.exit(1)

"""GUI smoke test, in a real Blender window under Xvfb (make test):

    BLENDER_USER_SCRIPTS=<tmp> xvfb-run -a blender --factory-startup \\
        --python tests/blender/gui_smoke.py -- build/ecmaps-<version>-legacy.zip OUT.png

Installs and enables the add-on, builds a base domain of a torus, opens the
Sidebar (gui_smoke.sh clicks its EC-MAPS tab: Blender 3.4 has no API for
that), takes a screenshot and quits. The caller checks the log for Python
errors and that the screenshot exists.
"""
import sys

import bpy

ZIP, OUT = sys.argv[sys.argv.index("--") + 1:][:2]


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                return window, area
    return None, None


def setup():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="ecmaps")
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    bpy.ops.mesh.primitive_torus_add()
    bpy.context.scene.ecmaps.target_faces = 120
    window, area = view3d()
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.ecmaps.build_base_domain("EXEC_DEFAULT")
    area.spaces.active.show_region_ui = True
    for region in area.regions:  # Blender 4.x can choose the tab itself
        if region.type == "UI" and hasattr(region, "active_panel_category"):
            region.active_panel_category = "EC-MAPS"
    print("ecmaps gui smoke: ready")
    return None


def shoot():
    window, area = view3d()
    with bpy.context.temp_override(window=window):
        bpy.ops.screen.screenshot(filepath=OUT)
    print("ecmaps gui smoke: screenshot written")
    bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(shoot, first_interval=10.0)

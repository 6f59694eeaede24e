"""GUI smoke test, in a real Blender window under Xvfb (make test):

    BLENDER_USER_SCRIPTS=<tmp> xvfb-run -a blender --factory-startup \\
        --python tests/blender/gui_smoke.py -- build/ecmaps-<version>-legacy.zip OUT.png

Installs and enables the add-on, builds a base domain of a torus, opens the
Sidebar (gui_smoke.sh clicks its EC-MAPS tab: Blender 3.4 has no API for
that), takes a screenshot and quits. It fails unless Blender drew the panel
in that window (a click that missed the tab, as one without the window's
focus does, left the Item tab showing and the test green). The caller checks
the log for Python errors and that the screenshot exists.
"""
import sys
import time

import bpy

ZIP, OUT = sys.argv[sys.argv.index("--") + 1:][:2]


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                return window, area
    return None, None


DRAWN = []


def count_draws():
    """The add-on's panel, registered again with its draw counted."""
    import ecmaps.blender.panel as panel

    cls = panel.VIEW3D_PT_ecmaps
    bpy.utils.unregister_class(cls)
    draw = cls.draw

    def counted(self, context):
        DRAWN.append(1)
        draw(self, context)
    cls.draw = counted
    bpy.utils.register_class(cls)


def setup():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="ecmaps")
    count_draws()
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
    global READY  # noqa: PLW0603  (shoot() waits from here)
    READY = time.monotonic()
    bpy.app.timers.register(shoot, first_interval=2.0)
    return None


READY = None
# How long after "ready" the click may take to show the panel: on a loaded
# machine Blender and xdotool are slow (a fixed 10 s from the start missed it).
WAIT = 30.0


def shoot():
    if not DRAWN and time.monotonic() - READY < WAIT:
        return 0.5  # again in half a second
    window, area = view3d()
    with bpy.context.temp_override(window=window):
        bpy.ops.screen.screenshot(filepath=OUT)
    print("ecmaps gui smoke: screenshot written")
    if not DRAWN:
        print("ecmaps gui smoke: FAIL: the EC-MAPS panel was never drawn (the click missed its tab)")
    else:
        print("ecmaps gui smoke: the panel was drawn %d times" % len(DRAWN))
    bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(setup, first_interval=1.0)

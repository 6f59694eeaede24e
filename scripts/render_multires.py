"""README picture of Make Multires: Suzanne subdivided twice, its 200-face
base with a 3-level Multires, shown at level 0 (the cage), level 1 and the top
level, rendered with Workbench. Run in Blender with the legacy zip:

    xvfb-run -a blender -b --factory-startup --python scripts/render_multires.py -- \\
        build/ecmaps-<version>-legacy.zip docs/multires_suzanne.png
"""
import math
import sys

import bpy

ZIP, OUT = sys.argv[sys.argv.index("--") + 1:][:2]


def main():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="ecmaps")
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    ob.name = "Suzanne"
    mod = ob.modifiers.new("sub", "SUBSURF")
    mod.levels = 2
    bpy.ops.object.modifier_apply(modifier=mod.name)
    bpy.ops.object.shade_smooth()
    assert bpy.ops.ecmaps.build_base_domain(target_faces=200) == {"FINISHED"}
    assert bpy.ops.ecmaps.multires(levels=3) == {"FINISHED"}
    multires = bpy.data.objects["Suzanne.multires"]
    shown = []
    for i, level in enumerate((0, 1, 3)):
        copy = multires.copy()  # shares the mesh and its displacements
        bpy.context.scene.collection.objects.link(copy)
        m = next(m for m in copy.modifiers if m.type == "MULTIRES")
        m.render_levels = level
        copy.location = (2.6 * i, 0.0, 0.0)
        shown.append(copy)
    for o in bpy.data.objects:
        o.hide_render = o not in shown
    scene = bpy.context.scene
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.type, cam.data.ortho_scale = "ORTHO", 8.4
    scene.collection.objects.link(cam)
    cam.location, cam.rotation_euler = (2.6, -10.0, 1.2), (math.radians(84), 0.0, 0.0)
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.show_cavity = False
    scene.render.resolution_x, scene.render.resolution_y = 1200, 440
    scene.render.filepath = OUT
    bpy.ops.render.render(write_still=True)


main()

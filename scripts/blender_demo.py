"""The Blender half of make demo, run in headless Blender 3.4 under Xvfb
(Workbench needs an OpenGL context):

    BLENDER_USER_SCRIPTS=<tmp> xvfb-run -a blender -b --factory-startup \\
        --python scripts/blender_demo.py -- build/ecmaps-<version>-legacy.zip out/

Three embedded defaults, each through the add-on's operators: a torus (the
paper's Fig. 11), Suzanne subdivided twice (open boundaries, several parts),
and a bevelled cube with its features marked by angle. Each gets a base
domain, patches and curves, and 3-level remeshes, plain and Loop-limit.
Writes out/demo.blend, an OBJ per result and a Workbench render per mesh.
"""
import math
import os
import sys

import bpy
import numpy as np

ZIP, OUT = sys.argv[sys.argv.index("--") + 1:][:2]


def mesh_arrays(ob):
    me = ob.data
    me.calc_loop_triangles()
    V = np.empty(3 * len(me.vertices))
    me.vertices.foreach_get("co", V)
    F = np.empty(3 * len(me.loop_triangles), dtype=np.int64)
    me.loop_triangles.foreach_get("vertices", F)
    return V.reshape(-1, 3), F.reshape(-1, 3)


def run(op, **kw):
    result = op(**kw)
    assert result == {"FINISHED"}, result


def demo(ob, target):
    from ecmaps import meshio

    for other in bpy.context.selected_objects:  # the operators take every selected mesh: this one only
        other.select_set(False)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces = False, target
    run(bpy.ops.ecmaps.build_base_domain)
    run(bpy.ops.ecmaps.show_patches)
    run(bpy.ops.ecmaps.remesh, levels=3, smooth="NONE")
    bpy.data.objects[ob.name + ".remesh"].name = ob.name + ".remesh_plain"
    run(bpy.ops.ecmaps.remesh, levels=3, smooth="LIMIT")
    bpy.data.objects[ob.name + ".remesh"].name = ob.name + ".remesh_loop"
    for suffix in ("", ".base", ".patches", ".remesh_plain", ".remesh_loop"):
        V, F = mesh_arrays(bpy.data.objects[ob.name + suffix])
        meshio.write_obj(os.path.join(OUT, (ob.name + suffix).replace(".", "_") + ".obj"), V, F)
    return [ob.name + suffix for suffix in ("", ".base", ".patches", ".remesh_plain", ".remesh_loop")]


def render(names, path):
    """The objects side by side, one Workbench still."""
    scene = bpy.context.scene
    for ob in bpy.data.objects:
        ob.hide_render = ob.name not in names or ob.type != "MESH"
    for i, name in enumerate(names):
        ob = bpy.data.objects[name]
        ob.location.x = 3.2 * i
    cam_data = bpy.data.cameras.new("demo_camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 3.4 * len(names)
    cam = bpy.data.objects.new("demo_camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = (3.2 * (len(names) - 1) / 2, -12.0, 7.0)
    cam.rotation_euler = (math.radians(60), 0.0, 0.0)
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    shading = scene.display.shading
    colored = "ATTRIBUTE" if "ATTRIBUTE" in shading.bl_rna.properties["color_type"].enum_items else "VERTEX"
    shading.color_type = colored if any(n.endswith(".patches") for n in names) else "MATERIAL"
    scene.display.shading.show_cavity = False
    scene.render.resolution_x, scene.render.resolution_y = 400 * len(names), 420
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    bpy.data.objects.remove(cam)
    for name in names:
        bpy.data.objects[name].location.x = 0.0


def main():
    os.makedirs(OUT, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="ecmaps")
    scenes = []
    bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16)
    bpy.context.active_object.name = "torus"
    scenes.append((bpy.context.active_object, 96))
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    ob.name = "suzanne"
    sub = ob.modifiers.new("sub", "SUBSURF")
    sub.levels = 2
    bpy.ops.object.modifier_apply(modifier=sub.name)
    scenes.append((ob, 300))
    bpy.ops.mesh.primitive_cube_add()
    ob = bpy.context.active_object
    ob.name = "cube"
    bevel = ob.modifiers.new("bevel", "BEVEL")
    bevel.width, bevel.segments = 0.15, 3
    bpy.ops.object.modifier_apply(modifier=bevel.name)
    sub = ob.modifiers.new("sub", "SUBSURF")
    sub.subdivision_type, sub.levels = "SIMPLE", 2
    bpy.ops.object.modifier_apply(modifier=sub.name)
    bpy.context.view_layer.objects.active = ob
    run(bpy.ops.ecmaps.mark_features, angle=math.radians(30))
    scenes.append((ob, 120))
    for ob, target in scenes:
        names = demo(ob, target)
        print("ecmaps demo: %s done" % ob.name, flush=True)
        render([names[0], names[1], names[3], names[4]], os.path.join(OUT, ob.name + "_remesh.png"))
        render([names[2]], os.path.join(OUT, ob.name + "_patches.png"))
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(os.path.abspath(OUT), "demo.blend"))
    print("ecmaps demo: wrote %s" % OUT)


main()

"""Redo, Repeat Last, Undo and the background job, in a real Blender window
under Xvfb (make test-blender, through gui_redo.sh):

    BLENDER_USER_SCRIPTS=<tmp> xvfb-run -a blender --factory-startup START.blend \\
        --python tests/blender/gui_redo.py -- build/ecmaps-<version>.zip

Each step runs from a timer with a window context, as a click would:
Build Base Domain and Remesh invoked ('INVOKE_DEFAULT': the modal job),
Repeat Last (Shift+R), a changed value in the redo panel (the last
operator's properties, then ed.undo_redo, which is what Adjust Last
Operation does on a change), Undo and Redo; Make Multires invoked, redone
with other levels, undone and redone; then a large mesh whose job the
shell zooms the viewport under (mouse wheel: the modal must pass it
through) and cancels (Esc). Prints "gui redo: PASS" when every check held;
a crash prints nothing more.
"""
import sys
import traceback

import bpy

ZIP = sys.argv[sys.argv.index("--") + 1:][0]


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                region = next(r for r in area.regions if r.type == "WINDOW")
                return window, area, region
    raise AssertionError("no 3D viewport")


def ctx():
    window, area, region = view3d()
    return bpy.context.temp_override(window=window, area=area, region=region)


def busy(expected=None):
    """A job still runs (the add-on's own flag; without one, until `expected` exists)."""
    import ecmaps.blender.operators as ops

    if hasattr(ops, "_busy"):
        return bool(ops._busy)
    return expected is not None and expected not in bpy.data.objects


def faces(name):
    return len(bpy.data.objects[name].data.polygons)


def ours(role):
    return [o for o in bpy.data.objects if o.get("ecmaps_role") == role]


def say(*a):
    print("gui redo:", *a, flush=True)


def steps():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="ecmaps")
    with ctx():
        for ob in list(bpy.data.objects):
            bpy.data.objects.remove(ob)
        bpy.ops.ed.undo_push(message="empty")
        # undo=True: an undo step as a click makes (Python calls make none by default).
        bpy.ops.mesh.primitive_torus_add("EXEC_DEFAULT", True, major_segments=48, minor_segments=16)
    s = bpy.context.scene.ecmaps
    s.use_ratio, s.target_faces, s.levels = False, 60, 1
    yield 0.5

    # A click: the modal job.
    with ctx():
        started = bpy.ops.ecmaps.build_base_domain("INVOKE_DEFAULT")
    assert started == {"RUNNING_MODAL"}, started
    while busy("Torus.base"):
        yield 0.1
    yield 0.3
    base = bpy.data.objects["Torus.base"]
    assert 55 <= faces("Torus.base") <= 60, faces("Torus.base")
    assert bpy.context.view_layer.objects.active == base
    say("build invoked:", faces("Torus.base"))

    # Shift+R: the same again, synchronously, with the base active (repeat_last itself says CANCELLED).
    first = base.data["ecmaps_map"]["id"]
    with ctx():
        bpy.ops.screen.repeat_last("EXEC_DEFAULT", True)
    assert bpy.data.objects["Torus.base"].data["ecmaps_map"]["id"] != first, "Repeat Last did not run"
    assert len(ours("base")) == 1 and 55 <= faces("Torus.base") <= 60
    say("repeat last:", faces("Torus.base"))
    yield 0.3

    # The redo panel: another target, the run redone with it.
    wm = bpy.context.window_manager
    assert wm.operators[-1].bl_idname == "ECMAPS_OT_build_base_domain", wm.operators[-1].bl_idname
    wm.operators[-1].properties.target_faces = 50
    with ctx():
        assert bpy.ops.ed.undo_redo("EXEC_DEFAULT", True) == {"FINISHED"}
    assert len(ours("base")) == 1 and 45 <= faces("Torus.base") <= 50, faces("Torus.base")
    nb = faces("Torus.base")
    say("redo panel target 50:", nb)
    yield 0.3

    # Remesh by click, over the base shown; then a redo-panel level change and Repeat Last.
    with ctx():
        assert bpy.ops.ecmaps.remesh("INVOKE_DEFAULT") == {"RUNNING_MODAL"}
    while busy("Torus.remesh"):
        yield 0.1
    yield 0.3
    assert faces("Torus.remesh") == 4 * nb, (faces("Torus.remesh"), nb)
    assert wm.operators[-1].bl_idname == "ECMAPS_OT_remesh"
    wm.operators[-1].properties.levels = 2
    with ctx():
        assert bpy.ops.ed.undo_redo("EXEC_DEFAULT", True) == {"FINISHED"}
    assert faces("Torus.remesh") == 16 * nb, (faces("Torus.remesh"), nb)
    # A mark on the mesh shown: Repeat Last puts a new mesh into the object (under the
    # same name, since the old one is freed), which does not carry it.
    bpy.data.objects["Torus.remesh"].data["gui_redo_before_repeat"] = True
    with ctx():
        bpy.ops.screen.repeat_last("EXEC_DEFAULT", True)
    assert "gui_redo_before_repeat" not in bpy.data.objects["Torus.remesh"].data, "Repeat Last did not run"
    assert faces("Torus.remesh") == 16 * nb and len(ours("remesh")) == 1
    say("remesh, redo levels 2, repeat:", faces("Torus.remesh"))
    yield 0.3

    # Undo and Redo, back and forth: names looked up again, nothing dangles.
    with ctx():
        for _ in range(3):
            bpy.ops.ed.undo()
    with ctx():
        for _ in range(3):
            bpy.ops.ed.redo()
    assert faces("Torus.remesh") == 16 * nb and faces("Torus.base") == nb
    with ctx():
        bpy.ops.ed.undo()
        bpy.ops.ed.undo()
    yield 0.3
    with ctx():  # after an undo the base's map is read back from the mesh
        bpy.context.view_layer.objects.active = bpy.data.objects["Torus"]
        assert bpy.ops.ecmaps.remesh("EXEC_DEFAULT", True, levels=1) == {"FINISHED"}
    assert faces("Torus.remesh") == 4 * faces("Torus.base")
    say("undo/redo: alive")
    yield 0.3

    # Found by a user: the redo panel switched to Loop refine warned that it cannot carry UVs over, though
    # the click asked for none (a redo's stored properties all count as set). The click's own are kept.
    # Blender prints every report to its log: gui_redo.sh fails on the warning there.
    with ctx():
        assert bpy.ops.ecmaps.remesh("INVOKE_DEFAULT") == {"RUNNING_MODAL"}
    while busy("Torus.remesh"):
        yield 0.1
    yield 0.3
    assert wm.operators[-1].bl_idname == "ECMAPS_OT_remesh", wm.operators[-1].bl_idname
    wm.operators[-1].properties.smooth = "REFINE"
    with ctx():
        assert bpy.ops.ed.undo_redo("EXEC_DEFAULT", True) == {"FINISHED"}
    refine = 4 * faces("Torus.base") * 4 ** bpy.context.scene.ecmaps.smooth_levels
    assert faces("Torus.remesh") == refine, (faces("Torus.remesh"), refine)
    say("redo panel Loop refine, no UV warning:", faces("Torus.remesh"))
    yield 0.3

    # Make Multires by click (the modal job; its Multires is built when the job is done), a redo-panel
    # level change, then Undo (the object goes) and Redo (it comes back with its displacements).
    def top_level(name):
        import numpy as np

        ob = bpy.data.objects[name]
        dg = bpy.context.evaluated_depsgraph_get()
        me = ob.evaluated_get(dg).to_mesh()
        co = np.empty(3 * len(me.vertices))
        me.vertices.foreach_get("co", co)
        n = len(me.polygons)
        ob.evaluated_get(dg).to_mesh_clear()
        return n, co

    def multires_levels(name):
        return [m.total_levels for m in bpy.data.objects[name].modifiers if m.type == "MULTIRES"]

    bpy.context.scene.ecmaps.multires_levels = 2  # the scene afresh: an undo reloads it, `s` is stale
    with ctx():
        bpy.context.view_layer.objects.active = bpy.data.objects["Torus"]
        assert bpy.ops.ecmaps.multires("INVOKE_DEFAULT") == {"RUNNING_MODAL"}
    while busy("Torus.multires"):
        yield 0.1
    yield 0.3
    nb = faces("Torus.base")
    assert faces("Torus.multires") == nb and multires_levels("Torus.multires") == [2]
    assert top_level("Torus.multires")[0] == 3 * 4 * nb
    assert wm.operators[-1].bl_idname == "ECMAPS_OT_multires", wm.operators[-1].bl_idname
    wm.operators[-1].properties.levels = 3
    with ctx():
        assert bpy.ops.ed.undo_redo("EXEC_DEFAULT", True) == {"FINISHED"}
    assert multires_levels("Torus.multires") == [3] and len(ours("multires")) == 1
    n, co = top_level("Torus.multires")
    assert n == 3 * 16 * nb, (n, nb)
    with ctx():
        bpy.ops.ed.undo()
    yield 0.3
    assert "Torus.multires" not in bpy.data.objects, "Undo left the multires"
    with ctx():
        bpy.ops.ed.redo()
    yield 0.3
    import numpy as np

    again = top_level("Torus.multires")
    assert again[0] == n and np.allclose(again[1], co, atol=1e-6), "Redo lost the displacements"
    say("multires, redo levels 3, undo/redo:", n)
    yield 0.3

    # A long job: the viewport zooms under it (events pass through) and Esc cancels it.
    with ctx():
        bpy.ops.object.select_all("EXEC_DEFAULT", True, action="DESELECT")
        bpy.ops.mesh.primitive_torus_add("EXEC_DEFAULT", True, major_segments=256, minor_segments=240, location=(0, 0, 0))
    big = bpy.context.view_layer.objects.active.name
    yield 0.5
    _, area, _ = view3d()
    r3d = area.spaces.active.region_3d
    before = r3d.view_distance
    with ctx():
        assert bpy.ops.ecmaps.build_base_domain("INVOKE_DEFAULT", target_faces=200) == {"RUNNING_MODAL"}
    say("scroll now")
    zoomed = False
    while busy():
        zoomed = zoomed or abs(r3d.view_distance - before) > 1e-6
        yield 0.05
    assert zoomed, "the viewport did not zoom while the job ran: the modal swallowed the wheel"
    yield 0.3
    with ctx():
        assert bpy.ops.ecmaps.build_base_domain("INVOKE_DEFAULT", target_faces=150) == {"RUNNING_MODAL"}
    say("esc now")
    while busy():
        yield 0.05
    yield 0.3
    base = bpy.data.objects.get(big + ".base")
    assert base is not None and 190 <= faces(base.name) <= 200, "Esc cancelled the first run, or the second ran on"
    say("zoomed under the job and cancelled:", faces(base.name))
    say("PASS")


_steps = steps()


def tick():
    try:
        return next(_steps)
    except StopIteration:
        pass
    except Exception:  # noqa: BLE001
        say("FAIL\n" + traceback.format_exc())
    bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(tick, first_interval=1.0)

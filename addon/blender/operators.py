"""The EC-MAPS operators. Each reads the active mesh object and adds results
beside it (<name>.base, <name>.remesh, <name>.patches, <name>.curves); only
mark_features changes the source (its seams), and only when asked.

Native work runs in a worker thread that never touches bpy, behind a modal
operator that shows progress and cancels on ESC; under --background it runs
synchronously and prints progress lines. Errors are reported, never raised."""
import json
import math
import time
import threading

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from . import mesh_bridge, props
from .. import api

# Parameterizations already built, by (object, mesh fingerprint, settings).
_cache = {}


def _settings_key(s):
    return (s.use_ratio, s.target_faces, round(s.ratio, 9), s.use_seams, round(s.shape_weight, 9), s.repair,
            s.use_corner_angle, round(s.corner_angle, 9))


def _from_scene(op, context, names):
    """Properties the caller did not set come from the panel's settings (a
    script calling the operator skips invoke())."""
    settings = context.scene.ecmaps
    for name in names:
        if not op.properties.is_property_set(name):
            setattr(op, name, getattr(settings, name))


def _active_mesh(context):
    ob = context.active_object
    if ob is None or ob.type != "MESH":
        return None, "select a mesh object first"
    if len(ob.data.polygons) == 0:
        return None, "empty mesh: %s has no faces" % ob.name
    return ob, None


class _Worker:
    """Runs fn(progress) in a thread; progress(stage, fraction) -> bool cancels."""

    def __init__(self, fn):
        self.fn, self.result, self.error = fn, None, None
        self.stage, self.fraction, self.cancel = "", 0.0, False
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _progress(self, stage, fraction):
        self.stage, self.fraction = stage, fraction
        return not self.cancel

    def _run(self):
        try:
            self.result = self.fn(self._progress)
        except BaseException as e:  # reported by the operator, in the main thread
            self.error = e


class _LongRunning:
    """Mixin: compute(progress) off the main thread, then finish(context, result)."""

    def execute(self, context):
        prepared = self.prepare(context)
        if prepared is not None:
            return prepared
        if bpy.app.background or not context.window_manager.windows:
            shown = {"stage": None, "at": 0.0}

            def progress(stage, fraction):  # a line per stage and at most two a second
                now = time.monotonic()
                if stage != shown["stage"] or now - shown["at"] > 0.5:
                    print("ecmaps: %-10s %3.0f%%" % (stage, 100 * fraction))
                    shown.update(stage=stage, at=now)
                return True

            try:
                result = self.compute(progress)
            except Exception as e:  # noqa: BLE001 - reported, never raised into Blender
                return self._fail(e)
            return self._finish(context, result)
        self._worker = _Worker(self.compute)
        self._worker.thread.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        w = self._worker
        if event.type == "ESC":
            w.cancel = True
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}
        context.window_manager.progress_update(int(100 * w.fraction))
        context.workspace.status_text_set("EC-MAPS: %s %d%% (Esc to cancel)" % (w.stage, 100 * w.fraction))
        if w.thread.is_alive():
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self._timer)
        context.window_manager.progress_end()
        context.workspace.status_text_set(None)
        if w.error is not None:
            return self._fail(w.error)
        return self._finish(context, w.result)

    def _finish(self, context, result):
        try:
            done = self.finish(context, result)
            context.scene.ecmaps.last_error = ""
            return done
        except Exception as e:  # noqa: BLE001 - a bug of ours must not become a traceback in Blender
            return self._fail(e)

    def _fail(self, e):
        if isinstance(e, api.CancelledError):
            self.report({"WARNING"}, "EC-MAPS: cancelled; nothing was created")
        elif isinstance(e, ValueError):
            self.report({"ERROR"}, "EC-MAPS refused the mesh: %s" % e)
            # The panel offers to select what is wrong (ECMAPS_OT_select_defects).
            bpy.context.scene.ecmaps.last_error = str(e)
        else:
            self.report({"ERROR"}, "EC-MAPS internal error: %s: %s" % (type(e).__name__, e))
        return {"CANCELLED"}


def _parameterize_job(ob, settings):
    """What the worker needs, read from bpy in the main thread."""
    V, F, L = mesh_bridge.triangles(ob.data)
    seams = mesh_bridge.seam_edges(ob.data) if settings.use_seams else None
    key = (ob.name, mesh_bridge.fingerprint(ob.data), _settings_key(settings))
    options = dict(feature_edges=seams, shape_weight=settings.shape_weight, repair=settings.repair,
                   corner_angle=math.degrees(settings.corner_angle) if settings.use_corner_angle else None)
    if settings.use_ratio:
        options["ratio"] = settings.ratio
    else:
        options["target_faces"] = settings.target_faces
    return V, F, L, key, options


def _record(context, p):
    s = p.stats
    context.scene.ecmaps.last_stats = json.dumps({
        "levels": s["num_levels"], "base_faces": s["base_faces"], "input_faces": s["input_faces"],
        "seconds": round(sum(s["seconds"].values()), 3), "refused": sum(s["refusals"].values()),
        "min_angle_mean": round(s["base_quality"]["min_angle_mean"], 1), "warnings": s["warnings"]})


class ECMAPS_OT_build_base_domain(_LongRunning, bpy.types.Operator):
    """Build the base domain of the active mesh by edge collapse (its seams are features)"""
    bl_idname = "ecmaps.build_base_domain"
    bl_label = "Build Base Domain"
    bl_options = {"REGISTER", "UNDO"}

    target_faces: props.target_faces()
    ratio: props.ratio()
    use_ratio: props.use_ratio()
    use_seams: BoolProperty(name="Seams as features", default=True)
    shape_weight: props.shape_weight()
    repair: props.repair()
    use_corner_angle: props.use_corner_angle()
    corner_angle: props.corner_angle()

    def prepare(self, context):
        # A call that names one target (build_base_domain(target_faces=60)) aims at it.
        given = self.properties.is_property_set
        if not given("use_ratio") and given("target_faces") != given("ratio"):
            self.use_ratio = given("ratio")
        _from_scene(self, context, ("target_faces", "ratio", "use_ratio", "use_seams", "shape_weight", "repair",
                                    "use_corner_angle", "corner_angle"))
        ob, why = _active_mesh(context)
        if ob is None:
            self.report({"ERROR"}, "EC-MAPS: " + why)
            return {"CANCELLED"}
        self._ob = ob
        V, F, L, self._key, options = _parameterize_job(ob, self)
        self.compute = lambda progress: api.parameterize(V, F, progress=progress, **options)
        return None

    def finish(self, context, p):
        _cache[self._key] = p
        mesh_bridge.replace_object(self._ob.name + ".base")
        mesh_bridge.new_mesh_object(context, self._ob.name + ".base", p.base_vertices, p.base_faces, self._ob)
        _record(context, p)
        for w in p.stats["warnings"]:
            self.report({"WARNING"}, "EC-MAPS: " + w)
        self.report({"INFO"}, "EC-MAPS: %d faces -> %d base faces" % (len(p.faces), len(p.base_faces)))
        return {"FINISHED"}


class ECMAPS_OT_remesh(_LongRunning, bpy.types.Operator):
    """Add a remesh with subdivision connectivity on the active mesh's surface"""
    bl_idname = "ecmaps.remesh"
    bl_label = "Remesh"
    bl_options = {"REGISTER", "UNDO"}

    levels: props.levels()
    smooth: props.smooth()
    smooth_levels: props.smooth_levels()
    transfer_uv: BoolProperty(name="Carry UVs over", default=True)

    def prepare(self, context):
        _from_scene(self, context, ("levels", "smooth", "smooth_levels", "transfer_uv"))
        ob, why = _active_mesh(context)
        if ob is None:
            self.report({"ERROR"}, "EC-MAPS: " + why)
            return {"CANCELLED"}
        self._ob = ob
        settings = context.scene.ecmaps
        V, F, L, self._key, options = _parameterize_job(ob, settings)
        uv = mesh_bridge.active_uvs(ob.data) if self.transfer_uv else None
        cached = _cache.get(self._key)
        levels, smooth, smooth_levels = self.levels, self.smooth.lower(), self.smooth_levels

        def compute(progress):
            p = cached or api.parameterize(V, F, progress=progress, **options)
            progress("remesh", 0.0)
            r = api.remesh(p, levels=levels, smooth=smooth, smooth_levels=smooth_levels, progress=progress)
            corner_uv = None
            if uv is not None and smooth != "refine":
                # Per face corner, so that UV seams stay seams: each original
                # triangle's corner UVs (through the repair's corners, if any).
                loops = L[p.source_face[:, None], p.source_corner]
                corner_uv = api.transfer_corners(p, r, uv[loops])
            return p, r, corner_uv

        self.compute = compute
        return None

    def finish(self, context, result):
        p, r, corner_uv = result
        _cache[self._key] = p
        name = self._ob.name + ".remesh"
        mesh_bridge.replace_object(name)
        ob = mesh_bridge.new_mesh_object(context, name, r.vertices, r.faces, self._ob)
        if corner_uv is not None:
            layer = ob.data.uv_layers.new(name=self._ob.data.uv_layers.active.name)
            layer.data.foreach_set("uv", corner_uv.astype(np.float32).ravel())
        self.report({"INFO"}, "EC-MAPS: remesh with %d faces" % len(r.faces))
        return {"FINISHED"}


class ECMAPS_OT_show_patches(_LongRunning, bpy.types.Operator):
    """Colour a copy of the mesh by base triangle and draw the base edges on it"""
    bl_idname = "ecmaps.show_patches"
    bl_label = "Show Patches"
    bl_options = {"REGISTER", "UNDO"}

    def prepare(self, context):
        ob, why = _active_mesh(context)
        if ob is None:
            self.report({"ERROR"}, "EC-MAPS: " + why)
            return {"CANCELLED"}
        self._ob = ob
        V, F, L, self._key, options = _parameterize_job(ob, context.scene.ecmaps)
        cached = _cache.get(self._key)
        self._V, self._F = V, F

        def compute(progress):
            p = cached or api.parameterize(V, F, progress=progress, **options)
            p._inverse_map(progress)
            return p, p.patch_of_face, p.base_edge_curves()

        self.compute = compute
        return None

    def finish(self, context, result):
        p, patch, curves = result
        _cache[self._key] = p
        name = self._ob.name
        mesh_bridge.replace_object(name + ".patches")
        mesh_bridge.replace_object(name + ".curves")
        # The mesh the map is of (the mended copy when Repair is on).
        ob = mesh_bridge.new_mesh_object(context, name + ".patches", p.vertices, p.faces, self._ob)
        rng = np.random.default_rng(7)
        palette = np.concatenate([rng.uniform(0.25, 1.0, (len(p.base_faces), 3)),
                                  np.ones((len(p.base_faces), 1))], axis=1)
        # Per corner (each triangle's three loops), which every Blender since 3.2 can display.
        colors = ob.data.attributes.new("ecmaps_patch", "FLOAT_COLOR", "CORNER")
        colors.data.foreach_set("color", np.repeat(palette[patch], 3, axis=0).astype(np.float32).ravel())
        try:  # shown in the viewport's attribute / vertex colour shading
            ob.data.attributes.active_color = colors
        except (AttributeError, TypeError):
            pass
        cu = bpy.data.curves.new(name + ".curves", "CURVE")
        cu.dimensions = "3D"
        for line in curves:
            spline = cu.splines.new("POLY")
            spline.points.add(len(line) - 1)
            spline.points.foreach_set("co", np.hstack([line, np.ones((len(line), 1))]).astype(np.float32).ravel())
        cob = bpy.data.objects.new(name + ".curves", cu)
        cob.matrix_world = self._ob.matrix_world.copy()
        (self._ob.users_collection[0] if self._ob.users_collection else context.scene.collection).objects.link(cob)
        self.report({"INFO"}, "EC-MAPS: %d patches" % len(p.base_faces))
        return {"FINISHED"}


class ECMAPS_OT_select_defects(bpy.types.Operator):
    """Select, in Edit Mode, every element that makes EC-MAPS refuse the active mesh"""
    bl_idname = "ecmaps.select_defects"
    bl_label = "Select Offending Elements"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        ob, why = _active_mesh(context)
        if ob is None:
            self.report({"ERROR"}, "EC-MAPS: " + why)
            return {"CANCELLED"}
        if ob.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")  # edit-mode changes into the mesh data first
        me = ob.data
        V, F, _ = mesh_bridge.triangles(me)
        try:
            found = api.defects(V, F)
        except ValueError as e:
            self.report({"ERROR"}, "EC-MAPS: %s" % e)
            return {"CANCELLED"}
        if not found:
            context.scene.ecmaps.last_error = ""
            self.report({"INFO"}, "EC-MAPS: nothing to select, the mesh is valid")
            return {"FINISHED"}
        verts = np.zeros(len(V), dtype=bool)
        for d in found:
            idx = np.asarray(d["indices"], dtype=np.int64)
            if d["elements"] == "faces":
                idx = F[idx[idx < len(F)]]
            verts[idx.ravel()[(idx.ravel() >= 0) & (idx.ravel() < len(V))]] = True
        edges = np.empty(2 * len(me.edges), dtype=np.int32)
        me.edges.foreach_get("vertices", edges)
        edges = edges.reshape(-1, 2)
        polys = np.zeros(len(me.polygons), dtype=bool)
        loop_verts = np.empty(len(me.loops), dtype=np.int32)
        me.loops.foreach_get("vertex_index", loop_verts)
        starts = np.empty(len(me.polygons), dtype=np.int32)
        me.polygons.foreach_get("loop_start", starts)
        if len(loop_verts):
            polys = np.logical_and.reduceat(verts[loop_verts], starts) if len(starts) else polys
        me.vertices.foreach_set("select", verts)
        me.edges.foreach_set("select", verts[edges[:, 0]] & verts[edges[:, 1]])
        me.polygons.foreach_set("select", polys)
        bpy.ops.object.mode_set(mode="EDIT")
        context.tool_settings.mesh_select_mode = (True, False, False)
        what = ", ".join("%s: %d" % (d["name"], len(d["indices"])) for d in found)
        self.report({"INFO"}, "EC-MAPS: selected %d vertices (%s)" % (int(verts.sum()), what))
        return {"FINISHED"}


class ECMAPS_OT_mark_features(bpy.types.Operator):
    """Mark as seams the edges whose face normals differ by more than the angle"""
    bl_idname = "ecmaps.mark_features"
    bl_label = "Mark Features"
    bl_options = {"REGISTER", "UNDO"}

    angle: FloatProperty(name="Angle", default=math.radians(props.MARK_FEATURE_ANGLE), min=0.0, max=math.pi,
                         subtype="ANGLE")
    clear: BoolProperty(name="Clear seams first", default=True)

    def execute(self, context):
        ob, why = _active_mesh(context)
        if ob is None:
            self.report({"ERROR"}, "EC-MAPS: " + why)
            return {"CANCELLED"}
        if ob.mode == "EDIT":
            bpy.ops.object.mode_set(mode="OBJECT")
        me = ob.data
        n = np.empty(3 * len(me.polygons), dtype=np.float64)
        me.polygons.foreach_get("normal", n)
        n = n.reshape(-1, 3)
        E = np.empty(2 * len(me.edges), dtype=np.int32)
        me.edges.foreach_get("vertices", E)
        key = {tuple(sorted(e)): i for i, e in enumerate(E.reshape(-1, 2).tolist())}
        faces_of = [[] for _ in range(len(me.edges))]
        for f, poly in enumerate(me.polygons):
            for a, b in poly.edge_keys:
                faces_of[key[(a, b)]].append(f)
        seams = np.zeros(len(me.edges), dtype=bool)
        if not self.clear:
            me.edges.foreach_get("use_seam", seams)
        cos = math.cos(self.angle)
        for e, fs in enumerate(faces_of):
            if len(fs) == 2 and float(n[fs[0]] @ n[fs[1]]) < cos:
                seams[e] = True
        me.edges.foreach_set("use_seam", seams)
        me.update()
        self.report({"INFO"}, "EC-MAPS: %d feature edges marked as seams" % int(seams.sum()))
        return {"FINISHED"}


classes = (ECMAPS_OT_build_base_domain, ECMAPS_OT_remesh, ECMAPS_OT_show_patches, ECMAPS_OT_mark_features,
           ECMAPS_OT_select_defects)

"""The EC-MAPS operators. Build Base Domain, Show Patches, Remesh and Make
Multires read each selected mesh object (a result of ours stands for its
source) and add their results beside it (<name>.base, <name>.remesh,
<name>.multires, <name>.patches, <name>.curves, see results.py); only
Mark Features changes the source (the marks of the chosen kind, added to
the user's own).

The base object carries its map (storage.py): Remesh, Make Multires and
Show Patches use the base that is shown, after save and reload too, and
build one from the panel's settings only when there is none. Make
Multires's bpy work (multires.py) runs in the main thread once the job's
map is there.

execute() always finishes synchronously: scripts, the redo panel (Adjust
Last Operation) and Repeat Last call it. invoke() (a click, F3, a menu) runs
the native work in a worker thread that never touches bpy, behind a modal
handler that shows progress, cancels on Esc and passes every other event
through. Between modal steps only names and arrays are kept, never a bpy
object, and every object is looked up again by name when the work is done.
Errors are reported, never raised."""
import json
import math
import textwrap
import threading
import time

import bpy
import numpy as np

from . import mesh_bridge, multires, prefs, props, results, storage
from .. import api

BUILD_OPTIONS = ("target_faces", "ratio", "use_ratio", "use_seams", "feature_source", "feature_angle",
                 "shape_weight", "repair", "use_corner_angle", "corner_angle", "use_evaluated")

_busy = set()  # bl_idnames of the operators with a background job running


def _from_scene(op, context, names):
    """Properties the caller did not set come from the panel's settings (a
    script calling the operator skips invoke())."""
    settings = context.scene.ecmaps
    for name in names:
        if not op.properties.is_property_set(name):
            setattr(op, name, getattr(settings, name))


def _settings(s):
    """The build settings of s (operator or panel), JSON-able, to store with the base."""
    return {name: getattr(s, name) for name in BUILD_OPTIONS}


def _core_options(st, src, threads):
    options = dict(feature_edges=src.E, feature_angle=src.core_angle, shape_weight=st["shape_weight"],
                   repair=st["repair"], threads=threads,
                   corner_angle=props.degrees(st["corner_angle"]) if st["use_corner_angle"] else None)
    if st["use_ratio"]:
        options["ratio"] = st["ratio"]
    else:
        options["target_faces"] = st["target_faces"]
    return options


def _read(context, ob, st, carry=False):
    """The source as the settings st read it; carry: with its attributes and
    vertex weights too (for a remesh)."""
    features = _feature_kind(st)
    return mesh_bridge.Source(context, ob, features, st["feature_angle"], st["use_evaluated"], carry)


def _subject(context):
    """The object a single-object action is about: the active one, or the
    source of the active result of ours (in Object Mode)."""
    ob = context.active_object
    if ob is not None and ob.mode == "OBJECT" and results.role(ob):
        return bpy.data.objects.get(results.source_name(ob)) or ob
    return ob


def _candidates(context):
    """Objects the multi-object actions take: the active one first, then the other selected ones."""
    active = context.active_object
    obs = [active] if active is not None else []
    obs += [o for o in getattr(context, "selected_objects", None) or [] if o != active]
    return [o for o in obs if o.type == "MESH"]


STATUS_SECONDS = 4.0  # how long a word in the status bar stays


def _status(context, text, seconds):
    """Shows text in the status bar for `seconds` (none in the background)."""
    workspace = context.workspace
    if workspace is None or bpy.app.background:
        return
    workspace.status_text_set(text)

    def clear():
        try:
            workspace.status_text_set(None)
        except ReferenceError:  # the workspace is gone (file loaded)
            pass
    bpy.app.timers.register(clear, first_interval=seconds)


def _tag_redraw(context):
    wm = context.window_manager
    for window in wm.windows if wm is not None else []:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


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


def _compute_all(jobs, progress):
    """Every job's compute in turn; a refused mesh is that job's outcome, a cancel stops all."""
    out = []
    for i, job in enumerate(jobs):
        def part(stage, fraction, i=i):
            return progress(stage, (i + fraction) / len(jobs))

        try:
            out.append(job["compute"](part))
        except api.CancelledError:
            raise
        except Exception as e:  # noqa: BLE001 - reported per object
            out.append(e)
    return out


class _LongRunning:
    """Mixin: plan(context) -> jobs {"name", "compute"(progress), "finish"(context, result) -> names}."""

    OPTIONS = ()
    given: props.given()
    CARRIES = False  # whether a run reads the source's attributes and vertex weights (Remesh's do)

    @classmethod
    def poll(cls, context):
        if _busy:  # one job at a time: two could share a cached map
            cls.poll_message_set("EC-MAPS is still working (Esc cancels)")
            return False
        if not _candidates(context):
            hidden = getattr(context.view_layer.objects, "active", None) if context.view_layer else None
            if hidden is not None and hidden.type == "MESH" and not hidden.visible_get():
                # A hidden object is no active object to Blender: say so, or the greyed buttons puzzle.
                cls.poll_message_set("%s is hidden: show it (Alt+H) or select one of its results" % hidden.name)
            else:
                cls.poll_message_set("select a mesh object")
            return False
        return True

    def draw(self, context):  # the redo panel: what the Sidebar shows, in its order
        layout = self.layout
        layout.use_property_split = True
        for name in self.OPTIONS:
            if (name == "target_faces" and self.use_ratio) or (name == "ratio" and not self.use_ratio):
                continue
            if name == "feature_angle" and getattr(self, "feature_source", "") != "ANGLE":
                continue
            if name == "corner_angle" and not self.use_corner_angle:
                continue
            if name == "smooth_levels" and self.smooth != "REFINE":
                continue
            row = layout.row()
            # Greyed as in the Sidebar: Loop refine carries no UVs (found by a user: offered, then refused).
            row.active = not (name == "transfer_uv" and self.smooth == "REFINE")
            row.prop(self, name)
        for name in ("rebuild",):
            if hasattr(self, name):
                layout.prop(self, name)

    def _start(self, context):
        set_ = self.properties.is_property_set
        if "use_ratio" in self.OPTIONS and not set_("use_ratio"):  # a target given is the target meant
            if set_("target_faces") != set_("ratio"):
                self.use_ratio = set_("ratio")
        if set_("given"):  # a redo or Repeat Last: what the first run's caller gave, not the stored values
            self._given = set(self.given.split()) & set(self.OPTIONS)
        else:
            self._given = {name for name in self.OPTIONS if set_(name)}  # by the caller, not from the panel
            self.given = " ".join(sorted(self._given))
        _from_scene(self, context, self.OPTIONS)
        self._notes = []
        jobs = self.plan(context)
        if not jobs:
            if self._notes:  # nothing to do, and why
                self.report({"ERROR"}, "EC-MAPS: " + "; ".join(self._notes))
            return None
        return jobs

    def execute(self, context):
        jobs = self._start(context)
        if jobs is None:
            return {"CANCELLED"}
        wm = context.window_manager
        ui = not bpy.app.background and wm is not None and bool(wm.windows)
        shown = {"stage": None, "at": 0.0}

        def progress(stage, fraction):
            if ui:  # the cursor's progress counter: all a synchronous run can show
                wm.progress_update(int(100 * fraction))
                return True
            now = time.monotonic()  # a line per stage and at most two a second
            if stage != shown["stage"] or now - shown["at"] > 0.5:
                print("ecmaps: %-10s %3.0f%%" % (stage, 100 * fraction))
                shown.update(stage=stage, at=now)
            return True

        if ui:
            wm.progress_begin(0, 100)
        try:
            outcomes = _compute_all(jobs, progress)
        except api.CancelledError as e:
            return self._fail(context, e, None)
        finally:
            if ui:
                wm.progress_end()
        return self._finish_all(context, jobs, outcomes)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        jobs = self._start(context)
        if jobs is None:
            return {"CANCELLED"}
        self._jobs = jobs
        self._worker = _Worker(lambda progress: _compute_all(jobs, progress))
        self._worker.thread.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        _busy.add(self.bl_idname)
        return {"RUNNING_MODAL"}

    def _stop(self, context):
        _busy.discard(self.bl_idname)
        # Once more a moment later: the Sidebar's buttons stayed greyed (their poll reads _busy)
        # until the mouse moved (found by a user).
        if not bpy.app.background:
            bpy.app.timers.register(lambda: _tag_redraw(bpy.context), first_interval=0.2)
        wm = context.window_manager
        if getattr(self, "_timer", None) is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def modal(self, context, event):
        w = self._worker
        if event.type == "ESC" and event.value == "PRESS":
            w.cancel = True
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}  # the viewport, menus and shortcuts keep working
        if w.thread.is_alive():
            context.window_manager.progress_update(int(100 * w.fraction))
            if context.workspace is not None:
                context.workspace.status_text_set("EC-MAPS: %s %d%% (Esc to cancel)" % (w.stage, 100 * w.fraction))
            return {"PASS_THROUGH"}
        self._stop(context)
        if w.cancel or isinstance(w.error, api.CancelledError):
            # Esc came in while the last of the work ran: it stands, and nothing is created.
            return self._fail(context, api.CancelledError("cancelled"), None)
        if w.error is not None:
            return self._fail(context, w.error, None)
        return self._finish_all(context, self._jobs, w.result)

    def cancel(self, context):  # Blender ends the modal run (file loaded, window closed)
        self._worker.cancel = True
        self._stop(context)

    def _finish_all(self, context, jobs, outcomes):
        made, active_made = [], None
        for i, (job, outcome) in enumerate(zip(jobs, outcomes)):
            if isinstance(outcome, Exception):
                self._fail(context, outcome, job["name"])
                continue
            try:
                names = job["finish"](context, outcome)
            except Exception as e:  # noqa: BLE001 - a bug of ours must not become a traceback in Blender
                self._fail(context, e, job["name"])
                continue
            if context.scene.ecmaps.last_error_object == job["name"]:
                context.scene.ecmaps.last_error = context.scene.ecmaps.last_error_object = ""
            made += names
            if i == 0 and names:
                active_made = names[0]
        for note in self._notes:
            self.report({"WARNING"}, "EC-MAPS: " + note)
        _tag_redraw(context)
        if not made:
            return {"CANCELLED"}
        _select(context, made, active_made, [job["name"] for job in jobs])
        return {"FINISHED"}

    def _fail(self, context, e, name):
        if isinstance(e, api.CancelledError):
            self.report({"WARNING"}, "EC-MAPS: cancelled; nothing was created")
            # The status bar too, for a while: a cancelled modal's reports are not shown (found by a user:
            # after Esc nothing said that the work had stopped).
            _status(context, "EC-MAPS: cancelled; nothing was created", STATUS_SECONDS)
            print("ecmaps: cancelled; nothing was created")  # the console too: a cancelled modal's reports are not
        elif isinstance(e, _TooLarge):
            self.report({"ERROR"}, "EC-MAPS: %s (nothing was created)" % e)
        elif isinstance(e, ValueError):
            self.report({"ERROR"}, "EC-MAPS refused %s: %s" % (name or "the mesh", e))
            # The panel offers to select what is wrong (ECMAPS_OT_select_defects).
            context.scene.ecmaps.last_error = str(e)
            context.scene.ecmaps.last_error_object = name or ""
        else:
            self.report({"ERROR"}, "EC-MAPS internal error: %s: %s" % (type(e).__name__, e))
        _tag_redraw(context)
        return {"CANCELLED"}

    # -- planning, shared by the three ---------------------------------------------------------------

    def _small_enough(self, name, p, st, src, levels, smooth="none", smooth_levels=0, what="remesh"):
        """False, with an error, when the remesh (or Multires) would have more
        faces than the preference allows: base faces (the target, for a base
        built now; the worker checks again once it is built) x 4^levels."""
        if p is not None:
            base_faces = len(p.base_faces)
        else:
            target = round(st["ratio"] * len(src.F)) if st["use_ratio"] else st["target_faces"]
            base_faces = max(1, min(target, len(src.F)))
        why = _too_large(name, base_faces, levels, smooth, smooth_levels, prefs.max_remesh_faces(), what)
        if why is not None:
            self.report({"ERROR"}, "EC-MAPS: " + why)
        return why is None

    def _reading(self, read):
        """read(), or None with the reason noted when the source cannot be read as asked."""
        try:
            return read()
        except mesh_bridge.NotEvaluated as e:
            self._notes.append(str(e))
            return None

    def _sources(self, context):
        """(source name, source object or None, base object or None) per object to process."""
        out, seen = [], set()
        for ob in _candidates(context):
            name = results.source_name(ob)
            if name in seen:
                continue
            seen.add(name)
            src = bpy.data.objects.get(name)
            base = ob if results.role(ob) == "base" and storage.has_map(ob.data) else results.find(name, "base")
            if base is not None and not storage.has_map(base.data):
                base = None
            if src is not None and src.type != "MESH":
                src = None
            if base is None and src is not None:
                base = self._renamed_base(context, name, src)
            if src is None and base is None:
                self._notes.append("%s: its source %s is gone" % (ob.name, name))
                continue
            out.append((name, src, base))
        return out

    def _renamed_base(self, context, name, src_ob):
        """The base of an object renamed since it was built (its results still
        name the old name): the one base whose source no object has now and
        that was built from exactly this mesh. Its results follow the rename."""
        matches = []
        for old in results.orphans():
            base = results.find(old, "base")
            if base is None or not storage.has_map(base.data):
                continue
            meta = storage.meta(base.data)
            counted = not meta["settings"]["use_evaluated"] and src_ob.mode == "OBJECT"  # the data is the mesh
            if counted and meta.get("input_polygons") not in (None, len(src_ob.data.polygons)):
                continue  # another mesh, known without reading it
            try:
                same = _read(context, src_ob, meta["settings"]).fingerprint == meta["fingerprint"]
            except Exception:  # noqa: BLE001 - a mesh it cannot read is not that source
                same = False
            if same:
                matches.append((old, base))
        if len(matches) != 1:
            return None
        old, base = matches[0]
        results.follow_rename(old, name)
        self._notes.append("%s was renamed from %s: %s, built from it, is its base" % (name, old, base.name))
        return base

    def _check(self, src_ob):
        if len(src_ob.data.polygons) == 0 and src_ob.mode != "EDIT":
            self.report({"ERROR"}, "EC-MAPS: empty mesh: %s has no faces" % src_ob.name)
            return False
        return True

    def _base_plan(self, context, name, src_ob, base, rebuild, settings=None):
        """(p or None, settings, source read or None, build: bool) for the base of `name`; a base
        built now takes `settings` (the panel's when None)."""
        if base is not None:
            meta = storage.meta(base.data)
            st = meta["settings"]
            src = _read(context, src_ob, st, self.CARRIES) if src_ob is not None else None
            self._notes += src.notes if src is not None else []
            stale = src is not None and src.fingerprint != meta["fingerprint"]
            if stale and rebuild:
                return None, st, src, True
            if stale:
                self._notes.append("%s changed since %s was built: the base as built is used (Build Base Domain "
                                   "again, or tick Rebuild stale base in Adjust Last Operation, to follow the change)"
                                   % (name, base.name))
            corners = storage.corners(src.F, src.L) if src is not None else None
            if src is not None and (len(src.F) != meta["input_triangles"]
                                    or len(src.V) != meta.get("input_vertices", len(src.V))
                                    or meta.get("corners", corners) != corners):
                # Its faces or vertices no longer match the map's (other counts, or reordered, or edges
                # rotated: found by a user, every colour and weight scrambled): nothing carried from it.
                src = None
                self._notes.append("%s's faces no longer match %s: materials, UVs, attributes, vertex groups "
                                   "and shape keys are not carried over" % (name, base.name))
            wanted = settings or _settings(context.scene.ecmaps)
            changed = ["%s %s" % (words, "on" if st.get(key) else "off")
                       for key, words in (("use_evaluated", "Evaluated mesh"), ("repair", "Repair"))
                       if key in wanted and bool(wanted[key]) != bool(st.get(key))]
            if changed:  # the panel's ticks were ignored without a word (found by a user)
                self._notes.append("%s was built with %s, not as the panel says: the base as built is used "
                                   "(Build Base Domain applies the panel's)" % (base.name, " and ".join(changed)))
            p = storage.load(base.data)
            if base.mode == "OBJECT" and not mesh_bridge.built_as(base.data, p.base_vertices, p.base_faces):
                self._notes.append("%s was edited since it was built: the base as built, whose map it holds, "
                                   "is used (Build Base Domain again for a new one)" % base.name)
            return p, st, src, False
        st = settings or _settings(context.scene.ecmaps)
        src = _read(context, src_ob, st, self.CARRIES)
        self._notes += src.notes
        return None, st, src, True


def _base_face_tris(p):
    """The source triangle each base face's centroid lies in."""
    nb = len(p.base_faces)
    of, _ = p.locate_on_surface(np.arange(nb), np.full((nb, 3), 1.0 / 3.0))
    return p.source_face[of]


def _remesh_face_tris(p, r):
    """The source triangle each remesh face's centroid maps to (r with parameter points)."""
    g, bary = api._corner_bary(p, r)
    of, _ = p.locate_on_surface(*api._in_base(p, g, bary.mean(axis=1)))
    return p.source_face[of]


def _parameterize(src, st, progress, threads):
    """In the worker thread: `threads` was read from the preferences on the main thread (prefs.threads())."""
    try:
        p = api.parameterize(src.V, src.F, progress=progress, **_core_options(st, src, threads))
    except api.InvalidMeshError as e:
        if st["repair"]:  # the message counts the mended mesh's triangles, not Blender's
            raise
        raise api.InvalidMeshError(_with_polygons(str(e), src)) from None
    p._inverse_map(progress)  # built now, in the worker: Remesh and Show Patches then start at once
    return p, _base_face_tris(p)


class _TooLarge(Exception):
    """A remesh past the Largest remesh preference, found once its base is built."""


def _remesh_size(base_faces, levels, smooth, smooth_levels):
    """(faces, 1:4 splits) of a remesh of base_faces faces."""
    splits = levels + (smooth_levels if smooth == "refine" else 0)
    return base_faces * 4 ** splits, splits


def _too_large(name, base_faces, levels, smooth, smooth_levels, limit, what="remesh"):
    """Why a remesh (or Multires) of base_faces faces is past the Largest
    remesh preference, or None when it is not."""
    faces, splits = _remesh_size(base_faces, levels, smooth, smooth_levels)
    if faces <= limit:
        return None
    return ("the %s of %s would have %s faces (%d base faces x 4^%d), more than the %s of Preferences > "
            "Add-ons > EC-MAPS > Largest remesh: lower Levels or build a coarser base"
            % (what, name, format(faces, ","), base_faces, splits, format(limit, ",")))


def _with_polygons(message, src):
    """A refusal naming faces counts Blender's triangles of the mesh, not its
    polygons (a user looking for "face 90" of a 46-polygon mesh finds none):
    the polygons that hold the first offending triangles are added."""
    tri_poly = getattr(src, "tri_poly", None)
    if tri_poly is None:
        return message
    try:
        found = api.defects(src.V, src.F)
    except ValueError:
        return message
    for d in found:
        if d["elements"] == "faces" and message.startswith(d["name"]):
            polys = []
            for t in np.asarray(d["indices"]).ravel():
                if 0 <= t < len(tri_poly) and int(tri_poly[t]) not in polys:
                    polys.append(int(tri_poly[t]))
            if polys:
                shown = ", ".join(str(q) for q in polys[:3]) + (", ..." if len(polys) > 3 else "")
                return "%s; in Blender's numbering: polygon%s %s" % (message, "s" if len(polys) > 1 else "", shown)
    return message


def _make_base(context, src, st, p, tris):
    me = mesh_bridge.build_mesh(src.name + ".base", p.base_vertices, p.base_faces)
    mesh_bridge.give_look(me, src, tris)
    mesh_bridge.mark_features(me, p.base_constraint_edges, _feature_kind(st))
    storage.store(me, p, {"source": src.name, "fingerprint": src.fingerprint, "settings": st,
                          "input_triangles": int(len(src.F)), "input_polygons": int(src.num_polygons),
                          "data_polygons": int(src.data_polygons), "input_vertices": int(len(src.V)),
                          "corners": storage.corners(src.F, src.L)})
    return results.put(context, src.name, "base", me, src.placement)


def _feature_kind(st):
    """How the features of a run's settings were marked (None: not read)."""
    return st["feature_source"] if st["use_seams"] else None


def _record(context, p, name):
    s = p.stats
    context.scene.ecmaps.last_stats = json.dumps({"source": name,
        "levels": s["num_levels"], "base_faces": s["base_faces"], "input_faces": s["input_faces"],
        "seconds": round(sum(s["seconds"].values()), 3), "refused": sum(s["refusals"].values()),
        "min_angle_mean": round(s["base_quality"]["min_angle_mean"], 1), "warnings": s["warnings"]})


def _base_built(op, context, src, st, p, tris, stale_base=None):
    """The base object of a map built now, its stats recorded and the build said (also when a
    remesh, Multires or patches built it: a stale base rebuilt went unsaid, found by a user).
    Counted in triangles: the mesh was triangulated on the way in, and Blender's own face
    count (quads, n-gons) is said beside it."""
    name = _make_base(context, src, st, p, tris)
    _record(context, p, src.name)
    polygons = "" if src.num_polygons == len(p.faces) else " (%d faces)" % src.num_polygons
    again = " (built again: %s had changed since %s was built)" % (src.name, stale_base) if stale_base else ""
    op.report({"INFO"}, "EC-MAPS: %s: %d triangles%s -> %d base triangles%s"
              % (src.name, len(p.faces), polygons, len(p.base_faces), again))
    return name


def _gone(name):
    return bpy.data.objects.get(name) is None


def _select(context, made, active, sources):
    """The results selected and the first active; the sources hidden when the panel asks.
    From Edit Mode the results are shown, not selected: a selected result
    would join the next Edit Mode (found by a user: Tab out and in made the
    remesh edited too, and the next remesh was refused)."""
    layer = context.view_layer
    editing = context.active_object is not None and context.active_object.mode != "OBJECT"
    if not editing:
        for ob in context.selected_objects:
            ob.select_set(False)
    for name in made:
        ob = bpy.data.objects.get(name)
        if ob is not None and ob.name in layer.objects:
            # A result hidden earlier is made again in place: shown, or the
            # rerun looked like nothing happened, and selecting it would not hold.
            ob.hide_viewport = False
            ob.hide_set(False)
            ob.select_set(not editing)
    if not editing and active is not None and active in layer.objects:
        layer.objects.active = bpy.data.objects[active]
    if context.scene.ecmaps.hide_source and not editing:
        for name in sources:
            src = bpy.data.objects.get(name)
            if src is not None and name not in made and src.name in layer.objects:
                src.hide_set(True)


class ECMAPS_OT_build_base_domain(_LongRunning, bpy.types.Operator):
    """Build the base domain of each selected mesh by edge collapse; the base object keeps the map"""
    bl_idname = "ecmaps.build_base_domain"
    bl_label = "Build Base Domain"
    bl_options = {"REGISTER", "UNDO"}
    OPTIONS = BUILD_OPTIONS

    target_faces: props.target_faces()
    ratio: props.ratio()
    use_ratio: props.use_ratio()
    use_seams: props.use_seams()
    feature_source: props.feature_source()
    feature_angle: props.feature_angle()
    shape_weight: props.shape_weight()
    repair: props.repair()
    use_corner_angle: props.use_corner_angle()
    corner_angle: props.corner_angle()
    use_evaluated: props.use_evaluated()

    def plan(self, context):
        st = _settings(self)
        jobs = []
        for name, src_ob, _base in self._sources(context):
            if src_ob is None:
                self._notes.append("the source %s of its base is gone: nothing to build it from" % name)
                continue
            if not self._check(src_ob):
                continue
            src = self._reading(lambda: _read(context, src_ob, st))
            if src is None:
                continue
            self._notes += src.notes
            jobs.append({"name": name, "compute": lambda progress, src=src, threads=prefs.threads():
                         _parameterize(src, st, progress, threads),
                         "finish": lambda context, out, src=src: self._finish(context, src, st, *out)})
        return jobs

    def _finish(self, context, src, st, p, tris):
        if _gone(src.name):
            self.report({"WARNING"}, "EC-MAPS: %s is gone; nothing created" % src.name)
            return []
        for w in p.stats["warnings"]:
            self.report({"WARNING"}, "EC-MAPS: " + w)
        return [_base_built(self, context, src, st, p, tris)]


class ECMAPS_OT_remesh(_LongRunning, bpy.types.Operator):
    """Add a remesh with subdivision connectivity on each selected mesh's surface, over its base domain"""
    bl_idname = "ecmaps.remesh"
    bl_label = "Remesh"
    bl_options = {"REGISTER", "UNDO"}
    OPTIONS = ("levels", "smooth", "smooth_levels", "transfer_uv")
    CARRIES = True  # reads the source's attributes and vertex weights

    levels: props.levels()
    smooth: props.smooth()
    smooth_levels: props.smooth_levels()
    transfer_uv: props.transfer_uv()
    rebuild: props.rebuild()

    def plan(self, context):
        jobs = []
        levels, smooth, smooth_levels = self.levels, self.smooth.lower(), self.smooth_levels
        for name, src_ob, base in self._sources(context):
            if src_ob is not None and base is None and not self._check(src_ob):
                continue
            if not self._replaceable(name):
                continue
            planned = self._reading(lambda: self._base_plan(context, name, src_ob, base, self.rebuild))
            if planned is None:
                continue
            p, st, src, build = planned
            if not self._small_enough(name, p, st, src, levels, smooth, smooth_levels):
                continue
            uv = src.uv if (src is not None and self.transfer_uv) else {}
            if uv and smooth == "refine":
                if "transfer_uv" in self._given:  # asked for: say why not (the panel greys it out)
                    self._notes.append("Loop refine cannot carry UVs over (its new vertices have no parameter "
                                       "points): use Loop limit for UVs")
                uv = {}
            matrix = src.placement if src is not None else results.placement(base)

            def compute(progress, p=p, st=st, src=src, build=build, uv=uv, threads=prefs.threads(),
                        limit=prefs.max_remesh_faces(), name=name):
                tris = None
                if build:
                    p, tris = _parameterize(src, st, progress, threads)
                    # Judged by its target in plan(); a base may stop well above it.
                    why = _too_large(name, len(p.base_faces), levels, smooth, smooth_levels, limit)
                    if why is not None:
                        raise _TooLarge(why)
                progress("remesh", 0.0)
                r = api.remesh(p, levels=levels, smooth=smooth, smooth_levels=smooth_levels, progress=progress)
                plain = r if smooth != "refine" else r.control  # the mesh it refined, with its parameter points
                face_tris = np.repeat(_remesh_face_tris(p, plain), len(r.faces) // max(1, len(plain.faces)))
                carried = (mesh_bridge.carry(p, r, src, face_tris, bool(uv)) if src is not None
                           else ({}, {}, None, None, []))
                return p, tris, r, face_tris, carried

            jobs.append({"name": name, "compute": compute,
                         "finish": lambda context, out, name=name, src=src, st=st, base=base and base.name,
                         matrix=matrix: self._finish(context, name, src, st, base, matrix, *out)})
        return jobs

    def _replaceable(self, name):
        """Whether the last remesh of `name` (if any) can take a new mesh: not
        while it is edited (its mesh would change under Edit Mode)."""
        old = results.find(name, "remesh")
        if old is not None and old.mode != "OBJECT":
            self._notes.append("%s is in %s Mode: leave it for Object Mode first" % (old.name, old.mode.title()))
            return False
        return True

    def _finish(self, context, name, src, st, base, matrix, p, tris, r, face_tris, carried):
        if src is not None and _gone(src.name) or src is None and (base is None or _gone(base)):
            self.report({"WARNING"}, "EC-MAPS: %s is gone; nothing created" % name)
            return []
        if not self._replaceable(name):  # entered meanwhile (a modal job)
            return []
        made = []
        if tris is not None:  # no base yet (or a stale one, on request): built now, with its map
            made.append(_base_built(self, context, src, st, p, tris, base))
        me = mesh_bridge.build_mesh(name + ".remesh", r.vertices, r.faces)
        corner_uv, attributes, weights, offsets, left = carried
        if src is not None:
            mesh_bridge.give_look(me, src, face_tris, corner_uv)
            skipped = mesh_bridge.give_attributes(me, attributes, src)
        if r.smooth != "refine":  # the crease edges are numbered in the lattice, before Loop refinement
            mesh_bridge.mark_features(me, r.crease_edges, _feature_kind(st))
        made.insert(0, results.put(context, name, "remesh", me, matrix, collection_of=base if src is None else None))
        if src is not None:
            mesh_bridge.give_weights(bpy.data.objects[made[0]], src.groups, weights)
            if weights is not None:  # weights to deform by
                mesh_bridge.give_rig(bpy.data.objects[made[0]], src.armatures)
            if offsets is not None:  # after the groups, which a key may name
                mesh_bridge.give_shape_keys(bpy.data.objects[made[0]], src.shape_keys, offsets)
            left = src.not_carried + skipped + left
        if r.smooth == "refine" and _feature_kind(st) in ("SEAM", "SHARP", "ATTRIBUTE") and len(r.crease_edges):
            left = left + ["the feature marks"]
        if left:  # said, not silently dropped
            refined = src is None or any(n not in src.not_carried for n in left)
            self.report({"WARNING"}, "EC-MAPS: %s.remesh: not carried over: %s%s"
                        % (name, ", ".join(left), " (Loop refine's new vertices have no points of the original)"
                           if r.smooth == "refine" and refined else ""))
        f = r.folds or {}
        fixed = f.get("folded_before", 0) - f.get("folded_after", 0)
        mended = ("; %d %s that turned against the surface mended, %d left"
                  % (fixed, "face" if fixed == 1 else "faces", f["folded_after"]) if f.get("folded_before") else "")
        self.report({"INFO"}, "EC-MAPS: %s: remesh with %d faces over %d base faces%s" % (name, len(r.faces),
                                                                                         len(p.base_faces), mended))
        return made


class ECMAPS_OT_multires(_LongRunning, bpy.types.Operator):
    """Add the base domain of each selected mesh with a Multires modifier whose top level reproduces the \
original surface through the map and whose lower levels are its smooth coarser versions (for sculpting, baking)"""
    bl_idname = "ecmaps.multires"
    bl_label = "Make Multires"
    bl_options = {"REGISTER", "UNDO"}
    OPTIONS = BUILD_OPTIONS  # used when there is no base yet (or a stale one is rebuilt)

    levels: props.multires_levels()
    target_faces: props.target_faces()
    ratio: props.ratio()
    use_ratio: props.use_ratio()
    use_seams: props.use_seams()
    feature_source: props.feature_source()
    feature_angle: props.feature_angle()
    shape_weight: props.shape_weight()
    repair: props.repair()
    use_corner_angle: props.use_corner_angle()
    corner_angle: props.corner_angle()
    use_evaluated: props.use_evaluated()
    rebuild: props.rebuild()

    def draw(self, context):
        self.layout.use_property_split = True
        self.layout.prop(self, "levels")
        super().draw(context)

    def plan(self, context):
        if not self.properties.is_property_set("levels"):
            self.levels = context.scene.ecmaps.multires_levels
        jobs = []
        for name, src_ob, base in self._sources(context):
            if src_ob is not None and base is None and not self._check(src_ob):
                continue
            old = results.find(name, "multires")
            if old is not None and old.mode != "OBJECT":  # Multires cannot be rebuilt under Edit or Sculpt Mode
                self._notes.append("%s is in %s Mode: leave it for Object Mode first" % (old.name, old.mode.title()))
                continue
            planned = self._reading(lambda: self._base_plan(context, name, src_ob, base, self.rebuild,
                                                            _settings(self)))
            if planned is None:
                continue
            p, st, src, build = planned
            if not self._small_enough(name, p, st, src, self.levels, what="Multires"):
                continue
            matrix = src.placement if src is not None else results.placement(base)

            def compute(progress, p=p, st=st, src=src, build=build, threads=prefs.threads(),
                        limit=prefs.max_remesh_faces(), name=name, levels=self.levels):
                tris = None
                if build:
                    p, tris = _parameterize(src, st, progress, threads)
                    why = _too_large(name, len(p.base_faces), levels, "none", 0, limit, "Multires")
                    if why is not None:  # judged by its target in plan(); a base may stop well above it
                        raise _TooLarge(why)
                p._inverse_map(progress)
                progress("multires", 1.0)
                return p, tris, tris if tris is not None else _base_face_tris(p)

            jobs.append({"name": name, "compute": compute,
                         "finish": lambda context, out, name=name, src=src, st=st, base=base and base.name,
                         matrix=matrix: self._finish(context, name, src, st, base, matrix, *out)})
        return jobs

    def _finish(self, context, name, src, st, base, matrix, p, tris, face_tris):
        if src is not None and _gone(src.name) or src is None and (base is None or _gone(base)):
            self.report({"WARNING"}, "EC-MAPS: %s is gone; nothing created" % name)
            return []
        old = results.find(name, "multires")
        if old is not None and old.mode != "OBJECT":  # entered meanwhile (a modal job)
            self.report({"WARNING"}, "EC-MAPS: %s is in %s Mode; nothing created" % (old.name, old.mode.title()))
            return []
        made = []
        if tris is not None:  # no base yet (or a stale one, on request): built now, with its map
            made.append(_base_built(self, context, src, st, p, tris, base))
        me = mesh_bridge.build_mesh(name + ".multires", p.base_vertices, p.base_faces)
        if src is not None:
            mesh_bridge.give_look(me, src, face_tris)
        multires.drop(old)  # before its mesh (the displacements) is swapped out
        made.insert(0, results.put(context, name, "multires", me, matrix,
                                   collection_of=base if src is None else None))
        ob = bpy.data.objects[made[0]]
        try:
            creased = multires.build(context, ob, p, self.levels)
        except Exception:
            if old is None:  # not left half made: a plain base under the multires name
                bpy.data.objects.remove(ob)
                bpy.data.meshes.remove(me)
            raise
        self.report({"INFO"}, "EC-MAPS: %s: Multires of %d levels over %d base faces (%d creased edges)"
                    % (name, self.levels, len(p.base_faces), creased))
        return made


def _patch_material():
    """A material that shows the patch colours (the ecmaps_patch attribute) when rendered or in Material Preview."""
    mat = bpy.data.materials.get("ECMAPS patches")
    if mat is None:
        mat = bpy.data.materials.new("ECMAPS patches")
        mat.use_nodes = True
        nodes = mat.node_tree.nodes
        bsdf = next((n for n in nodes if n.type == "BSDF_PRINCIPLED"), None)
        attr = nodes.new("ShaderNodeAttribute")
        attr.attribute_name = props.PATCH_ATTRIBUTE
        if bsdf is not None:
            mat.node_tree.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def _show_colours(context):
    """Solid views that colour by material switch to colour by attribute, which shows the patches."""
    switched = 0
    wm = context.window_manager
    for window in wm.windows if wm is not None else []:
        for area in window.screen.areas:
            if area.type != "VIEW_3D":
                continue
            shading = area.spaces.active.shading
            if shading.type == "SOLID" and shading.color_type == "MATERIAL":
                shading.color_type = "VERTEX"
                switched += 1
    return switched


class ECMAPS_OT_show_patches(_LongRunning, bpy.types.Operator):
    """Colour a copy of each selected mesh by base triangle and draw the base edges on it as curves"""
    bl_idname = "ecmaps.show_patches"
    bl_label = "Show Patches"
    bl_options = {"REGISTER", "UNDO"}

    rebuild: props.rebuild()

    def plan(self, context):
        jobs = []
        for name, src_ob, base in self._sources(context):
            if src_ob is not None and base is None and not self._check(src_ob):
                continue
            planned = self._reading(lambda: self._base_plan(context, name, src_ob, base, self.rebuild))
            if planned is None:
                continue
            p, st, src, build = planned
            matrix = src.placement if src is not None else results.placement(base)

            def compute(progress, p=p, st=st, src=src, build=build, threads=prefs.threads()):
                tris = None
                if build:
                    p, tris = _parameterize(src, st, progress, threads)
                p._inverse_map(progress)
                return p, tris, p.patch_of_face, p.base_edge_curves()

            jobs.append({"name": name, "compute": compute,
                         "finish": lambda context, out, name=name, src=src, st=st, base=base and base.name,
                         matrix=matrix: self._finish(context, name, src, st, base, matrix, *out)})
        return jobs

    def _finish(self, context, name, src, st, base, matrix, p, tris, patch, curves):
        if src is not None and _gone(src.name) or src is None and (base is None or _gone(base)):
            self.report({"WARNING"}, "EC-MAPS: %s is gone; nothing created" % name)
            return []
        made = []
        if tris is not None:  # no base yet (or a stale one, on request): built now, with its map
            made.append(_base_built(self, context, src, st, p, tris, base))
        # The mesh the map is of (the mended copy when Repair is on).
        me = mesh_bridge.build_mesh(name + ".patches", p.vertices, p.faces)
        rng = np.random.default_rng(7)
        palette = np.concatenate([rng.uniform(0.25, 1.0, (len(p.base_faces), 3)),
                                  np.ones((len(p.base_faces), 1))], axis=1)
        # Per corner (each triangle's three loops), which every Blender since 3.2 can display.
        colors = me.attributes.new(props.PATCH_ATTRIBUTE, "FLOAT_COLOR", "CORNER")
        colors.data.foreach_set("color", np.repeat(palette[patch], 3, axis=0).astype(np.float32).ravel())
        try:  # shown in the viewport's attribute / vertex colour shading
            me.attributes.active_color = colors
        except (AttributeError, TypeError):
            pass
        me.materials.append(_patch_material())
        cu = bpy.data.curves.new(name + ".curves", "CURVE")
        cu.dimensions = "3D"
        extent = np.ptp(p.vertices, axis=0) if len(p.vertices) else np.ones(3)
        cu.bevel_depth = prefs.get("curve_bevel", props.CURVE_BEVEL) * float(np.linalg.norm(extent))
        cu.bevel_resolution = 1
        for line in curves:
            spline = cu.splines.new("POLY")
            spline.points.add(len(line) - 1)
            spline.points.foreach_set("co", np.hstack([line, np.ones((len(line), 1))]).astype(np.float32).ravel())
        holder = base if src is None else None
        made.insert(0, results.put(context, name, "patches", me, matrix, collection_of=holder))
        made.insert(1, results.put(context, name, "curves", cu, matrix, collection_of=holder))
        if _show_colours(context):
            self.report({"INFO"}, "EC-MAPS: the viewport colours by attribute now, to show the patches "
                                  "(Viewport Shading > Color)")
        self.report({"INFO"}, "EC-MAPS: %s: %d patches" % (name, len(p.base_faces)))
        return made


class ECMAPS_OT_select_defects(bpy.types.Operator):
    """Select, in Edit Mode, every element that makes EC-MAPS refuse the active mesh"""
    bl_idname = "ecmaps.select_defects"
    bl_label = "Select Offending Elements"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        ob = _subject(context)
        if ob is None or ob.type != "MESH":
            cls.poll_message_set("select a mesh object")
            return False
        return True

    def execute(self, context):
        ob = _subject(context)
        if ob.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")  # edit-mode changes into the mesh data first
        if context.view_layer.objects.active != ob:
            context.view_layer.objects.active = ob
        me = ob.data
        V, F, _ = mesh_bridge.triangles(me)
        try:
            found = api.defects(V, F)
        except ValueError as e:
            self.report({"ERROR"}, "EC-MAPS: %s" % e)
            return {"CANCELLED"}
        if not found:
            context.scene.ecmaps.last_error = context.scene.ecmaps.last_error_object = ""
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


def dihedral_edges(me, angle):
    """(edges,) bool: the manifold edges whose two faces' normals differ by more than angle."""
    n = np.empty(3 * len(me.polygons), dtype=np.float64)
    me.polygons.foreach_get("normal", n)
    n = n.reshape(-1, 3)
    edge_of = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("edge_index", edge_of)
    totals = np.empty(len(me.polygons), dtype=np.int64)
    me.polygons.foreach_get("loop_total", totals)
    face_of = np.repeat(np.arange(len(me.polygons)), totals)
    order = np.argsort(edge_of, kind="stable")
    counts = np.bincount(edge_of, minlength=len(me.edges))
    starts = np.cumsum(counts) - counts
    two = np.flatnonzero(counts == 2)
    f0, f1 = face_of[order[starts[two]]], face_of[order[starts[two] + 1]]
    marked = np.zeros(len(me.edges), dtype=bool)
    marked[two] = (n[f0] * n[f1]).sum(axis=1) < math.cos(angle)
    return marked


class ECMAPS_OT_mark_features(bpy.types.Operator):
    """Mark the edges whose faces meet at more than the angle, as seams, sharp edges or the ecmaps_feature \
attribute (the panel's feature source), adding to the marks already there"""
    bl_idname = "ecmaps.mark_features"
    bl_label = "Mark Features"
    bl_options = {"REGISTER", "UNDO"}

    angle: props.feature_angle()
    target: props.mark_target()
    clear: props.clear_marks()

    @classmethod
    def poll(cls, context):
        ob = _subject(context)
        if ob is None or ob.type != "MESH":
            cls.poll_message_set("select a mesh object")
            return False
        return True

    def execute(self, context):
        settings = context.scene.ecmaps
        if not self.properties.is_property_set("angle"):
            self.angle = settings.feature_angle
        if not self.properties.is_property_set("target"):
            self.target = settings.feature_source if settings.feature_source != "ANGLE" else "ATTRIBUTE"
        ob = _subject(context)
        if len(ob.data.polygons) == 0 and ob.mode != "EDIT":
            self.report({"ERROR"}, "EC-MAPS: empty mesh: %s has no faces" % ob.name)
            return {"CANCELLED"}
        mode = ob.mode
        if mode == "EDIT":
            bpy.ops.object.mode_set(mode="OBJECT")  # the edit into the mesh data, and the marks back after
        try:
            me = ob.data
            marked = dihedral_edges(me, self.angle)
            before = mesh_bridge.edge_flags(me, self.target)
            flags = marked if self.clear else before | marked
            mesh_bridge.set_edge_flags(me, self.target, flags)
        finally:
            if mode == "EDIT":
                bpy.ops.object.mode_set(mode="EDIT")
        what = dict((k, n) for k, n, _ in props.FEATURE_SOURCES)[self.target].lower()
        self.report({"INFO"}, "EC-MAPS: %d feature edges marked as %s (%d new)"
                    % (int(marked.sum()), what, int((marked & ~before).sum())))
        return {"FINISHED"}


class ECMAPS_OT_toggle_source(bpy.types.Operator):
    """Hide or show the object the active EC-MAPS result was made from"""
    bl_idname = "ecmaps.toggle_source"
    bl_label = "Hide / Show Source"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        src = bpy.data.objects.get(results.source_name(ob)) if results.role(ob) else None
        if src is None or src.name not in context.view_layer.objects:
            cls.poll_message_set("make an EC-MAPS result active")
            return False
        return True

    def execute(self, context):
        src = bpy.data.objects[results.source_name(context.active_object)]
        src.hide_set(not src.hide_get())
        return {"FINISHED"}


class ECMAPS_MT_menu(bpy.types.Menu):
    """EC-MAPS: base domains, patches and remeshes"""
    bl_idname = "ECMAPS_MT_menu"
    bl_label = "EC-MAPS"

    def draw(self, context):
        layout = self.layout
        layout.operator_context = "INVOKE_DEFAULT"
        layout.operator("ecmaps.mark_features")
        layout.operator("ecmaps.build_base_domain")
        layout.operator("ecmaps.show_patches")
        layout.operator("ecmaps.remesh")
        layout.operator("ecmaps.multires")
        layout.separator()
        layout.operator("ecmaps.select_defects")
        layout.operator("ecmaps.toggle_source")


def menu_entry(self, context):
    self.layout.separator()
    self.layout.menu(ECMAPS_MT_menu.bl_idname)


def wrapped(text, context, indent=0):
    """Lines of text that fit the region the panel is drawn in."""
    width = getattr(getattr(context, "region", None), "width", 0) or 240
    scale = getattr(getattr(context, "preferences", None), "system", None)
    scale = getattr(scale, "ui_scale", 1.0) or 1.0
    # About 7 pixels a character at scale 1, less the panel's margins and an icon.
    return textwrap.wrap(text, max(16, int((width - 40 * scale) / (7.0 * scale)) - indent)) or [""]


classes = (ECMAPS_OT_build_base_domain, ECMAPS_OT_remesh, ECMAPS_OT_multires, ECMAPS_OT_show_patches, ECMAPS_OT_mark_features,
           ECMAPS_OT_select_defects, ECMAPS_OT_toggle_source, ECMAPS_MT_menu)

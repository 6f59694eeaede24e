"""View3D > Sidebar > EC-MAPS: the settings, the actions, the base in use,
the last run."""
import json

import bpy
from bpy.props import StringProperty

from . import props, results, storage
from .operators import wrapped


class ECMAPS_Settings(bpy.types.PropertyGroup):
    target_faces: props.target_faces(aim=True)
    ratio: props.ratio(aim=True)
    use_ratio: props.use_ratio()
    use_seams: props.use_seams()
    feature_source: props.feature_source()
    feature_angle: props.feature_angle()
    shape_weight: props.shape_weight()
    repair: props.repair()
    use_corner_angle: props.use_corner_angle()
    corner_angle: props.corner_angle()
    use_evaluated: props.use_evaluated()
    levels: props.levels()
    smooth: props.smooth()
    smooth_levels: props.smooth_levels()
    transfer_uv: props.transfer_uv()
    multires_levels: props.multires_levels()
    hide_source: props.hide_source()
    last_stats: StringProperty(default="", description="figures of the last base domain built (JSON)")
    last_error: StringProperty(default="", description="why EC-MAPS last refused a mesh")
    last_error_object: StringProperty(default="", description="the object EC-MAPS last refused")


def _lines(col, text, context, icon="NONE"):
    for i, line in enumerate(wrapped(text, context, indent=3)):
        col.label(text=line, icon=icon if i == 0 else "BLANK1")


class VIEW3D_PT_ecmaps(bpy.types.Panel):
    bl_label = "EC-MAPS"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "EC-MAPS"

    def draw(self, context):
        s = context.scene.ecmaps
        layout = self.layout
        ob = context.active_object
        name = results.source_name(ob) if ob is not None else None
        src = bpy.data.objects.get(name) if name else None

        col = layout.column(align=True)
        col.label(text="Features")
        col.prop(s, "use_seams")
        sub = col.column(align=True)
        sub.active = s.use_seams
        sub.prop(s, "feature_source", text="From")
        if s.feature_source == "ANGLE":
            sub.prop(s, "feature_angle", text="Angle")
        else:
            # Here the angle only feeds Mark Features: it sits with that button,
            # apart from From, where it read as the marks' own angle (a GUI review).
            what = dict((k, n) for k, n, _ in props.FEATURE_SOURCES)[s.feature_source]
            sub.separator()
            sub.prop(s, "feature_angle", text="Mark beyond")
            op = sub.operator("ecmaps.mark_features", text="Mark Features as " + what)
            op.angle, op.target = s.feature_angle, s.feature_source

        col = layout.column(align=True)
        col.label(text="Base domain")
        col.prop(s, "use_ratio")
        col.prop(s, "ratio" if s.use_ratio else "target_faces")
        col.prop(s, "shape_weight")
        row = col.row(align=True)
        row.prop(s, "use_corner_angle", text="")
        sub = row.row(align=True)
        sub.active = s.use_corner_angle
        sub.prop(s, "corner_angle")
        col.prop(s, "repair")
        col.prop(s, "use_evaluated")
        if not s.use_evaluated:
            _lines(col, "The mesh data as is: no modifiers, the Basis shape", context, icon="INFO")
        col.operator("ecmaps.build_base_domain")
        if s.last_error and s.last_error_object and s.last_error_object == name:
            box = col.box()
            head, _, rest = s.last_error.partition(":")
            _lines(box, "%s refused: %s" % (s.last_error_object, head), context, icon="ERROR")
            if rest.strip():  # indented under the head, every line alike (the first was not)
                _lines(box, rest.strip(), context, icon="BLANK1")
            box.operator("ecmaps.select_defects")
            box.label(text="or tick Repair to mend a copy")
        base = results.find(name, "base") if name else None
        if ob is not None and results.role(ob) == "base":
            base = ob
        if base is not None and storage.has_map(base.data):
            meta = storage.meta(base.data)
            box = col.box()
            _lines(box, "Show Patches, Remesh and Make Multires use %s (%d faces)" % (base.name, len(base.data.polygons)),
                   context, icon="MESH_ICOSPHERE")
            # A quick check of the data's polygon count (hashing on every redraw costs too much).
            # (Its evaluated mesh's count is not the data's, found by a user: a false warning; a base
            # stores the data's count, an older one only the count it read.)
            evaluated = meta["settings"].get("use_evaluated")
            data = meta.get("data_polygons", None if evaluated else meta.get("input_polygons"))
            if src is not None and src.mode == "OBJECT" and data is not None and len(src.data.polygons) != data:
                _lines(box, "%s changed since %s was built: Build Base Domain again to follow the change"
                       % (src.name, base.name), context, icon="ERROR")
        elif src is not None:
            _lines(col, "No base yet: Show Patches, Remesh and Make Multires build one with these settings", context,
                   icon="INFO")
        col.operator("ecmaps.show_patches")

        col = layout.column(align=True)
        col.label(text="Remesh")
        col.prop(s, "levels")
        row = col.row(align=True)  # its own label: the dropdown's "Smooth" was cut to "Smo..." at the Sidebar's width
        row.label(text="Smooth")
        row.prop(s, "smooth", text="")
        if s.smooth == "REFINE":
            col.prop(s, "smooth_levels")
        row = col.row()
        row.active = s.smooth != "REFINE"
        row.prop(s, "transfer_uv")
        if s.smooth == "REFINE" and s.transfer_uv:
            _lines(col, "Loop refine does not carry UVs over", context, icon="INFO")
        col.operator("ecmaps.remesh")

        col = layout.column(align=True)
        col.label(text="Multires")
        col.prop(s, "multires_levels")
        col.operator("ecmaps.multires")

        col = layout.column()  # apart: the tick and the button read as one control (found by a user)
        col.prop(s, "hide_source", text="Hide source after each run")
        if ob is not None and results.role(ob) and src is not None and src != ob:
            if src.hide_viewport:  # the button would change nothing that shows
                _lines(col, "%s is disabled in viewports (the monitor icon in the Outliner)" % src.name, context,
                       icon="INFO")
            else:
                col.operator("ecmaps.toggle_source", text="Show Source" if src.hide_get() else "Hide Source",
                             icon="HIDE_OFF" if src.hide_get() else "HIDE_ON")
        if s.last_stats:
            st = json.loads(s.last_stats)
            box = layout.box()
            # Whose: the last base built may be another object's (found by a user).
            box.label(text="Last base: %s" % st["source"] if st.get("source") else "Last base")
            box.label(text="%d -> %d triangles" % (st["input_faces"], st["base_faces"]))
            box.label(text="%d levels, %.2f s" % (st["levels"], st["seconds"]))
            box.label(text="%d refused collapses" % st["refused"])
            box.label(text="mean min angle %.1f" % st["min_angle_mean"])
            for w in st.get("warnings", []):
                _lines(box, w, context, icon="ERROR")


classes = (ECMAPS_Settings, VIEW3D_PT_ecmaps)

"""View3D > Sidebar > EC-MAPS: the settings, the four actions, the last run."""
import json
import math

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from . import props


class ECMAPS_Settings(bpy.types.PropertyGroup):
    target_faces: props.target_faces(aim=True)
    ratio: props.ratio(aim=True)
    use_ratio: props.use_ratio()
    use_seams: BoolProperty(name="Seams as features", default=True, description="keep seams as base edges")
    shape_weight: props.shape_weight()
    repair: props.repair()
    feature_angle: FloatProperty(name="Feature angle", default=math.radians(props.MARK_FEATURE_ANGLE), min=0.0,
                                 max=math.pi, subtype="ANGLE",
                                 description="Mark Features marks the edges whose faces meet at more than this")
    use_corner_angle: props.use_corner_angle()
    corner_angle: props.corner_angle()
    levels: props.levels()
    smooth: props.smooth()
    smooth_levels: props.smooth_levels()
    transfer_uv: BoolProperty(name="Carry UVs over", default=True)
    last_stats: StringProperty(default="")
    last_error: StringProperty(default="", description="why EC-MAPS last refused a mesh")


class VIEW3D_PT_ecmaps(bpy.types.Panel):
    bl_label = "EC-MAPS"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "EC-MAPS"

    def draw(self, context):
        s = context.scene.ecmaps
        layout = self.layout
        col = layout.column(align=True)
        col.label(text="Features")
        col.prop(s, "feature_angle", text="Angle")
        op = col.operator("ecmaps.mark_features", text="Mark Features as Seams")
        op.angle = s.feature_angle
        col.prop(s, "use_seams")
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
        col.operator("ecmaps.build_base_domain")
        if s.last_error:
            box = col.box()
            box.label(text="Refused: " + s.last_error.split(":")[0], icon="ERROR")
            box.label(text=s.last_error.split(":", 1)[-1].strip()[:60])
            box.operator("ecmaps.select_defects")
            box.label(text="or tick Repair to mend a copy")
        col.operator("ecmaps.show_patches")
        col = layout.column(align=True)
        col.label(text="Remesh")
        col.prop(s, "levels")
        col.prop(s, "smooth")
        if s.smooth == "REFINE":
            col.prop(s, "smooth_levels")
        col.prop(s, "transfer_uv")
        col.operator("ecmaps.remesh")
        info = layout.column(align=True)
        info.label(text="Modifiers are not applied:", icon="INFO")
        info.label(text="the mesh data is used as is.")
        if s.last_stats:
            st = json.loads(s.last_stats)
            box = layout.box()
            box.label(text="Last run")
            box.label(text="%d -> %d faces" % (st["input_faces"], st["base_faces"]))
            box.label(text="%d levels, %.2f s" % (st["levels"], st["seconds"]))
            box.label(text="%d refused collapses" % st["refused"])
            box.label(text="mean min angle %.1f" % st["min_angle_mean"])
            for w in st.get("warnings", []):
                box.label(text=w[:80], icon="ERROR")


classes = (ECMAPS_Settings, VIEW3D_PT_ecmaps)

"""The Blender properties of the EC-MAPS options, shared by the panel's
settings and the operators' redo panels. Their defaults are api.DEFAULTS,
read from the native options structs, so the panel, the API and the command
line cannot drift apart. An option that is off (None in the API) is an
unticked checkbox here: use_corner_angle."""
import math

from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from .. import api

D = api.DEFAULTS

# Blender-only settings (no core option behind them):
MARK_FEATURE_ANGLE = 40.0  # degrees: Mark Features marks edges whose faces meet at more
TARGET_FACES_SHOWN = 500   # the absolute target's initial value; the default target is the ratio
MULTIRES_LEVELS = 3  # Make Multires' levels
ANGLE_SHOWN_WHEN_OFF = 90.0  # degrees shown (greyed) when an angle option is off by default


def _aim_at_count(self, context):
    self.use_ratio = False  # setting a face count means aiming at it (scripts set target_faces alone)


def _aim_at_ratio(self, context):
    self.use_ratio = True


# aim=True for the panel's settings: editing one target there chooses it. An
# operator does the same from which of its arguments were given (an update
# callback there would fire while the operator copies the panel's values).
def target_faces(aim=False):
    return IntProperty(name="Target faces", default=TARGET_FACES_SHOWN, min=1, update=_aim_at_count if aim else None,
                       description="base face count to reach (setting it turns Use ratio off)")


def ratio(aim=False):
    return FloatProperty(name="Ratio", default=D["ratio"], min=0.0, max=1.0, precision=3, step=0.1,
                         update=_aim_at_ratio if aim else None,
                         description="base faces as a fraction of the mesh's faces (setting it turns Use ratio on)")


def use_ratio():
    # The core's default target is the ratio (no absolute target).
    return BoolProperty(name="Use ratio", default=D["target_faces"] is None,
                        description="aim at a fraction of the faces instead of a face count")


def shape_weight():
    return FloatProperty(name="Shape weight", default=D["shape_weight"], min=0.0,
                         description="weight of well-shaped triangles against geometric error in the collapse order")


def repair():
    return BoolProperty(name="Repair", default=False,
                        description="mend the mesh data first: merge close vertices, drop degenerate and duplicate "
                                    "faces, split non-manifold edges and vertices, orient (the object is not changed)")


def use_corner_angle():
    return BoolProperty(name="Keep sharp corners", default=D["corner_angle"] is not None,
                        description="keep the vertices where a seam or the border turns sharply as base corners")


def corner_angle():
    degrees = D["corner_angle"] if D["corner_angle"] is not None else ANGLE_SHOWN_WHEN_OFF
    return FloatProperty(name="Corner angle", default=math.radians(degrees), min=0.0, max=math.pi, subtype="ANGLE",
                         description="where a seam or the mesh's border turns by more, the base keeps the vertex "
                                     "as a corner")


def levels():
    return IntProperty(name="Levels", default=D["levels"], min=0, max=6,
                       description="1:4 splits of every base triangle (each level multiplies the faces by 4)")


def multires_levels():
    return IntProperty(name="Levels", default=MULTIRES_LEVELS, min=1, max=6,
                       description="Multires levels (each splits every quad in four; the top level lies on "
                                   "the original surface)")


def smooth():
    names = {"none": ("NONE", "None", "vertices on the original surface"),
             "limit": ("LIMIT", "Loop limit", "vertices moved to their Loop limit positions"),
             "refine": ("REFINE", "Loop refine", "more Loop levels, then the limit")}
    return EnumProperty(name="Smooth", items=list(names.values()), default=names[D["smooth"]][0],
                        description="plain, or smoothed by Loop subdivision with features as creases")


def smooth_levels():
    return IntProperty(name="Loop levels", default=D["smooth_levels"], min=1, max=min(3, D["max_smooth_levels"]),
                       description="extra Loop levels of Loop refine")


# Blender-side inputs and outputs (no core option behind them either).
FEATURE_SOURCES = (
    ("SEAM", "Seams", "the edges marked as seams (Edge > Mark Seam); UV seams are features too"),
    ("SHARP", "Sharp edges", "the edges marked sharp (Edge > Mark Sharp)"),
    ("ATTRIBUTE", "Attribute", "the boolean edge attribute ecmaps_feature (Mark Features writes it)"),
    ("ANGLE", "Angle", "every edge whose faces meet at more than the feature angle (nothing is marked)"),
)
FEATURE_SOURCE_DEFAULT = "SEAM"  # seams as features, as the add-on always read them
FEATURE_ATTRIBUTE = "ecmaps_feature"
PATCH_ATTRIBUTE = "ecmaps_patch"  # the base patch colours on a base or remesh (Show Patches)
CURVE_BEVEL = 0.002  # the curves' bevel depth, as a fraction of the object's bounding-box diagonal
MAPS_KEPT = 2  # parameterizations (with their inverse maps) held in memory
# The largest remesh Remesh makes without being told otherwise (preferences):
# Suzanne subdivided twice as its own base at 6 levels is 32M faces, which
# ran Blender 3.4 past 10 minutes and 2.7 GB before it was stopped.
MAX_REMESH_FACES = 10_000_000


def use_seams():
    return BoolProperty(name="Use features", default=True,
                        description="keep the feature edges (from the chosen source) as base edges; off: none")


def feature_source():
    return EnumProperty(name="Features from", items=FEATURE_SOURCES, default=FEATURE_SOURCE_DEFAULT,
                        description="where the feature edges come from")


def degrees(angle):
    """An angle property in degrees, for the core: Blender keeps it as float32
    radians, and pi (the largest, 180 degrees) comes back as 180.000005."""
    return min(180.0, math.degrees(angle))


def feature_angle():
    return FloatProperty(name="Feature angle", default=math.radians(MARK_FEATURE_ANGLE), min=0.0, max=math.pi,
                         subtype="ANGLE",
                         description="edges whose faces meet at more than this are features (the Angle source) "
                                     "or are marked by Mark Features")


def mark_target():
    return EnumProperty(name="Mark as", items=FEATURE_SOURCES[:3], default=FEATURE_SOURCE_DEFAULT,
                        description="where Mark Features writes the edges it finds (the panel's feature source)")


def clear_marks():
    return BoolProperty(name="Clear first", default=False,
                        description="unmark every edge of the chosen kind before marking (off: only adds marks)")


def use_evaluated():
    return BoolProperty(name="Evaluated mesh", default=False,
                        description="build from the mesh as shown, modifiers and shape keys applied; off: the mesh "
                                    "data as is (no modifiers, the Basis shape)")


def transfer_uv():
    return BoolProperty(name="Carry UVs over", default=True,
                        description="every UV map of the source onto the remesh, per face corner (UV seams stay "
                                    "seams); Loop refine cannot carry them")


def rebuild():
    return BoolProperty(name="Rebuild stale base", default=False,
                        description="when the source mesh changed since its base was built, build the base again "
                                    "(with the base's own settings) instead of using the one shown")


def given():
    # The options the caller of an operator gave, kept with the run so that a redo (whose stored
    # properties all count as set) still tells them from the panel's settings; not remembered
    # between runs (SKIP_SAVE) and never shown (HIDDEN).
    return StringProperty(name="Given options", default="", options={"HIDDEN", "SKIP_SAVE"},
                          description="the options the caller gave, kept for a redo (internal)")


def hide_source():
    return BoolProperty(name="Hide source", default=False,
                        description="hide the source object in the viewport once a result is made")

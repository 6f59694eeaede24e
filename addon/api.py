"""The numpy-level API of EC-MAPS; needs no Blender.

    p = ecmaps.parameterize(V, F, target_faces=500)
    p.base_vertices, p.base_faces        # the base domain
    p.vertex_face, p.vertex_bary         # each original vertex on the base domain
    p.save("map.npz"); q = ecmaps.load("map.npz")
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from . import _core

InvalidMeshError = _core.InvalidMeshError
CancelledError = _core.CancelledError

# Every option default, read from the native options structs (parameterize.h
# ParameterizeOptions, repair.h RepairOptions, remesh.h RemeshOptions): the one
# source the API, the command line and the Blender panel all use. None is off.
DEFAULTS = dict(_core.parameterize_defaults(), **_core.remesh_defaults())

# The arrays a Parameterization carries, with their dtypes; save()/load() use them.
_ARRAYS = {
    "vertices": np.float64,
    "faces": np.int32,
    "base_vertices": np.float64,
    "base_faces": np.int32,
    "base_vertex_origin": np.int32,
    "base_constraint_edges": np.int32,
    "base_corners": np.int32,
    "vertex_face": np.int32,
    "vertex_bary": np.float64,
    "vertex_kind": np.uint8,
    "source_vertex": np.int32,
    "source_face": np.int32,
    "source_corner": np.int32,
}

# Arrays of the inverse direction, computed on demand and written by save().
_DERIVED = ("base_vertex_face", "base_vertex_bary", "patch_of_face", "base_edge_curve_points",
            "base_edge_curve_offsets", "base_edge_curve_ends")


class Parameterization:
    """The map of an original mesh onto its base domain (paper §2).

    vertex_face[i], vertex_bary[i]: the base face of original vertex i and its
    barycentric coordinates in that face's corner order (-1 for unreferenced
    vertices). base_vertex_origin[j]: the original vertex that base vertex j is
    (kept by a half-edge collapse), or -1 for a new vertex V*.
    base_constraint_edges: base edges that carry feature chains or boundaries.
    base_corners: base vertices where chains meet, end, or turn by more than
    corner_angle (kept through the collapses; corners for Loop smoothing).
    source_vertex, source_face: the input vertex and face each of vertices and
    faces comes from (the identity unless parameterize(repair=True) mended it);
    source_corner (m,3): which corner of that input face each corner is.
    threads: the cores the inverse direction is built on when first needed
    (remesh(), to_surface(), transfer(), the base edge curves; 0: every core;
    the result is the same for any number): parameterize()'s threads, or
    load()'s.
    """

    def __init__(self, arrays: dict, stats: dict, threads=DEFAULTS["threads"]):
        for name, dtype in _ARRAYS.items():
            setattr(self, name, np.asarray(arrays[name], dtype=dtype))
        self.stats = stats
        self.threads = _threads(threads)

    # The inverse direction (paper §3), built on first use.
    def _inverse_map(self, progress=None):
        if getattr(self, "_inverse", None) is None:
            self._inverse = _core.InverseMap(self.vertices, self.faces, self.base_vertices, self.base_faces,
                                             self.vertex_face, self.vertex_bary, self.base_vertex_origin,
                                             progress=_progress(progress), threads=self.threads)
        return self._inverse

    def locate_on_surface(self, face, bary):
        """Parameter points (base face (k,), barycentric (k,3)) -> (original face, barycentric).
        A face index must be a whole number of a base face, a barycentric finite,
        each coordinate >= 0 and their sum 1 (within 1e-6): anything else is
        not a point of the base and raises ValueError."""
        face = np.asarray(face).reshape(-1)
        bary = np.asarray(bary, dtype=np.float64)
        if bary.size and (bary.shape[-1:] != (3,) or bary.ndim > 2):
            raise ValueError("barycentrics must have shape (k, 3) (or (3,) for one point), got %s" % (bary.shape,))
        bary = bary.reshape(-1, 3)
        if len(face) != len(bary):
            raise ValueError("got %d base faces but %d barycentrics" % (len(face), len(bary)))
        if len(face) and not np.issubdtype(face.dtype, np.integer):
            whole = np.issubdtype(face.dtype, np.floating) and np.isfinite(face).all() and (face == np.floor(face)).all()
            if not whole:
                raise ValueError("base face indices must be whole numbers, got %s values" % face.dtype)
            face = face.astype(np.int64)
        if len(face) and (face.min() < 0 or face.max() >= len(self.base_faces)):
            raise ValueError("base face index out of range: 0..%d expected, got %d..%d"
                             % (len(self.base_faces) - 1, face.min(), face.max()))
        if len(bary) and (not np.isfinite(bary).all() or bary.min() < -1e-6
                          or np.abs(bary.sum(axis=1) - 1).max() > 1e-6):
            bad = int(np.flatnonzero(~np.isfinite(bary).all(1) | (bary.min(1) < -1e-6)
                                     | (np.abs(bary.sum(1) - 1) > 1e-6))[0])
            raise ValueError("barycentrics must be finite, each >= 0 and sum to 1; point %d has %s"
                             % (bad, bary[bad].tolist()))
        face = np.ascontiguousarray(face, dtype=np.int32)
        bary = np.ascontiguousarray(bary)
        return self._inverse_map().locate(face, bary)

    def to_surface(self, face, bary):
        """Parameter points (base face (k,), barycentric (k,3)) -> (k,3) points on the original surface.
        A point on a base edge or base vertex gives the same point whichever face holds it."""
        of, ob = self.locate_on_surface(face, bary)
        corners = self.vertices[self.faces[of]]  # (k, 3 corners, 3)
        return np.einsum("ki,kij->kj", ob, corners)

    @property
    def base_vertex_face(self):
        """(nb,) the original face each base vertex lies in (exact point location)."""
        return self._base_vertex_points()[0]

    @property
    def base_vertex_bary(self):
        """(nb,3) its barycentrics there; a base vertex that is an original vertex maps to itself."""
        return self._base_vertex_points()[1]

    def _base_vertex_points(self):
        if getattr(self, "_base_points", None) is None:
            self._base_points = self._inverse_map().base_vertex_points()
        return self._base_points

    def base_edge_curves(self):
        """One (k,3) polyline per base edge, drawn on the original surface through
        the cross points (paper §3), from one back-mapped base vertex to the other."""
        return self._curves()[0]

    @property
    def base_edge_curve_ends(self):
        """(E,2) the base vertices each curve of base_edge_curves() joins."""
        return self._curves()[1]

    @property
    def base_edge_curve_points(self):
        """All curve points, concatenated (the npz form of base_edge_curves())."""
        lines = self.base_edge_curves()
        return np.concatenate(lines) if lines else np.zeros((0, 3))

    @property
    def base_edge_curve_offsets(self):
        """(E+1,) where each curve starts in base_edge_curve_points."""
        return np.cumsum([0] + [len(l) for l in self.base_edge_curves()]).astype(np.int64)

    def _curves(self):
        if getattr(self, "_curve_cache", None) is None:
            self._curve_cache = self._inverse_map().base_edge_curves()
        return self._curve_cache

    @property
    def classification(self):
        """Edge classification (§2.4) and area-test (§3) figures: the count of
        each case, the deviation of equal-division cross points, and how often
        the area test agrees with exact location."""
        return self._inverse_map().classification()

    @property
    def patch_of_face(self):
        """(m,) the base face each original face belongs to, by its centroid."""
        if getattr(self, "_patch", None) is None:
            self._patch = self._inverse_map().patch_of_face()
        return self._patch

    def __repr__(self) -> str:
        return "<Parameterization: %d faces -> %d base faces, %d levels>" % (
            len(self.faces), len(self.base_faces), self.stats.get("num_levels", 0))

    def save(self, path) -> None:
        """Writes every array under its API name (the inverse direction too),
        plus the stats as JSON text."""
        import json

        arrays = {name: getattr(self, name) for name in _ARRAYS}
        for name in _DERIVED:
            arrays[name] = getattr(self, name)
        # Through an open file: numpy would add ".npz" to a name without it,
        # and load(path) would then not find what save(path) wrote.
        with open(path, "wb") as f:
            np.savez_compressed(f, stats=np.array(json.dumps(self.stats)), **arrays)


# Arrays that maps written by older versions lack: load() fills them in.
_FILLED_ON_LOAD = ("source_vertex", "source_face", "source_corner", "base_corners")


def load(path, threads=DEFAULTS["threads"]) -> Parameterization:
    """Reads a map written by Parameterization.save() or `--map-out`.
    threads: as parameterize()'s, for the inverse direction (0: every core)."""
    import json

    import zipfile

    what = "%s is not an EC-MAPS map (an .npz written by save() or --map-out)" % (path,)
    try:
        z = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as e:
        if isinstance(e, FileNotFoundError):
            raise
        raise ValueError("%s: %s" % (what, e)) from None
    if not isinstance(z, np.lib.npyio.NpzFile):
        raise ValueError(what + ": it holds one array")
    with z:
        missing = [name for name in ("stats",) + tuple(_ARRAYS) if name not in z and name not in _FILLED_ON_LOAD]
        if missing:
            raise ValueError("%s: it has no %s" % (what, ", ".join(missing)))
        arrays = {name: z[name] for name in _ARRAYS if name in z}
        stats = json.loads(str(z["stats"]))
    # Maps written before repair existed: their mesh is the input itself.
    arrays.setdefault("source_vertex", np.arange(len(arrays["vertices"])))
    arrays.setdefault("source_face", np.arange(len(arrays["faces"])))
    arrays.setdefault("source_corner", np.tile(np.arange(3), (len(arrays["faces"]), 1)))
    # Maps written before the corner rule: no sharp-turn corners (chain ends
    # are found from the constraint edges when remeshing).
    arrays.setdefault("base_corners", np.zeros(0, np.int32))
    return Parameterization(arrays, stats, threads)


_MAX_INT32 = 2**31 - 1
_MAX_INT62 = 2**62


def _whole(name, value, lo, hi, what=None):
    """value as an int, or a ValueError naming the argument: a string, a bool,
    None, NaN, infinity, a fraction (250.7 was cut to 250) or a number out of
    [lo, hi] (past the core's integers pybind11 printed every array).
    what: the allowed values in words (default "a whole number from lo to hi")."""
    value = _scalar(value)
    if (isinstance(value, bool) or not isinstance(value, numbers.Real) or not _isfinite(value)
            or int(value) != value or not lo <= value <= hi):
        raise ValueError("%s must be %s, got %r" % (name, what or "a whole number from %d to %d" % (lo, hi), value))
    return int(value)


def _finite(name, value, lo=0.0, hi=math.inf, what=None):
    """value as a float in [lo, hi], or a ValueError naming the argument.
    what: the allowed values in words (default "a finite number >= lo")."""
    value = _scalar(value)
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not (_isfinite(value) and lo <= value <= hi)):
        raise ValueError("%s must be %s, got %r" % (name, what or "a finite number >= %g" % lo, value))
    return float(value)


def _scalar(value):
    """A 0-d numpy array as its number (np.array(0.2) was a valid ratio)."""
    return value.item() if isinstance(value, np.ndarray) and value.ndim == 0 else value


def _isfinite(value):
    try:
        return math.isfinite(value)
    except OverflowError:  # an int past any float (10**400)
        return False


def _threads(threads):
    """The one check of a threads= argument (0: every core)."""
    return _whole("threads", threads, 0, _MAX_INT32, what="0 (every core) or a whole number up to %d" % _MAX_INT32)


def _array(value, error, message):
    """np.asarray(value), or error(message) for a ragged list (numpy's own
    words are about an "inhomogeneous shape")."""
    try:
        out = np.asarray(value)
    except ValueError:
        raise error(message) from None
    if out.dtype == object and out.ndim == 1 and any(isinstance(row, (list, tuple, np.ndarray)) for row in out):
        raise error(message)  # numpy before 1.24 makes an array of the rows instead
    return out


def _values(what, values, shape):
    """Values to carry onto a remesh as floats (complex128 when complex), or
    a ValueError naming what they are not (numpy read None as NaN, cast
    complex to real, and left a scalar to fail on len()).
    shape: the expected values in words."""
    values = _array(values, ValueError, "%s: expected %s, got rows of different lengths" % (what, shape))
    if values.ndim == 0:
        raise ValueError("%s: expected %s, an array, got %r" % (what, shape, values.item()))
    if not (np.issubdtype(values.dtype, np.number) or values.dtype == bool):
        raise ValueError("%s: expected real or complex numbers, got dtype %s" % (what, values.dtype))
    if np.iscomplexobj(values):
        return values.astype(np.complex128, copy=False)
    # Floats as they are (float32 weights stay half the size), the rest as float64.
    return values if np.issubdtype(values.dtype, np.floating) else values.astype(np.float64)


def _as_mesh_arrays(V, F):
    """Float64 (n,3) and int32 (m,3) C-contiguous views; copies only when the
    caller's arrays have another dtype or layout."""
    V = _array(V, InvalidMeshError, "bad vertex array: rows of different lengths")
    F = _array(F, InvalidMeshError, "bad face array: rows of different lengths")
    if V.ndim != 2 or V.shape[1] != 3:
        raise InvalidMeshError("bad vertex array: expected shape (n, 3), got %s" % (V.shape,))
    if F.ndim != 2 or F.shape[1] != 3:
        raise InvalidMeshError("bad face array: expected shape (m, 3) triangles, got %s" % (F.shape,))
    if not np.issubdtype(V.dtype, np.number) or np.issubdtype(V.dtype, np.complexfloating):
        raise InvalidMeshError("bad vertex array: expected real numbers, got dtype %s" % V.dtype)
    if F.size and not np.issubdtype(F.dtype, np.integer):
        if np.issubdtype(F.dtype, np.floating) and np.all(np.isfinite(F)) and np.all(F == np.round(F)):
            F = F.astype(np.int64)
        else:
            raise InvalidMeshError("bad face array: expected integer vertex indices, got dtype %s" % F.dtype)
    if F.size and F.dtype != np.int32:
        wide = F.astype(np.int64, copy=False)
        out = np.flatnonzero(((wide < 0) | (wide >= len(V))).any(axis=1))
        if len(out):
            first = ", ".join(str(i) for i in out[:5]) + (", ..." if len(out) > 5 else "")
            raise InvalidMeshError("out-of-range index: %d %s to missing vertices (first: %s)"
                                   % (len(out), "face refers" if len(out) == 1 else "faces refer", first))
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int32).reshape(-1, 3)
    return V, F


def _progress(progress):
    """The caller's progress(stage, fraction) as the core calls it: None or
    True goes on, False cancels; anything else is named, not a cast error."""
    if progress is None:
        return None
    if not callable(progress):
        raise TypeError("progress must be a function progress(stage, fraction) -> bool, got %s"
                        % type(progress).__name__)

    def call(stage, fraction):
        result = progress(stage, fraction)
        if result is None or isinstance(result, (bool, np.bool_)):
            return True if result is None else bool(result)
        raise TypeError("progress must return True to go on or False to cancel, got %r" % (result,))
    return call


def _feature_array(feature_edges):
    if feature_edges is None:
        return None
    E = np.asarray(feature_edges)
    if E.size == 0:
        return np.zeros((0, 2), dtype=np.int32)
    if E.ndim != 2 or E.shape[1] != 2 or not np.issubdtype(E.dtype, np.integer):
        raise InvalidMeshError("bad feature edges: expected (k, 2) vertex index pairs, got %s %s"
                               % (E.shape, E.dtype))
    # Checked in E's own type, before the cast to the core's int32 would wrap 2^32 + 1 to 1.
    out = np.flatnonzero(((E < 0) | (E > np.iinfo(np.int32).max)).any(axis=1))
    if len(out):
        raise InvalidMeshError("bad feature edges: %d name a vertex index out of range (first: (%d, %d))"
                               % (len(out), E[out[0], 0], E[out[0], 1]))
    return np.ascontiguousarray(E, dtype=np.int32)


class Repaired:
    """A mended copy of a mesh (repair()): vertices, faces, and for each of them
    the input vertex (source_vertex) and face (source_face) it comes from;
    report counts what each repair did."""

    def __init__(self, d):
        self.vertices, self.faces = d["vertices"], d["faces"]
        self.source_vertex, self.source_face = d["source_vertex"], d["source_face"]
        self.source_corner = d["source_corner"]
        self.report = d["report"]

    def __repr__(self) -> str:
        done = ", ".join("%s=%d" % kv for kv in self.report.items() if kv[1] and kv[0] != "components")
        return "<Repaired: %d vertices, %d faces; %s>" % (len(self.vertices), len(self.faces), done or "nothing to do")


def repair(V, F, tolerance=DEFAULTS["repair_tolerance"]) -> Repaired:
    """Mends what validation refuses, on a copy: merges vertices closer than
    tolerance x the bounding-box diagonal, drops degenerate and duplicate
    faces, splits non-manifold edges and vertices into manifold pieces, and
    orients each component consistently (closed ones outward). Out-of-range
    indices and NaN/Inf coordinates cannot be mended: InvalidMeshError."""
    if not (float(tolerance) >= 0):
        raise ValueError("tolerance must be non-negative, got %r" % (tolerance,))
    V, F = _as_mesh_arrays(V, F)
    return Repaired(_core.repair(V, F, float(tolerance)))


def defects(V, F) -> list:
    """Every defect of (V, F) that validation refuses, each class with all its
    offending elements: [{"name": "non-manifold edge", "elements": "edges",
    "indices": (k, 2) vertex pairs}, ...] ("faces" and "vertices" give (k,)
    indices). [] for a valid mesh. For showing a user what to fix."""
    V, F = _as_mesh_arrays(V, F)
    return _core.defects(V, F)


_mend = repair  # parameterize()'s own repair argument hides the function there


def _feature_edges_after_repair(E, r: Repaired):
    """Input-vertex feature pairs -> the repaired mesh's edges between copies of them."""
    if E is None or len(E) == 0:
        return E
    sv = r.source_vertex
    edges = np.concatenate([r.faces[:, [0, 1]], r.faces[:, [1, 2]], r.faces[:, [2, 0]]])
    key = lambda a, b: np.minimum(a, b).astype(np.int64) * (1 << 32) + np.maximum(a, b)  # noqa: E731
    wanted = np.isin(key(sv[edges[:, 0]], sv[edges[:, 1]]), key(E[:, 0], E[:, 1]))
    return np.ascontiguousarray(np.unique(np.sort(edges[wanted], axis=1), axis=0), dtype=np.int32)


def parameterize(V, F, feature_edges=None, feature_angle=DEFAULTS["feature_angle"], target_faces=None, ratio=None,
                 scheme=DEFAULTS["scheme"], shape_weight=DEFAULTS["shape_weight"],
                 constraint_weight=DEFAULTS["constraint_weight"], max_normal_turn=DEFAULTS["max_normal_turn"],
                 progress=None, debug_checks=False, repair=False, repair_tolerance=DEFAULTS["repair_tolerance"],
                 max_valence=DEFAULTS["max_valence"], corner_angle=DEFAULTS["corner_angle"],
                 relax=None, threads=DEFAULTS["threads"],
                 boundary_deviation=DEFAULTS["boundary_deviation"]) -> Parameterization:
    """Builds the base domain of (V, F) by edge collapse and maps every original
    vertex onto it.

    V: (n, 3) coordinates; F: (m, 3) vertex indices of triangles.
    feature_edges: (k, 2) vertex pairs kept as feature lines (Blender seams);
    feature_angle: degrees; edges whose face normals differ by more are
    features (None, the default: off).
    corner_angle: degrees (default DEFAULTS["corner_angle"], 80); where a
    feature chain or a boundary turns by more, the vertex is a corner the base
    keeps (None: off, only where chains meet or end).
    boundary_deviation: a boundary vertex stays while the boundary without it
    would pass farther from it than this share of the target's base edge
    length (default DEFAULTS["boundary_deviation"], 0.12; 0: off), so that the
    base, and its remeshes, follow a ragged boundary.
    relax: passes that move interior base vertices within their z^a charts
    where that gives their triangles a larger smallest angle, the map carried
    along (0: the base as the collapses left it). Default (None):
    DEFAULTS["relax"][scheme], 3 with edge_collapse, 0 with vertex_removal (the
    baseline stays MAPS's own: every base vertex an original vertex).
    target_faces or ratio (a fraction of len(F); default DEFAULTS["ratio"],
    0.01): the base size.
    scheme: "edge_collapse" (the paper) or "vertex_removal" (the MAPS/GSP
    baseline: remove a vertex, rate every triangulation of its hole up to
    max_valence, greedy ears above), in the same framework, for comparison.
    threads: threads for the collapse hierarchy, the exact fold check and,
    when first needed, the inverse direction (remesh, to_surface, transfer;
    0, the default: every core); the base, the map and every remesh are the
    same for any number.
    progress(stage, fraction) -> bool: called from time to time; False cancels.
    repair: mend the input first (see repair(); off by default); the result's
    vertices/faces are then the mended mesh, source_vertex/source_face lead
    back to the input, and stats["repair"] counts what was done.
    The native work releases the GIL and does not copy float64/int32 inputs.
    Raises InvalidMeshError (a ValueError) naming any defect of the input.
    """
    if scheme not in ("edge_collapse", "vertex_removal"):
        raise ValueError("unknown scheme %r: 'edge_collapse' or 'vertex_removal'" % (scheme,))
    if target_faces is not None and ratio is not None:
        raise ValueError("give target_faces or ratio, not both")
    if ratio is not None:
        ratio = _finite("ratio", ratio)
    if target_faces is not None:
        target_faces = _whole("target_faces", target_faces, 0, _MAX_INT62)
    if relax is not None:
        relax = _whole("relax", relax, 0, _MAX_INT32)
    max_valence = _whole("max_valence", max_valence, 3, _MAX_INT32)
    V, F = _as_mesh_arrays(V, F)
    E = _feature_array(feature_edges)
    mended = None
    if repair:
        if E is not None and len(E) and (E.min() < 0 or E.max() >= len(V)):
            raise InvalidMeshError("bad feature edges: vertex index out of range")
        mended = _mend(V, F, repair_tolerance)
        if not len(mended.faces):  # validation would call the mended mesh empty, not the user's
            raise InvalidMeshError("repair left no faces: at repair_tolerance %g (x the bounding-box diagonal) "
                                   "every face was merged away; use a smaller tolerance" % float(repair_tolerance))
        V, F, E = mended.vertices, mended.faces, _feature_edges_after_repair(E, mended)
    for name, angle in (("feature_angle", feature_angle), ("corner_angle", corner_angle)):
        if angle is not None:
            # Past 180 no two normals (or chain directions) differ: "off" in disguise.
            _finite(name, angle, hi=180.0, what="a number from 0 to 180 (degrees), or None for off")
    out = _core.parameterize(
        V, F, feature_edges=E,
        feature_angle=None if feature_angle is None else float(feature_angle),
        target_faces=-1 if target_faces is None else int(target_faces),
        ratio=DEFAULTS["ratio"] if ratio is None else float(ratio),
        shape_weight=float(shape_weight), constraint_weight=float(constraint_weight),
        max_normal_turn=float(max_normal_turn), debug_checks=bool(debug_checks), progress=_progress(progress),
        scheme=scheme, max_valence=int(max_valence),
        corner_angle=None if corner_angle is None else float(corner_angle),
        relax_passes=None if relax is None else int(relax), threads=_threads(threads),
        boundary_deviation=float(boundary_deviation))
    stats = out.pop("stats")
    out["vertices"], out["faces"] = V, F
    if mended is not None:
        stats["repair"] = dict(mended.report)
        out["source_vertex"], out["source_face"] = mended.source_vertex, mended.source_face
        out["source_corner"] = mended.source_corner
    else:
        out["source_vertex"], out["source_face"] = np.arange(len(V)), np.arange(len(F))
        out["source_corner"] = np.tile(np.arange(3, dtype=np.int32), (len(F), 1))
    return Parameterization(out, stats, threads)


class Remesh:
    """A remesh with subdivision connectivity (paper §4).

    vertices, faces: the mesh. vertex_face, vertex_bary: the parameter point
    (base face, barycentric) each vertex came from (-1 for the vertices that
    Loop refinement adds); a vertex that the mending moved off a base edge
    names the face beside the edge it moved into, so a face's corners may lie
    in the base face next to its own. crease_edges, corner_vertices: what loop smoothing
    kept sharp. levels, smooth, smooth_levels: how it was made. folds: the
    remesh's faces turned against the original surface before mending
    (folded_before) and after (folded_after, after the fit too), the moves
    kept (vertices_moved), the moves that widened thin faces first
    (vertices_widened, 0 with widen=False), and the moves that brought the plain remesh's
    farthest faces nearer the original (vertices_fitted, 0 with "limit",
    "refine" or fit=False); with smooth="limit" the faces are the limit's, before
    and after its own mending (which follows that of the remesh on the
    surface; the moves are both's); with "refine", the refined limit's, the
    same way; None with untangle=False. control: with smooth="refine", the
    remesh on the surface that was refined (as mended for the refined limit;
    with fit, its points fitted as above are the refined control points),
    a Remesh with parameter points, whose face f has the refined faces
    f * 4**smooth_levels onwards as its children (None otherwise)."""

    def __init__(self, vertices, faces, vertex_face, vertex_bary, crease_edges, corner_vertices, levels, smooth,
                 smooth_levels):
        self.vertices, self.faces = vertices, faces
        self.vertex_face, self.vertex_bary = vertex_face, vertex_bary
        self.crease_edges, self.corner_vertices = crease_edges, corner_vertices
        self.levels, self.smooth, self.smooth_levels = levels, smooth, smooth_levels
        self.folds = None  # remesh() sets it (None when made with untangle=False)
        self.control = None  # remesh() sets it with smooth="refine"

    def __repr__(self) -> str:
        return "<Remesh: %d vertices, %d faces, %d levels, smooth=%s>" % (
            len(self.vertices), len(self.faces), self.levels, self.smooth)


def remesh(p: Parameterization, levels=DEFAULTS["levels"], smooth=DEFAULTS["smooth"],
           smooth_levels=DEFAULTS["smooth_levels"], progress=None, untangle=DEFAULTS["untangle"],
           fit=DEFAULTS["fit"], widen=DEFAULTS["widen"]) -> Remesh:
    """k levels of 1:4 splitting of the base domain, every vertex on the original
    surface (smooth="none"); or moved to its Loop limit position (smooth="limit",
    same connectivity); or refined smooth_levels more Loop levels and taken to
    the limit (smooth="refine"). Base edges that carry features or boundaries
    stay sharp (OpenSubdiv creases of sharpness 10, boundaries EDGE_ONLY).
    progress(stage, fraction) -> bool: as in parameterize(), while the inverse
    map is built (the first time it is needed) and while the remesh is laid
    out and mended (stage "remesh"); False cancels (CancelledError).
    untangle: where a face of the remesh on the surface turns against the
    original surface (its normal against that of the original triangle
    closest to its centroid), its vertices' parameter points are moved a
    little (within their base face, along their base edge, or off a base
    edge that carries no feature or boundary into a face beside it, whose
    point the vertex then is; base vertices stay) until it does not, if
    they can be; every vertex stays on the
    surface. With smooth="limit" the limit's faces are then mended the same
    way (moving the vertices on the surface moves the limit points around
    them), and with "refine" the refined limit's faces (moving the control
    vertices). False keeps every vertex at its lattice point.
    fit: with untangle, the plain remesh (smooth="none") is then fitted: the
    vertices of the faces farthest from the original, or with the original
    farthest from them (across its creases and sharp bends), move the same
    ways to where those faces and the original come nearest, folding
    nothing and keeping every angle at least 20 degrees (or what it was).
    False leaves the mended remesh as it is. With smooth="limit" or "refine"
    fit is the control points': the Loop limit of points on the surface
    shrinks away from it where it curves, so the control points are taken one
    step back by what their limit misses (C = S + (S - L S), L the limit of
    the control mesh), and the limit passes near the surface at them (the
    lattice's small unevenness is still mostly smoothed); False gives the
    Loop limit of the points on the surface themselves.
    widen: with untangle, first the faces with an angle under 20 degrees are
    widened: their vertices move the same ways to where their faces'
    smallest angle is largest, folding nothing and bringing no face farther
    from the original than half the remesh's largest distance (or its own).
    A base face with a very small or very large angle gives all its remesh
    faces that shape; this spreads them. What is widened is what is returned
    (with smooth="limit" the limit, with "refine" the control mesh). False
    leaves the lattice's shapes as they are.
    The counts are in Remesh.folds."""
    _is_map(p, "remesh")
    if not isinstance(untangle, (bool, np.bool_)):
        raise ValueError("untangle must be True or False, got %r" % (untangle,))
    if not isinstance(fit, (bool, np.bool_)):
        raise ValueError("fit must be True or False, got %r" % (fit,))
    if not isinstance(widen, (bool, np.bool_)):
        raise ValueError("widen must be True or False, got %r" % (widen,))
    if smooth not in ("none", "limit", "refine"):
        raise ValueError("smooth must be 'none', 'limit' or 'refine', got %r" % (smooth,))
    levels = _whole("levels", levels, 0, DEFAULTS["max_levels"])
    if smooth == "refine":  # read only there (any value is fine otherwise, as before)
        smooth_levels = _whole("smooth_levels", smooth_levels, 1, DEFAULTS["max_smooth_levels"])
    # Chain vertices of the base that turn sharply (corner_angle) have two
    # crease edges like any chain vertex; OpenSubdiv must know they are corners.
    base_corners = np.asarray(p.base_corners, dtype=np.int64).tolist()
    # With Loop limit the core takes the remesh to its limit, with Loop refine
    # to the limit of its refinement, and mends that limit's folds too
    # (untangle.h).
    refine_levels = smooth_levels if smooth == "refine" else 0
    d = p._inverse_map(progress).remesh(levels, np.ascontiguousarray(p.base_constraint_edges, dtype=np.int32).reshape(-1, 2),
                                        bool(untangle), _progress(progress), smooth != "none", base_corners,
                                        refine_levels, bool(fit), bool(widen))
    V, F = d["vertices"], d["faces"]
    vf, vb = d["vertex_face"], d["vertex_bary"]  # -1 and 0 with refine: new vertices have no parameter point
    creases, corners = d["crease_edges"], d["corner_vertices"]  # the chain ends and base_corners
    folds = d["folds"] if untangle else None
    r = Remesh(V, F, vf, vb, creases, corners, levels, smooth, smooth_levels if smooth == "refine" else 0)
    r.folds = folds
    r.made_from = _map_identity(p)  # transfer() refuses a remesh of another map
    if smooth == "refine":
        c = d["control"]
        r.control = Remesh(c["vertices"], c["faces"], c["vertex_face"], c["vertex_bary"], creases, corners, levels,
                           "none", 0)
        r.control.made_from = r.made_from
    return r


def _same_map(p: Parameterization, r: Remesh, what):
    """r must be a remesh of p's base (its parameter points are p's base faces)."""
    _is_map(p, what)
    if not isinstance(r, Remesh):
        raise TypeError("%s: expected a Remesh (from remesh()), got %s" % (what, type(r).__name__))
    made_from = getattr(r, "made_from", None)
    if made_from is not None and made_from != _map_identity(p):
        if made_from[:3] != _map_identity(p)[:3]:
            raise ValueError("%s: this remesh was made from another parameterization (%d original and %d base faces, "
                             "not %d and %d)" % (what, made_from[1], made_from[2], len(p.faces), len(p.base_faces)))
        raise ValueError("%s: this remesh was made from another parameterization (another base of as many faces)"
                         % what)
    if len(r.vertex_face) and np.asarray(r.vertex_face).max() >= len(p.base_faces):
        raise ValueError("%s: this remesh was made from another parameterization" % what)


def _is_map(p, what):
    if not isinstance(p, Parameterization):
        raise TypeError("%s: expected a Parameterization (from parameterize() or load()), got %s"
                        % (what, type(p).__name__))


def _map_identity(p: Parameterization):
    """Sizes, and a digest of the base and the map onto it: two maps of one
    mesh with as many base faces differ there (a saved and loaded map does not)."""
    if getattr(p, "_identity", None) is None:
        import hashlib

        h = hashlib.blake2b(digest_size=16)
        for a in (p.base_vertices, p.base_faces, p.vertex_face, p.vertex_bary):
            h.update(np.ascontiguousarray(a).tobytes())
        p._identity = (len(p.vertices), len(p.faces), len(p.base_faces), h.hexdigest())
    return p._identity


def transfer_corners(p: Parameterization, r: Remesh, corner_values):
    """Carries per-corner values of the original faces (shape (m, 3, ...): UVs
    with their seams, split normals) onto the remesh's face corners, shape
    (len(r.faces), 3, ...). Each remesh corner reads the original triangle on
    its own face's side of a seam (its point nudged towards the face's centre),
    evaluated at the corner's exact surface point, so a face never mixes two
    sides of a seam it does not cross. A face across a break of the values
    that is no seam (a UV island's border not marked) takes its centre's side
    of it for all the values passed together: pass maps that break in
    different places (two UV maps) in separate calls. After repair=True the original is the
    mended mesh: pass values[p.source_face[:, None], p.source_corner] (a mend
    that keeps the face count still reorders corners)."""
    _same_map(p, r, "transfer_corners")
    corner_values = _values("transfer_corners", corner_values, "(%d, 3, ...) values" % len(p.faces))
    if corner_values.shape[:2] != (len(p.faces), 3):
        raise ValueError("transfer_corners: expected (%d, 3, ...) values, one per original face corner, got %s"
                         % (len(p.faces), corner_values.shape))
    _with_points(r, "transfer_corners")
    g, bary = _corner_bary(p, r)
    of, lam = _corner_points(p, r, g, bary)
    X = np.einsum("ki,kij->kj", lam, p.vertices[p.faces[of]])  # the corners' surface points
    vals = np.einsum("ki,ki...->k...", lam, corner_values[of])
    _one_side(p, g, bary, X, of, corner_values, vals)
    return vals.reshape((len(r.faces), 3) + corner_values.shape[2:])


def _corner_bary(p, r):
    """(g, bary): each remesh face's base face, and its corners' parameter
    points in it ((k, 3, 3), in g's corner order). A corner that the remesh
    moved off a base edge of g into the face across it (untangle) lies
    outside g: its barycentrics in g, with g and that face unfolded into one
    plane, have a negative weight (or two); _in_base() takes such points
    back."""
    per_base = 4 ** r.levels  # remesh() emits each base face's 4^levels faces in turn
    g = np.arange(len(r.faces)) // per_base
    BF = p.base_faces
    v = r.faces  # (k, 3)
    f = r.vertex_face[v]  # (k, 3): each corner's own base face
    # Each base corner of f as barycentrics of g: a shared vertex by id, the
    # apex of the face across an edge of g by the unfolding.
    ids = BF[f]  # (k, 3 corners, 3)
    M = (BF[g][:, None, None, :] == ids[:, :, :, None]).astype(np.float64)  # (k, corner, f's corner, g's corner)
    w = r.vertex_bary[v]  # (k, 3, 3)
    # Weight on a base vertex outside g: moved into the face across an edge.
    out = np.flatnonzero(((M.sum(axis=3) == 0) & (w > 0)).any(axis=2).ravel())
    if len(out):
        M.reshape(-1, 3, 3)[out] = _unfolded(p, np.repeat(g, 3)[out], f.ravel()[out])
    return g, np.einsum("kcj,kcji->kci", w, M)


def _unfolded(p, g, f):
    """(n, 3, 3): the corners of base faces f[i] as barycentrics of base faces
    g[i], each f[i] across an edge of g[i], the two laid out in one plane
    (the edge kept, f's apex on the far side at its distances in space)."""
    BV, BF = p.base_vertices, p.base_faces
    G, Fc = BF[g], BF[f]
    P = BV[G]  # (n, 3, 3)
    # g in the plane: corner 0 at the origin, corner 1 on the x axis.
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    l1 = np.linalg.norm(e1, axis=1)
    x2 = np.einsum("ij,ij->i", e1, e2) / l1
    y2 = np.sqrt(np.maximum(np.einsum("ij,ij->i", e2, e2) - x2 ** 2, 0.0))
    Q = np.zeros((len(g), 3, 2))
    Q[:, 1, 0], Q[:, 2, 0], Q[:, 2, 1] = l1, x2, y2
    M = (G[:, None, :] == Fc[:, :, None]).astype(np.float64)  # (n, f's corner, g's corner)
    for i in range(len(g)):
        apex = int(np.flatnonzero(M[i].sum(axis=1) == 0)[0])  # f's corner not in g
        shared = [int(np.flatnonzero(M[i, c])[0]) for c in range(3) if c != apex]  # their corners of g
        a, b = Q[i, shared[0]], Q[i, shared[1]]
        opposite = Q[i, 3 - shared[0] - shared[1]]
        x = BV[Fc[i, apex]]
        da, db = np.linalg.norm(x - BV[G[i, shared[0]]]), np.linalg.norm(x - BV[G[i, shared[1]]])
        ab = b - a
        L = np.linalg.norm(ab)
        t = (da ** 2 - db ** 2 + L ** 2) / (2 * L)
        h = np.sqrt(max(da ** 2 - t ** 2, 0.0))
        normal = np.array([-ab[1], ab[0]]) / L
        if np.dot(opposite - a, normal) > 0:
            normal = -normal  # the apex on the other side of the edge from g
        z = a + t * ab / L + h * normal
        # z's barycentrics in g's layout.
        T = np.array([[Q[i, 1, 0] - Q[i, 0, 0], Q[i, 2, 0] - Q[i, 0, 0]], [Q[i, 1, 1] - Q[i, 0, 1], Q[i, 2, 1] - Q[i, 0, 1]]])
        w12 = np.linalg.solve(T, z - Q[i, 0])
        M[i, apex] = [1 - w12.sum(), w12[0], w12[1]]
    return M


def _in_base(p, g, q):
    """Points given as barycentrics q ((n, 3), summing to 1) of base faces g,
    possibly outside g across its edges (_corner_bary): (base face,
    barycentrics >= 0) where they lie. A point outside g is read in the face
    across an edge where its weight is negative, unfolded onto g: the one
    where it lies, or (past every such face: no remesh point goes that far)
    the nearest of them and of g, the point taken to its nearest point there.
    Two weights can be negative: where g's and the next face's angles at a
    corner sum past pi, part of that face lies beyond g's other edge too."""
    g = np.asarray(g).copy()
    q = np.array(q, dtype=np.float64)
    past = q.min(axis=1) < 0
    if not past.any():
        return g, q
    BF = p.base_faces
    across = _across_edges(p)
    for i in np.flatnonzero(past):
        best_face, best_w = g[i], q[i]
        for k in np.flatnonzero(q[i] < 0):
            h = across.get(_edge_key(BF[g[i], (k + 1) % 3], BF[g[i], (k + 2) % 3], g[i]), -1)
            if h < 0:
                continue  # a boundary edge
            M = _unfolded(p, np.array([g[i]]), np.array([h]))[0]  # h's corners in g
            w = np.linalg.solve(M.T, q[i])
            if w.min() > best_w.min():
                best_face, best_w = h, w
        w = np.maximum(best_w, 0.0)  # round-off at an edge, or the nearest point
        g[i], q[i] = best_face, w / w.sum()
    return g, q


def _edge_key(a, b, face):
    return (min(int(a), int(b)), max(int(a), int(b)), int(face))


def _across_edges(p):
    """{(a, b, f): the other base face with edge (a, b)}, made once per map."""
    key = _map_identity(p)
    cached = getattr(p, "_across", None)
    if cached is not None and cached[0] == key:
        return cached[1]
    BF = p.base_faces
    faces_of = {}
    for f, t in enumerate(BF.tolist()):
        for k in range(3):
            faces_of.setdefault((min(t[k], t[(k + 1) % 3]), max(t[k], t[(k + 1) % 3])), []).append(f)
    out = {}
    for (a, b), fs in faces_of.items():
        if len(fs) == 2:
            out[(a, b, fs[0])], out[(a, b, fs[1])] = fs[1], fs[0]
    p._across = (key, out)
    return out


def _corner_points(p, r, g, bary):
    """(of, lam): the original triangle each remesh corner reads, on its
    face's side of a seam, and the corner's surface point's barycentrics in
    it ((3k,), (3k, 3)). Found once per remesh and map (transfer_corners() is
    called once per UV map); read only."""
    key = _map_identity(p)
    if getattr(r, "_corners", None) is not None and r._corners[0] == key:
        return r._corners[1:]
    centre = bary.mean(axis=1, keepdims=True)
    nudged = bary + 1e-3 * (centre - bary)
    faces = np.repeat(g, 3)
    of, _ = p.locate_on_surface(*_in_base(p, faces, nudged.reshape(-1, 3)))
    # The corner itself at its own parameter point (it may lie outside g).
    exact_face, exact_bary = p.locate_on_surface(r.vertex_face[r.faces].ravel(), r.vertex_bary[r.faces].reshape(-1, 3))
    X = np.einsum("ki,kij->kj", exact_bary, p.vertices[p.faces[exact_face]])  # the corners' surface points
    T = p.vertices[p.faces[of]]  # (k*3, 3, 3)
    # X's barycentrics in that triangle's plane (X lies on it, or on its edge at a seam).
    lam = _plane_bary(T, X)
    # Where the nudge crossed into a triangle that does not hold X (the map is
    # not continuous everywhere: X outside it, or off its plane), the corner's
    # own triangle answers instead.
    # (The inverse map may put a point of a seam a hair, ~1e-6, to its other
    # side: X just outside the nudged triangle still counts as on it.)
    off = np.linalg.norm(np.einsum("ki,kij->kj", lam, T) - X, axis=1)
    e1, e2 = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    longer = np.maximum(np.einsum("ij,ij->i", e1, e1), np.einsum("ij,ij->i", e2, e2))
    own = (lam.min(axis=1) < -1e-5) | (off > 1e-5 * np.sqrt(longer))
    of = np.where(own, exact_face, of)
    lam[own] = exact_bary[own]
    r._corners = (key, of, lam)
    return of, lam


# Samples on the way from a remesh face's centre to each corner, for telling a
# discontinuity of the values crossed on the way (_one_side): two per shortest
# original edge at either end, so that triangles met one after the other share
# a vertex, at least _SIDE_SAMPLES and at most _MAX_SIDE_SAMPLES.
_SIDE_SAMPLES = 8
_MAX_SIDE_SAMPLES = 512


def _plane_bary(T, X):
    """Barycentrics of X in the plane of triangles T ((k, 3, 3)): outside the triangle when X is."""
    e1, e2, d = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0], X - T[:, 0]
    dot = lambda a, b: np.einsum("ij,ij->i", a, b)  # noqa: E731  (far faster than (a * b).sum(1))
    d00, d01, d11, d20, d21 = dot(e1, e1), dot(e1, e2), dot(e2, e2), dot(d, e1), dot(d, e2)
    den = d00 * d11 - d01 * d01
    den[~(den > 0)] = 1.0
    out = np.empty((len(T), 3))
    out[:, 1] = (d11 * d20 - d01 * d21) / den
    out[:, 2] = (d00 * d21 - d01 * d20) / den
    out[:, 0] = 1 - out[:, 1] - out[:, 2]
    return out


def _broken_triangles(F, values):
    """(m,) bool: the original triangles with a corner at a vertex where the
    corner values differ between its faces (a UV island's border runs there)."""
    flat = values.reshape(len(F) * 3, -1)
    order = np.argsort(F.ravel(), kind="stable")
    ids, sorted_values = F.ravel()[order], flat[order]
    scale = 1e-9 * (1.0 + np.abs(flat).max()) if flat.size else 0.0
    differ = (ids[1:] == ids[:-1]) & (np.abs(sorted_values[1:] - sorted_values[:-1]).max(axis=1) > scale)
    broken = np.zeros(F.max() + 1 if F.size else 0, dtype=bool)
    broken[ids[1:][differ]] = True
    return broken[F].any(axis=1), scale


def _jumps(F, values, s, t, scale):
    """(k,) bool: original triangles s and t share a vertex at which their corner values differ."""
    flat = values.reshape(len(values), 3, -1)
    jump = np.zeros(len(s), dtype=bool)
    for a in range(3):
        for b in range(3):
            same = np.flatnonzero((F[s, a] == F[t, b]) & (s != t))
            if len(same):
                jump[same[np.abs(flat[s[same], a] - flat[t[same], b]).max(axis=1) > scale]] = True
    return jump


def _one_side(p, g, bary, X, of, corner_values, vals):
    """A remesh face across a discontinuity of the values that is no feature
    (a UV island's border not marked as a seam) would stretch over both sides,
    wrapping its texture; its corners beyond the discontinuity read the
    values of the triangle on the centre's side instead, extended to them.
    A discontinuity is found where the original triangles met on the way from
    the face's centre to a corner share a vertex with different values there."""
    F = p.faces
    if corner_values.size == 0:
        return  # no values to break
    broken, scale = _broken_triangles(F, corner_values)
    if not broken.any():
        return  # the values are continuous everywhere
    k = len(g)
    # Only faces with a corner in a triangle by a break, or whose corners lie
    # apart (a break may run between them), can cross one.
    corner_tri = of.reshape(k, 3)
    spans = (corner_tri != corner_tri[:, :1]).any(axis=1)
    faces = np.flatnonzero(spans & (broken[corner_tri].any(axis=1) | _apart(F, corner_tri)))
    if not len(faces):
        return
    centre = bary[faces].mean(axis=1)
    start, start_bary = p.locate_on_surface(*_in_base(p, g[faces], centre))
    corners = (3 * faces[:, None] + np.arange(3)).ravel()  # indices into of, X and vals
    last = np.repeat(start, 3)  # per corner: the last triangle on the centre's side
    cut = np.zeros(len(corners), dtype=bool)
    # A corner in the centre's triangle or in one beside it: checked directly.
    tri = of[corners]
    near = (tri == last) | (F[tri][:, :, None] == F[last][:, None, :]).any(axis=(1, 2))
    direct = np.flatnonzero(near & broken[tri] & broken[last])
    cut[direct] = _jumps(F, corner_values, last[direct], tri[direct], scale)
    # The others: walk from the centre to the corner through samples of the way.
    far = np.flatnonzero(~near)
    if len(far):
        face, corner = far // 3, far % 3
        steps = _side_steps(p, start[face], start_bary[face], tri[far], X[corners[far]])
        for step in range(1, int(steps.max()) + 1):
            live = np.flatnonzero((step <= steps) & ~cut[far])  # far corners still walking
            if not len(live):
                break
            ends = step == steps[live]
            t = (step / steps[live])[:, None]
            at = centre[face[live]] + t * (bary[faces[face[live]], corner[live]] - centre[face[live]])
            on = tri[far[live]].copy()
            if (~ends).any():
                on[~ends] = p.locate_on_surface(*_in_base(p, g[faces[face[live[~ends]]]], at[~ends]))[0]
            walking = far[live]
            jump = _jumps(F, corner_values, last[walking], on, scale)
            cut[walking[jump]] = True
            last[walking[~jump]] = on[~jump]
    if not cut.any():
        return
    at = corners[cut]
    lam = _plane_bary(p.vertices[F[last[cut]]], X[at])
    vals[at] = np.einsum("ki,ki...->k...", lam, corner_values[last[cut]])


def _side_steps(p, start, start_bary, tri, X):
    """(k,) samples for each walk from a centre (in original triangle `start`
    at `start_bary`) to a corner X (in triangle `tri`): two per shortest edge
    of the two triangles along the straight distance, within the bounds."""
    V, F = p.vertices, p.faces
    centre = np.einsum("ki,kij->kj", start_bary, V[F[start]])

    def shortest(t):
        T = V[F[t]]
        return np.linalg.norm(T - np.roll(T, 1, axis=1), axis=2).min(axis=1)

    h = np.minimum(shortest(start), shortest(tri))
    length = np.linalg.norm(X - centre, axis=1)
    want = np.ceil(2 * length / np.where(h > 0, h, np.inf))
    return np.clip(want, _SIDE_SAMPLES, _MAX_SIDE_SAMPLES).astype(np.int64)


def _apart(F, corner_tri):
    """(k,) bool: some two of a face's corner triangles share no vertex."""
    apart = np.zeros(len(corner_tri), dtype=bool)
    for a, b in ((0, 1), (1, 2), (0, 2)):
        s, t = corner_tri[:, a], corner_tri[:, b]
        apart |= (s != t) & ~(F[s][:, :, None] == F[t][:, None, :]).any(axis=(1, 2))
    return apart


def transfer(p: Parameterization, r: Remesh, values, interpolate=True):
    """Carries any per-original-vertex array (UVs, colours, weights; shape (n, ...))
    onto the remesh vertices, by barycentric interpolation at each vertex's
    parameter point on the original surface; interpolate=False picks the
    value of the nearest corner of the original triangle there instead
    (labels, ids, flags: any dtype, kept). After repair=True the original
    is the mended mesh: pass values[p.source_vertex]."""
    _same_map(p, r, "transfer")
    if not isinstance(interpolate, (bool, np.bool_)):
        raise ValueError("transfer: interpolate must be True or False, got %r" % (interpolate,))
    if not interpolate:
        picked = _array(values, ValueError, "transfer: expected one value per original vertex (%d), got rows of "
                        "different lengths" % len(p.vertices))
        if picked.ndim == 0 or len(picked) != len(p.vertices):
            raise ValueError("transfer: expected one value per original vertex (%d), got %s"
                             % (len(p.vertices), picked.shape))
        of, ob = _remesh_points(p, r, "transfer")
        return picked[p.faces[of, ob.argmax(axis=1)]]
    values = _values("transfer", values, "one value per original vertex (%d)" % len(p.vertices))
    if len(values) != len(p.vertices):
        raise ValueError("transfer: expected one value per original vertex (%d), got %d%s"
                         % (len(p.vertices), len(values), "; the map is of the mended mesh: pass your "
                            "values[p.source_vertex]" if "repair" in p.stats else ""))
    of, ob = _remesh_points(p, r, "transfer")
    tri = p.faces[of]
    flat = values.reshape(len(values), -1)
    out = np.empty((len(of), flat.shape[1]), dtype=np.result_type(ob, flat))
    for c in range(0, flat.shape[1], _COLUMNS):  # (k, 3, columns) at a time: 80 vertex groups stay small
        out[:, c:c + _COLUMNS] = np.einsum("ki,kij->kj", ob, flat[:, c:c + _COLUMNS][tri])
    return out.reshape((len(of),) + values.shape[1:])


_COLUMNS = 16


def _with_points(r, what):
    """A ValueError unless every vertex of remesh r has a parameter point."""
    if (np.asarray(r.vertex_face) < 0).any():
        raise ValueError("%s: this remesh has vertices without parameter points (smooth='refine')" % what)


def _remesh_points(p, r, what):
    """Each remesh vertex's point of the original (face, barycentrics), found
    once per remesh and map (transfer() is called once per attribute)."""
    _with_points(r, what)
    key = _map_identity(p)
    if getattr(r, "_located", None) is None or r._located[0] != key:
        r._located = (key,) + tuple(p.locate_on_surface(r.vertex_face, r.vertex_bary))
    return r._located[1:]

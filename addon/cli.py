"""python3 -m ecmaps: build a base domain and its map from a mesh file.

Exit codes: 0 success, 2 bad input (one line, no traceback), 1 internal error.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time

import numpy as np

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2


class BadInput(Exception):
    """Anything wrong with what the user gave us: files, arguments, the mesh."""


# The defect classes that --repair mends (the start of their messages).
REPAIRABLE = ("degenerate face", "duplicate face", "non-manifold edge", "non-manifold vertex",
              "inconsistent orientation")


OFF = "off"  # the command line's one spelling of an option that is off (None in the API)


def _angle(text):
    """DEG, or `off` (the range is the API's to refuse, in its one line)."""
    if text.strip().lower() == OFF:
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("expected degrees or '%s', got %r" % (OFF, text)) from None
    return value


def _shown(value):
    return OFF if value is None else "%g" % value


def _parser(defaults=None):
    """The argument parser; its defaults come from api.DEFAULTS (the native
    options struct), or are left unset when the compiled core cannot load."""
    d = defaults or {}
    p = argparse.ArgumentParser(
        prog="python3 -m ecmaps",
        description="EC-MAPS: parameterize a triangle mesh over an edge-collapse base domain.")
    p.add_argument("input", help="mesh file: .off, .obj or .ply (polygons are triangulated in their plane)")
    size = p.add_mutually_exclusive_group(required=True)
    size.add_argument("--faces", type=int, metavar="N", help="base face count to reach")
    size.add_argument("--ratio", type=float, metavar="R", help="base face count as R x the input's faces")
    p.add_argument("--features", metavar="EDGES.txt",
                   help="feature edges, one per line as two 0-based vertex indices")
    p.add_argument("--feature-angle", type=_angle, default=d.get("feature_angle"), metavar="DEG",
                   help="edges whose face normals differ by more than DEG degrees are features (default %s)"
                        % _shown(d.get("feature_angle")))
    p.add_argument("--corner-angle", type=_angle, default=d.get("corner_angle"), metavar="DEG",
                   help="a feature chain or boundary turning by more than DEG degrees at a vertex keeps that vertex "
                        "as a base corner (default %s; off: only where chains meet or end)"
                        % _shown(d.get("corner_angle")))
    relax = d.get("relax", {})
    p.add_argument("--relax", type=int, metavar="N",
                   help="passes that move base vertices within their charts for better-shaped base triangles "
                        "(default %s with edge_collapse, %s with vertex_removal)"
                        % (relax.get("edge_collapse"), relax.get("vertex_removal")))
    p.add_argument("--shape-weight", type=float, default=d.get("shape_weight"),
                   help="weight of the triangle-shape term (default %s)" % d.get("shape_weight"))
    p.add_argument("--threads", type=int, metavar="N", default=d.get("threads"),
                   help="threads for the collapse hierarchy, the fold check and the remesh's inverse map "
                        "(default %(default)s: every core); "
                        "the result is the same for any number")
    p.add_argument("--scheme", choices=("edge_collapse", "vertex_removal"), default=d.get("scheme"),
                   help="edge_collapse (the paper) or vertex_removal (the MAPS baseline, for comparison); "
                        "default %s" % d.get("scheme"))
    p.add_argument("--base-out", metavar="F.obj", help="write the base domain (.obj, .ply or .off)")
    p.add_argument("--map-out", metavar="F.npz", help="write the map (numpy .npz, the API's array names)")
    p.add_argument("--levels", type=int, default=d.get("levels"), metavar="K",
                   help="remesh: K levels of 1:4 splitting (default %s)" % d.get("levels"))
    p.add_argument("--smooth", choices=("none", "limit", "refine"), default=d.get("smooth"),
                   help="remesh: plain (on the surface), Loop limit positions, or R more Loop levels")
    p.add_argument("--smooth-levels", type=int, default=d.get("smooth_levels"), metavar="R",
                   help="remesh: Loop levels for --smooth refine (default %s)" % d.get("smooth_levels"))
    p.add_argument("--remesh-out", metavar="F.obj", help="write the remesh (.obj, .ply or .off)")
    p.add_argument("--curves-out", metavar="F.obj",
                   help="write the base edges drawn on the original surface, as OBJ lines")
    p.add_argument("--repair", action="store_true",
                   help="mend the input first: merge close vertices, drop degenerate and duplicate faces, "
                        "split non-manifold edges and vertices, orient components")
    p.add_argument("--repair-tolerance", type=float, default=d.get("repair_tolerance"), metavar="T",
                   help="--repair merges vertices closer than T x the bounding-box diagonal (default %s)"
                        % d.get("repair_tolerance"))
    p.add_argument("--report", metavar="F.json", help="write the statistics as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def read_features(path):
    try:
        rows = []
        with open(path, encoding="utf-8-sig") as f:  # a byte-order mark (Windows editors) is not an index
            for lineno, line in enumerate(f, 1):
                line = line.split("#", 1)[0].strip()
                if not line:
                    continue
                parts = line.replace(",", " ").split()
                if len(parts) != 2:
                    raise BadInput("%s:%d: expected two vertex indices, got %r" % (path, lineno, line))
                try:
                    rows.append((int(parts[0]), int(parts[1])))
                except ValueError:
                    raise BadInput("%s:%d: vertex indices must be integers, got %r" % (path, lineno, line)) from None
    except OSError as e:
        raise BadInput("%s: cannot read feature edges (%s)" % (path, e.strerror)) from None
    except UnicodeDecodeError:
        raise BadInput("%s: not a text file of vertex index pairs (it is binary or not UTF-8)" % path) from None
    return np.asarray(rows, dtype=np.int64).reshape(-1, 2)


class _Progress:
    """Progress lines on stderr, at most a few per second."""

    def __init__(self, quiet):
        self.quiet, self.last, self.stage = quiet, 0.0, None

    def __call__(self, stage, fraction):
        now = time.monotonic()
        if not self.quiet and (stage != self.stage or now - self.last > 0.5):
            sys.stderr.write("ecmaps: %-10s %3.0f%%\n" % (stage, 100 * max(0.0, min(1.0, fraction))))
            sys.stderr.flush()
            self.last, self.stage = now, stage
        return True


def _check_writable(path):
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise BadInput("%s: the folder %s does not exist" % (path, d))
    if os.path.isdir(path):
        raise BadInput("%s: is a folder, not a file name" % path)
    if not os.access(d, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise BadInput("%s: cannot write there (permission denied)" % path)


# How the API and the core word a refused option value ("threads must be 0 ...").
OPTION_REFUSAL = re.compile(r"^(\w+ must be |give target_faces or ratio|unknown scheme)")

# What each output may be written as; checked before any work (an .stl name got OBJ text).
OUTPUT_FORMATS = {"--base-out": (".obj", ".ply", ".off"), "--remesh-out": (".obj", ".ply", ".off"),
                  "--curves-out": (".obj",), "--map-out": (".npz",), "--report": (".json",)}


def _check_output(option, path):
    ext = os.path.splitext(path)[1].lower()
    if ext not in OUTPUT_FORMATS[option]:
        raise BadInput("%s %s: expected a file name ending in %s" % (option, path, " or ".join(OUTPUT_FORMATS[option])))
    _check_writable(path)


def _same_file(a, b):
    if os.path.exists(a) and os.path.exists(b):
        return os.path.samefile(a, b)
    return os.path.realpath(a) == os.path.realpath(b)


def _check_distinct(args, outputs):
    """No output overwrites the input, the feature list or another output."""
    inputs = [("the input", args.input)] + ([("the --features file", args.features)] if args.features else [])
    for option, out in outputs:
        for what, path in inputs:
            if _same_file(out, path):
                raise BadInput("%s %s: is %s; writing it would destroy it (choose another name)" % (option, out, what))
    for i, (option, out) in enumerate(outputs):
        for other, path in outputs[:i]:
            if _same_file(out, path):
                raise BadInput("%s and %s are both %s: one would overwrite the other" % (other, option, out))


def _unused_options(args, d):
    """Options given that this run would silently ignore."""
    notes = []
    if not args.remesh_out:
        for option, value, default in (("--levels", args.levels, d["levels"]), ("--smooth", args.smooth, d["smooth"]),
                                       ("--smooth-levels", args.smooth_levels, d["smooth_levels"])):
            if value != default:
                notes.append("%s has no effect without --remesh-out" % option)
    elif args.smooth != "refine" and args.smooth_levels != d["smooth_levels"]:
        notes.append("--smooth-levels has no effect without --smooth refine")
    if not args.repair and args.repair_tolerance != d["repair_tolerance"]:
        notes.append("--repair-tolerance has no effect without --repair")
    return notes


def run(args) -> int:
    from . import api, meshio

    outputs = [(option, out) for option, out in (
        ("--base-out", args.base_out), ("--map-out", args.map_out), ("--report", args.report),
        ("--curves-out", args.curves_out), ("--remesh-out", args.remesh_out)) if out]
    for option, out in outputs:
        _check_output(option, out)
    _check_distinct(args, outputs)
    d = api.DEFAULTS
    for note in _unused_options(args, d):
        sys.stderr.write("ecmaps: note: %s\n" % note)
    if not 0 <= args.levels <= d["max_levels"]:
        raise BadInput("--levels must be in 0..%d, got %d" % (d["max_levels"], args.levels))
    if not 1 <= args.smooth_levels <= d["max_smooth_levels"]:
        raise BadInput("--smooth-levels must be in 1..%d, got %d" % (d["max_smooth_levels"], args.smooth_levels))
    if args.faces is not None and args.faces < 0:
        raise BadInput("--faces must be non-negative, got %d" % args.faces)
    if args.ratio is not None and not (args.ratio >= 0):
        raise BadInput("--ratio must be non-negative, got %r" % args.ratio)
    if not (args.repair_tolerance >= 0):
        raise BadInput("--repair-tolerance must be non-negative, got %r" % args.repair_tolerance)
    try:
        V, F = meshio.read_mesh(args.input)
    except meshio.MeshFileError as e:
        raise BadInput(str(e)) from None
    features = read_features(args.features) if args.features else None
    progress = _Progress(args.quiet)
    progress("read", 1.0)
    try:
        p = api.parameterize(V, F, feature_edges=features, feature_angle=args.feature_angle,
                             target_faces=args.faces, ratio=args.ratio, shape_weight=args.shape_weight,
                             progress=progress, repair=args.repair, repair_tolerance=args.repair_tolerance,
                             scheme=args.scheme, relax=args.relax, corner_angle=args.corner_angle,
                             threads=args.threads)
    except ValueError as e:
        # An option's value the API refuses (--threads -2, --relax -1,
        # --shape-weight nan): the user's input, not an internal error. Only
        # those messages: any other ValueError stays an internal one.
        if isinstance(e, api.InvalidMeshError) or not OPTION_REFUSAL.match(str(e)):
            raise
        raise BadInput(str(e)) from None
    s = p.stats
    if "repair" in s and not args.quiet:
        done = ", ".join("%s %d" % (k.replace("_", " "), v) for k, v in s["repair"].items()
                         if v and k != "components")
        sys.stderr.write("ecmaps: repair: %s\n" % (done or "nothing to mend"))
    for w in s["warnings"]:
        sys.stderr.write("ecmaps: warning: %s\n" % w)
    try:
        _write_outputs(args, p, progress)
    except OSError as e:  # checked writable before the work: a full disk, a folder gone meanwhile
        raise BadInput("cannot write %s: %s" % (e.filename or "an output", e.strerror or e)) from None
    if not args.quiet:
        sys.stderr.write("ecmaps: %d faces -> %d base faces in %d levels (%.2f s)\n" % (
            s["input_faces"], s["base_faces"], s["num_levels"], sum(s["seconds"].values())))
    return EXIT_OK


def _write_outputs(args, p, progress):
    from . import api, meshio

    s = p.stats
    if args.base_out:
        meshio.write_mesh(args.base_out, p.base_vertices, p.base_faces)
    if args.map_out:
        tmp = args.map_out + ".tmp.npz"
        p.save(tmp)
        os.replace(tmp, args.map_out)
    if args.remesh_out:
        progress("remesh", 0.0)
        r = api.remesh(p, levels=args.levels, smooth=args.smooth, smooth_levels=args.smooth_levels)
        meshio.write_mesh(args.remesh_out, r.vertices, r.faces)
        progress("remesh", 1.0)
    if args.curves_out:
        meshio.write_obj(args.curves_out, np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64),
                         lines=p.base_edge_curves())
    if args.report:
        report = {"input": os.path.abspath(args.input), "stats": s, "inverse": p.classification}
        meshio._atomic_write(args.report, lambda f: json.dump(report, f, indent=2))


def main(argv=None) -> int:
    try:
        from . import api
    except ImportError as e:
        api, missing = None, e
    args = _parser(api and api.DEFAULTS).parse_args(argv)  # usage errors exit with 2 themselves
    if api is None:
        from .api_guard import core_missing_message

        sys.stderr.write("ecmaps: error: %s\n" % core_missing_message(missing))
        return EXIT_INTERNAL
    try:
        return run(args)
    except BadInput as e:
        sys.stderr.write("ecmaps: error: %s\n" % e)
        return EXIT_BAD_INPUT
    except api.InvalidMeshError as e:
        hint = ""
        if not args.repair and str(e).startswith(REPAIRABLE):
            hint = " (--repair can mend this)"
        sys.stderr.write("ecmaps: error: invalid mesh: %s%s\n" % (e, hint))
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("ecmaps: interrupted\n")
        return EXIT_INTERNAL
    except Exception as e:  # a bug of ours: say so, in one line, and where to look
        sys.stderr.write("ecmaps: internal error: %s: %s (please report it with the input mesh)\n"
                         % (type(e).__name__, e))
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())

"""Reading and writing OFF, OBJ and PLY (ASCII and binary) for the CLI.

Polygons are triangulated on the way in: a convex one as a fan, any other
by ear clipping in its plane, so a concave n-gon keeps its shape and facing.
A malformed file raises MeshFileError (a ValueError) whose message names the
file and the problem.

Large files take a vectorised path (the common layouts: one vertex or face
per line, triangles, or quads in OBJ); anything else, or anything it cannot
read, goes line by line, which also words the errors.
"""
from __future__ import annotations

import os
import re
import sys
import warnings

import numpy as np


class MeshFileError(ValueError):
    pass


def _fan(p):
    return [(p[0], p[k], p[k + 1]) for k in range(1, len(p) - 1)]


def _ear_clip(p, V):
    """Triangles of polygon p (vertex ids) laid out in its own plane (Newell's
    normal), ears cut where no other corner lies inside; a polygon with no ear
    left (it crosses itself) is fanned from there."""
    P = V[p]
    n = np.cross(P, np.roll(P, -1, axis=0)).sum(axis=0)
    if not np.linalg.norm(n) > 0:
        return _fan(p)
    n = n / np.linalg.norm(n)
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    Q = np.stack([P @ u, P @ np.cross(n, u)], axis=1)  # counter-clockwise seen along n

    def cross(a, b, c):
        return (Q[b, 0] - Q[a, 0]) * (Q[c, 1] - Q[a, 1]) - (Q[b, 1] - Q[a, 1]) * (Q[c, 0] - Q[a, 0])

    left, tris = list(range(len(p))), []
    while len(left) > 3:
        for i in range(len(left)):
            a, b, c = left[i - 1], left[i], left[(i + 1) % len(left)]
            if cross(a, b, c) <= 0:
                continue  # a reflex (or straight) corner is no ear
            if any(cross(a, b, d) >= 0 and cross(b, c, d) >= 0 and cross(c, a, d) >= 0
                   for d in left if d not in (a, b, c)):
                continue
            tris.append((p[a], p[b], p[c]))
            del left[i]
            break
        else:
            return tris + _fan([p[k] for k in left])
    return tris + [tuple(p[k] for k in left)]


def _triangulate(polys, V):
    """Triangles of the polygons; V (#V, 3) gives their shapes."""
    if isinstance(polys, np.ndarray):  # triangles already
        return polys.astype(np.int64).reshape(-1, 3)
    nv = len(V)
    quads = [p for p in polys if len(p) == 4 and min(p) >= 0 and max(p) < nv]
    convex = iter(_convex_quads(V, np.asarray(quads, dtype=np.int64).reshape(-1, 4)).tolist())
    tris = []
    for p in polys:
        if len(p) == 3:
            tris.append(p)
        elif min(p) < 0 or max(p) >= nv:
            tris.extend(_fan(p))  # validation names the missing vertex; a shape needs it
        elif (next(convex) if len(p) == 4 else False):
            tris.extend(_fan(p))
        else:
            tris.extend(_ear_clip(p, V))
    return np.asarray(tris, dtype=np.int64).reshape(-1, 3)


def _convex_quads(V, Q):
    """Per quad: both diagonals split it into triangles facing one way, so the fan is right."""
    P = V[Q]
    def same(i, j, k, l):  # triangles (i, j, k) and (i, k, l) face the same way
        a = np.cross(P[:, j] - P[:, i], P[:, k] - P[:, i])
        b = np.cross(P[:, k] - P[:, i], P[:, l] - P[:, i])
        return (a * b).sum(axis=1) > 0
    return same(0, 1, 2, 3) & same(1, 2, 3, 0)


_BOM = b"\xef\xbb\xbf"


def _numbers(text, dtype, count):
    """The whitespace-separated numbers of text, when there are exactly count
    and every one parses as dtype; else None."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a token that does not parse: a warning in numpy 1.x, an error in 2.x
        try:
            a = np.fromstring(text, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    return a if len(a) == count else None


def _each_has(lines, k):
    """Every line holds exactly k tokens (a count that only adds up is not enough)."""
    return all(len(line.split()) == k for line in lines)


def _uncommented(data):
    if data.startswith(_BOM):
        data = data[3:]
    return re.sub(rb"#[^\n]*", b"", data) if b"#" in data else data


def _off_fast(data):
    """(V, F) of an OFF file of triangles, one vertex or face per line, or None."""
    lines = [line for line in _uncommented(data).split(b"\n") if line.strip()]
    if len(lines) < 2 or lines[0].strip() != b"OFF":
        return None
    counts = lines[1].split()
    try:
        nv, nf = int(counts[0]), int(counts[1])
    except (ValueError, IndexError):
        return None
    if len(lines) < 2 + nv + nf:
        return None
    vs, fs = lines[2:2 + nv], lines[2 + nv:2 + nv + nf]
    if not (_each_has(vs, 3) and _each_has(fs, 4)):
        return None
    V = _numbers(b" ".join(vs), np.float64, 3 * nv)
    F = _numbers(b" ".join(fs), np.int64, 4 * nf)
    if V is None or F is None:
        return None
    F = F.reshape(-1, 4)
    if not (F[:, 0] == 3).all():
        return None
    return V.reshape(-1, 3), F[:, 1:].copy()


def _obj_fast(data):
    """(V, F) of an OBJ file whose faces are all triangles or all quads, with
    positive indices, one element per line, or None."""
    data = _uncommented(data)
    if b"\\\n" in data or b"\\\r\n" in data or re.search(rb"^(?:[ \t]+[vf]\s|[vf]\t)", data, re.M):
        return None  # continued lines, indented or tab-separated elements
    lines = data.split(b"\n")
    vs = [line[2:] for line in lines if line.startswith(b"v ")]
    fs = [line[2:] for line in lines if line.startswith(b"f ")]
    corners = len(fs[0].split()) if fs else 3
    if corners not in (3, 4) or not (_each_has(vs, 3) and _each_has(fs, corners)):
        return None
    V = _numbers(b" ".join(vs), np.float64, 3 * len(vs))
    faces = b" ".join(fs)
    if b"/" in faces:
        faces = re.sub(rb"/\S*", b"", faces)  # texture and normal indices
    F = _numbers(faces, np.int64, corners * len(fs))
    if V is None or F is None or (len(F) and F.min() <= 0):
        return None
    V, F = V.reshape(-1, 3), F.reshape(-1, corners) - 1
    return V, F if corners == 3 else _triangulate(F.tolist(), V)


def read_off(path):
    with open(path, "rb") as f:
        data = f.read()
    fast = _off_fast(data)
    if fast is not None:
        return fast
    tokens = []
    for raw in data.splitlines():
        line = raw.split(b"#", 1)[0].strip()
        if line:
            tokens.append(line.split())
    if not tokens or not tokens[0][0].upper().endswith(b"OFF"):
        raise MeshFileError("%s: not an OFF file (no OFF header)" % path)
    head = tokens[0][1:] if len(tokens[0]) > 1 else None
    rows = tokens[1:] if head is None else [head] + tokens[1:]
    if not rows or len(rows[0]) < 2:
        raise MeshFileError("%s: OFF header has no vertex and face counts" % path)
    try:
        nv, nf = int(rows[0][0]), int(rows[0][1])
        for i, r in enumerate(rows[1:1 + nv]):
            if len(r) < 3:
                raise MeshFileError("%s: OFF vertex %d has %d coordinates, expected 3 (is the file cut short?)"
                                    % (path, i, len(r)))
        V = np.array([[float(x) for x in r[:3]] for r in rows[1:1 + nv]], dtype=np.float64).reshape(-1, 3)
        polys = []
        for r in rows[1 + nv:1 + nv + nf]:
            k = int(r[0])
            if k < 3 or len(r) < k + 1:
                raise MeshFileError("%s: face with %d corners" % (path, k))
            polys.append([int(x) for x in r[1:1 + k]])
    except (ValueError, IndexError) as e:
        if isinstance(e, MeshFileError):
            raise
        raise MeshFileError("%s: malformed OFF data (%s)" % (path, e)) from None
    if len(V) != nv or len(polys) != nf:
        raise MeshFileError("%s: OFF file truncated: expected %d vertices and %d faces, found %d and %d"
                            % (path, nv, nf, len(V), len(polys)))
    return V, _triangulate(polys, V)


def read_obj(path):
    with open(path, "rb") as f:
        data = f.read()
    fast = _obj_fast(data)
    if fast is not None:
        return fast
    verts, polys = [], []
    if data.startswith(_BOM):
        data = data[3:]
    pending, first = b"", None
    for lineno, raw in enumerate(data.split(b"\n"), 1):  # the bytes read once above
        if raw.rstrip(b"\r\n").endswith(b"\\"):  # continued on the next line
            pending, first = pending + raw.rstrip(b"\r\n")[:-1] + b" ", first or lineno
            continue
        raw, pending = pending + raw, b""
        lineno, first = first or lineno, None
        parts = raw.split(b"#", 1)[0].split()
        if not parts:
            continue
        try:
            if parts[0] == b"v":
                verts.append([float(x) for x in parts[1:4]])
                if len(verts[-1]) != 3:
                    raise ValueError("a vertex needs three coordinates")
            elif parts[0] == b"f":
                idx = []
                for p in parts[1:]:
                    i = int(p.split(b"/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)  # OBJ: 1-based or negative
                if len(idx) < 3:
                    raise ValueError("a face needs three corners")
                polys.append(idx)
        except ValueError as e:
            raise MeshFileError("%s:%d: malformed OBJ line (%s)" % (path, lineno, e)) from None
    V = np.asarray(verts, dtype=np.float64).reshape(-1, 3)
    return V, _triangulate(polys, V)


_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
    "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def read_ply(path):
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise MeshFileError("%s: not a PLY file (no 'ply' magic)" % path)
        fmt, elements = None, []
        while True:
            line = f.readline()
            if not line:
                raise MeshFileError("%s: PLY header has no end_header" % path)
            parts = line.decode("ascii", "replace").split()
            if not parts or parts[0] in ("comment", "obj_info"):
                continue
            try:
                if parts[0] == "format":
                    fmt = parts[1]
                elif parts[0] == "element":
                    elements.append((parts[1], int(parts[2]), []))
                elif parts[0] == "property":
                    if not elements:
                        raise ValueError("a property before any element")
                    elements[-1][2].append(parts[1:])
                elif parts[0] == "end_header":
                    break
            except (ValueError, IndexError) as e:
                text = line.decode("ascii", "replace").strip()
                raise MeshFileError("%s: malformed PLY header line %r (%s)" % (path, text, e)) from None
        body = f.read()
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshFileError("%s: unknown PLY format %r" % (path, fmt))
    try:
        if fmt == "ascii":
            fast = _ply_ascii_fast(elements, body)
            return fast if fast is not None else _ply_ascii(elements, body.split())
        return _ply_binary(elements, body, "<" if fmt == "binary_little_endian" else ">")
    except (ValueError, IndexError, KeyError) as e:
        if isinstance(e, MeshFileError):
            raise
        raise MeshFileError("%s: malformed PLY data (%s)" % (path, e)) from None


def _ply_ascii_fast(elements, body):
    """(V, F) of an ASCII PLY of a vertex element of numbers and a face
    element of one list, all triangles, or None."""
    if [e[0] for e in elements] != ["vertex", "face"]:
        return None
    (_, nv, vprops), (_, nf, fprops) = elements
    names = [p[-1] for p in vprops]
    if any(p[0] == "list" for p in vprops) or len(fprops) != 1 or fprops[0][0] != "list" \
            or not {"x", "y", "z"} <= set(names):
        return None
    k = len(vprops)
    a = _numbers(body, np.float64, k * nv + 4 * nf)
    if a is None:
        return None
    F = a[k * nv:].reshape(-1, 4)
    if not (F[:, 0] == 3).all() or not (F == np.round(F)).all():
        return None
    Vk = a[:k * nv].reshape(-1, k)
    return Vk[:, [names.index(c) for c in "xyz"]].copy(), F[:, 1:].astype(np.int64)


def _ply_ascii(elements, tokens):
    pos, V, polys = 0, None, []
    for name, count, props in elements:
        rows = []
        for _ in range(count):
            row = {}
            for p in props:
                if p[0] == "list":
                    k = int(tokens[pos]); pos += 1
                    row[p[-1]] = [int(float(t)) for t in tokens[pos:pos + k]]; pos += k
                else:
                    row[p[-1]] = float(tokens[pos]); pos += 1
            rows.append(row)
        if name == "vertex":
            V = np.array([[r["x"], r["y"], r["z"]] for r in rows], dtype=np.float64).reshape(-1, 3)
        elif name == "face":
            key = "vertex_indices" if rows and "vertex_indices" in rows[0] else "vertex_index"
            polys = [r[key] for r in rows]
    if V is None:
        raise MeshFileError("PLY file has no vertex element")
    return V, _triangulate(polys, V)


def _ply_binary(elements, body, endian):
    pos, V, polys = 0, None, []
    for name, count, props in elements:
        if all(p[0] != "list" for p in props):
            dt = np.dtype([(p[-1], endian + _PLY_TYPES[p[0]]) for p in props])
            data = np.frombuffer(body, dtype=dt, count=count, offset=pos)
            pos += dt.itemsize * count
            if name == "vertex":
                V = np.stack([data["x"], data["y"], data["z"]], axis=1).astype(np.float64)
            continue
        if name == "face" and len(props) == 1 and props[0][0] == "list":
            # All triangles, as nearly every file is: one fixed-size record per face.
            dt = np.dtype([("n", endian + _PLY_TYPES[props[0][1]]), ("i", endian + _PLY_TYPES[props[0][2]], (3,))])
            if pos + dt.itemsize * count <= len(body):
                rec = np.frombuffer(body, dtype=dt, count=count, offset=pos)
                if (rec["n"] == 3).all():
                    polys = rec["i"].astype(np.int64)
                    pos += dt.itemsize * count
                    continue
        for _ in range(count):
            for p in props:
                if p[0] == "list":
                    ct = np.dtype(endian + _PLY_TYPES[p[1]])
                    it = np.dtype(endian + _PLY_TYPES[p[2]])
                    k = int(np.frombuffer(body, ct, 1, pos)[0]); pos += ct.itemsize
                    vals = np.frombuffer(body, it, k, pos).astype(np.int64); pos += it.itemsize * k
                    if name == "face" and p[-1] in ("vertex_indices", "vertex_index"):
                        polys.append(vals.tolist())
                else:
                    pos += np.dtype(_PLY_TYPES[p[0]]).itemsize
    if V is None:
        raise MeshFileError("PLY file has no vertex element")
    return V, _triangulate(polys, V)


def read_mesh(path):
    """(V, F) of an OFF, OBJ or PLY file; F triangulated (see above), int64."""
    if not os.path.isfile(path):
        raise MeshFileError("%s: no such file" % path)
    ext = os.path.splitext(path)[1].lower()
    readers = {".off": read_off, ".obj": read_obj, ".ply": read_ply}
    if ext not in readers:
        raise MeshFileError("%s: unknown mesh format %r (use .off, .obj or .ply)" % (path, ext))
    return readers[ext](path)


def _atomic_write(path, write):
    """Writes through a temporary file so that a failure leaves nothing half-written."""
    tmp = "%s.tmp%d" % (path, os.getpid())
    try:
        with open(tmp, "w") as f:
            write(f)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_obj(path, V, F, lines=None):
    """OBJ with triangles F and optional polylines (lists of (k,3) arrays, as new vertices)."""
    def write(f):
        f.write("# EC-MAPS\n")
        np.savetxt(f, np.asarray(V, dtype=np.float64), fmt="v %.17g %.17g %.17g")
        if len(F):
            np.savetxt(f, np.asarray(F, dtype=np.int64) + 1, fmt="f %d %d %d")
        base = len(V)
        for line in lines or []:
            line = np.asarray(line, dtype=np.float64)
            np.savetxt(f, line, fmt="v %.17g %.17g %.17g")
            f.write("l " + " ".join(str(base + i + 1) for i in range(len(line))) + "\n")
            base += len(line)
    _atomic_write(path, write)


def write_ply(path, V, F):
    def write(f):
        f.write("ply\nformat ascii 1.0\ncomment EC-MAPS\nelement vertex %d\n"
                "property double x\nproperty double y\nproperty double z\n"
                "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(V), len(F)))
        np.savetxt(f, np.asarray(V, dtype=np.float64), fmt="%.17g %.17g %.17g")
        if len(F):
            np.savetxt(f, np.asarray(F, dtype=np.int64), fmt="3 %d %d %d")
    _atomic_write(path, write)


def write_mesh(path, V, F):
    ext = os.path.splitext(path)[1].lower()
    if ext == ".ply":
        write_ply(path, V, F)
    elif ext == ".off":
        def write(f):
            f.write("OFF\n%d %d 0\n" % (len(V), len(F)))
            np.savetxt(f, np.asarray(V, dtype=np.float64), fmt="%.17g %.17g %.17g")
            if len(F):
                np.savetxt(f, np.asarray(F, dtype=np.int64), fmt="3 %d %d %d")
        _atomic_write(path, write)
    elif ext == ".obj":
        write_obj(path, V, F)
    else:
        raise MeshFileError("%s: unknown mesh format %r to write (use .off, .obj or .ply)" % (path, ext))


if __name__ == "__main__":  # a quick look at a file
    V, F = read_mesh(sys.argv[1])
    print(len(V), "vertices", len(F), "triangles")

"""Reading and writing OFF, OBJ and PLY (ASCII and binary) for the CLI.

Polygons are fan-triangulated on the way in. A malformed file raises
MeshFileError (a ValueError) whose message names the file and the problem.
"""
from __future__ import annotations

import os
import sys

import numpy as np


class MeshFileError(ValueError):
    pass


def _fan(polys):
    tris = []
    for p in polys:
        for k in range(1, len(p) - 1):
            tris.append((p[0], p[k], p[k + 1]))
    return tris


def _faces_array(tris):
    return np.asarray(tris, dtype=np.int64).reshape(-1, 3)


def read_off(path):
    with open(path, "rb") as f:
        tokens = []
        for raw in f:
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
    return V, _faces_array(_fan(polys))


def read_obj(path):
    verts, polys = [], []
    with open(path, "rb") as f:
        for lineno, raw in enumerate(f, 1):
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
    return np.asarray(verts, dtype=np.float64).reshape(-1, 3), _faces_array(_fan(polys))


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
            if parts[0] == "format":
                fmt = parts[1]
            elif parts[0] == "element":
                elements.append((parts[1], int(parts[2]), []))
            elif parts[0] == "property":
                elements[-1][2].append(parts[1:])
            elif parts[0] == "end_header":
                break
        body = f.read()
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshFileError("%s: unknown PLY format %r" % (path, fmt))
    try:
        if fmt == "ascii":
            return _ply_ascii(elements, body.split())
        return _ply_binary(elements, body, "<" if fmt == "binary_little_endian" else ">")
    except (ValueError, IndexError, KeyError) as e:
        if isinstance(e, MeshFileError):
            raise
        raise MeshFileError("%s: malformed PLY data (%s)" % (path, e)) from None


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
    return V, _faces_array(_fan(polys))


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
    return V, _faces_array(_fan(polys))


def read_mesh(path):
    """(V, F) of an OFF, OBJ or PLY file; F fan-triangulated, int64."""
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

"""Independent checks of a parameterization, computed from its arrays alone
(never from the core's stats): valid barycentrics, topology, orientation of the
image of every original triangle, and feature vertices on base edges.

The image of an original triangle is the triangle through its three corners'
points on the base mesh; it must face the way the base faces there (see
orientation_report).
"""

import numpy as np

EPS = 1e-12  # barycentric weights at or below this count as zero


def _union_find(items):
    parent = {int(v): int(v) for v in items}

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(a, b):
        parent[find(int(a))] = find(int(b))

    return find, union


def topology(V, F):
    """(components, boundary loops, euler, genus) of the referenced part of (V, F)."""
    F = np.asarray(F, dtype=np.int64)
    used = np.unique(F)
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    find, union = _union_find(used)
    for a, b in uniq:
        union(a, b)
    components = len({find(int(v)) for v in used})
    boundary = uniq[counts == 1]
    bfind, bunion = _union_find(np.unique(boundary))
    for a, b in boundary:
        bunion(a, b)
    loops = len({bfind(int(v)) for v in np.unique(boundary)})
    euler = len(used) - len(uniq) + len(F)
    genus = (2 * components - euler - loops) // 2
    return components, loops, euler, genus


def orientation_report(p, tolerance=1e-9, min_reference=1e-3, degenerate_below=1e-12):
    """Counts of original triangles whose image is inverted, degenerate, or has
    no reliable outside, and the worst relative signed area.

    The image of an original triangle is the triangle through its corners'
    points on the base mesh. It keeps its orientation when it faces the same
    way as the base there: its normal against the sum of the unit normals of
    the base faces holding its corners (for a corner that is itself a base
    vertex, the area-weighted normal of that vertex's faces). Relative to the longest edge
    squared, an area below -tolerance is inverted, one up to degenerate_below
    degenerate (a triangle squashed flat: the map is not injective there)."""
    BV = np.asarray(p.base_vertices, dtype=np.float64)
    BF = np.asarray(p.base_faces, dtype=np.int64)
    F = np.asarray(p.faces, dtype=np.int64)
    vf = np.asarray(p.vertex_face, dtype=np.int64)
    w = np.asarray(p.vertex_bary, dtype=np.float64)
    fn = np.cross(BV[BF[:, 1]] - BV[BF[:, 0]], BV[BF[:, 2]] - BV[BF[:, 0]])
    vn = np.zeros_like(BV)
    for k in range(3):
        np.add.at(vn, BF[:, k], fn)

    def unit(x):
        n = np.linalg.norm(x, axis=-1, keepdims=True)
        return np.divide(x, n, out=np.zeros_like(x), where=n > 0)

    # Each original vertex: its point in space, and its reference normal.
    point = np.einsum("ik,ikj->ij", w, BV[BF[vf]])
    # Original vertices that are still base vertices (kept by half-edge collapses).
    on_vertex = np.zeros(len(vf), dtype=bool)
    origin = np.asarray(p.base_vertex_origin)
    on_vertex[origin[origin >= 0]] = True
    corner = BF[vf, np.argmax(w, axis=1)]
    reference = np.where(on_vertex[:, None], unit(vn[corner]), unit(fn[vf]))
    P = point[F]
    e1, e2, e3 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0], P[:, 2] - P[:, 1]
    longest = np.maximum.reduce([np.sum(e1 * e1, 1), np.sum(e2 * e2, 1), np.sum(e3 * e3, 1)])
    R = reference[F].sum(axis=1)
    rlen = np.linalg.norm(R, axis=1)
    area = np.einsum("ij,ij->i", np.cross(e1, e2), unit(R))
    rel = np.divide(area, longest, out=np.zeros_like(area), where=longest > 0)
    unplaced = (rlen <= min_reference) & (longest > 0)
    rel = np.where(unplaced, 0.0, rel)
    return {"inverted": int((rel < -tolerance).sum()),
            "degenerate": int(((rel >= -tolerance) & (rel <= degenerate_below)).sum()),
            "unplaced": int(unplaced.sum()), "worst": float(rel.min()) if len(rel) else 0.0}


def check_valid_map(p):
    """Every referenced original vertex has a base face and barycentrics in [0,1] summing to 1."""
    used = np.unique(np.asarray(p.faces))
    vf = np.asarray(p.vertex_face)[used]
    w = np.asarray(p.vertex_bary)[used]
    assert (vf >= 0).all() and (vf < len(p.base_faces)).all(), "a vertex has no base face"
    assert (w >= 0).all() and (w <= 1).all(), "barycentric outside [0, 1]"
    assert np.allclose(w.sum(axis=1), 1.0, atol=1e-12), "barycentrics do not sum to 1"


def feature_vertices_off_base_edges(p, feature_vertices):
    """Feature-chain vertices whose parameter point is inside a base face (not on an edge)."""
    w = np.asarray(p.vertex_bary)[feature_vertices]
    return int(((w > EPS).sum(axis=1) == 3).sum())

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

    # Each original vertex's reference normal.
    # Original vertices that are still base vertices (kept by half-edge collapses).
    on_vertex = np.zeros(len(vf), dtype=bool)
    origin = np.asarray(p.base_vertex_origin)
    on_vertex[origin[origin >= 0]] = True
    corner = BF[vf, np.argmax(w, axis=1)]
    reference = np.where(on_vertex[:, None], unit(vn[corner]), unit(fn[vf]))
    # The corners relative to a base vertex under the first one: far from the
    # origin (seven digits in an offset) absolute points would lose the digits
    # an image's small area is made of.
    origin_of = BV[BF[vf[F[:, 0]], 0]]
    P = np.einsum("tck,tckj->tcj", w[F], BV[BF[vf[F]]] - origin_of[:, None, None, :])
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


# --- The exact fold check, written apart from the core's native/src/fold_check.cpp ---

FOLD_TOLERANCE = 1e-3  # clearly negative: determinant below -this x the longest side squared


class _Base:
    """The base mesh's fans and edge neighbours, from its face array alone."""

    def __init__(self, BV, BF):
        self.V, self.F = np.asarray(BV, np.float64), np.asarray(BF, np.int64)
        self.edge_face = {}
        for f, t in enumerate(self.F.tolist()):
            for k in range(3):
                self.edge_face[(t[k], t[(k + 1) % 3])] = f
        self.fans, self.closed = {}, {}

    def fan(self, u):
        """Faces around u counter-clockwise, and whether they close."""
        if u not in self.fans:
            nxt = {}  # ring vertex a -> the face (u, a, b) of u's fan
            for f in np.flatnonzero((self.F == u).any(axis=1)):
                t = self.F[f].tolist()
                k = t.index(u)
                nxt[t[(k + 1) % 3]] = (int(f), t[(k + 2) % 3])
            # a ring vertex a with no face (u, x, a) before it starts an open fan
            before = {b for (_, b) in nxt.values()}
            opening = [a for a in nxt if a not in before]
            a = opening[0] if opening else next(iter(nxt))
            order = []
            while a in nxt and len(order) < len(nxt):
                f, a = nxt[a]
                order.append(f)
                if opening == [] and a == self.F[order[0]].tolist()[(self.F[order[0]].tolist().index(u) + 1) % 3]:
                    break
            self.fans[u], self.closed[u] = order, not opening
        return self.fans[u], self.closed[u]

    def across(self, f, a, b):
        return self.edge_face.get((b, a))


def _support(BF, face, bary):
    return {int(BF[face][k]): float(bary[k]) for k in range(3) if bary[k] > EPS}


def _holders(base, face, sup):
    if len(sup) == 3:
        return [face]
    if len(sup) == 2:
        a, b = sup
        t = base.F[face].tolist()
        if t[(t.index(a) + 1) % 3] != b:
            a, b = b, a
        g = base.across(face, a, b)
        return [face] + ([g] if g is not None else [])
    return base.fan(next(iter(sup)))[0]


def _rel(p):
    d = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
    longest = max(np.sum((p[1] - p[0]) ** 2), np.sum((p[2] - p[0]) ** 2), np.sum((p[2] - p[1]) ** 2))
    return d / longest if longest > 0 else 0.0


def _angle_between(a, b):
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b))


def _fan_readings(base, u, sups, faces):
    """(isometric, z^a) relative orientations of three corners in u's fan, or None."""
    fan, closed = base.fan(u)
    U = base.V[u]
    ring = []  # per fan face: (a, b, radius a, radius b, angle at u, angle of a)
    phi = 0.0
    for f in fan:
        t = base.F[f].tolist()
        k = t.index(u)
        a, b = t[(k + 1) % 3], t[(k + 2) % 3]
        th = _angle_between(base.V[a] - U, base.V[b] - U)
        ring.append((a, b, np.linalg.norm(base.V[a] - U), np.linalg.norm(base.V[b] - U), th, phi))
        phi += th
    total = phi
    polar = []
    for sup, f in zip(sups, faces):
        a, b, ra, rb, th, ph = ring[fan.index(f)]
        p = sup.get(a, 0.0) * np.array([ra, 0.0]) + sup.get(b, 0.0) * rb * np.array([np.cos(th), np.sin(th)])
        r = float(np.linalg.norm(p))
        polar.append((r, ph + (float(np.arctan2(p[1], p[0])) if r > 0 else 0.0), fan.index(f)))
    cut = 0.0
    if closed:
        angles = sorted(ang for r, ang, _ in polar if r > 0)
        if not angles:
            return 0.0, 0.0
        ring_angles = [x[5] for x in ring]
        best = None
        for i, lo in enumerate(angles):
            hi = angles[i + 1] if i + 1 < len(angles) else angles[0] + total
            inside = [x for x in ring_angles + [x + total for x in ring_angles] if lo < x < hi]
            if inside and (best is None or hi - lo > best[0]):
                mid = 0.5 * (lo + hi)
                best = (hi - lo, min(inside, key=lambda x: abs(x - mid)) % total)
        if best is None:
            return None
        cut = best[1]
    alpha = (2 * np.pi if closed else np.pi) / total
    iso, za = [], []
    for (r, ang, k), sup in zip(polar, sups):
        psi = (ang - cut) % total if closed else ang
        iso.append(r * np.array([np.cos(psi), np.sin(psi)]))
        a, b, ra, rb, th, ph = ring[k]
        start = (ph - cut) % total if closed else ph
        za.append(sup.get(a, 0.0) * ra ** alpha * np.array([np.cos(alpha * start), np.sin(alpha * start)])
                  + sup.get(b, 0.0) * rb ** alpha * np.array([np.cos(alpha * (start + th)), np.sin(alpha * (start + th))]))
    return _rel(iso), _rel(za)


def _flat(base, f):
    A, B, C = base.V[base.F[f]]
    ab, ac = np.linalg.norm(B - A), np.linalg.norm(C - A)
    t = _angle_between(B - A, C - A)
    return [np.array([0.0, 0.0]), np.array([ab, 0.0]), ac * np.array([np.cos(t), np.sin(t)])]


def _at(base, f, layout, sup):
    return sum(sup.get(int(v), 0.0) * layout[k] for k, v in enumerate(base.F[f]))


def _unfolded_reading(base, root, sups, holders, depth=8):
    """The faces from root to the other corners' faces unfolded across edges (breadth first)."""
    laid = {root: (_flat(base, root), 0)}
    queue, found = [root], {}
    while queue and len(found) < 2:
        f = queue.pop(0)
        at, d = laid[f]
        if d >= depth:
            continue
        t = base.F[f].tolist()
        for k in range(3):
            a, b = t[k], t[(k + 1) % 3]
            g = base.across(f, a, b)
            if g is None or g in laid:
                continue
            A, B = at[k], at[(k + 1) % 3]
            gt = base.F[g].tolist()
            c = [v for v in gt if v not in (a, b)][0]
            x = (B - A) / np.linalg.norm(B - A)
            y = np.array([x[1], -x[0]])
            th = _angle_between(base.V[b] - base.V[a], base.V[c] - base.V[a])
            pos = {a: A, b: B, c: A + np.linalg.norm(base.V[c] - base.V[a]) * (np.cos(th) * x + np.sin(th) * y)}
            laid[g] = ([pos[v] for v in gt], d + 1)
            queue.append(g)
            for i in (1, 2):
                if i not in found and g in holders[i]:
                    found[i] = g
    if len(found) < 2:
        return None
    faces = [root, found[1], found[2]]
    return _rel([_at(base, g, laid[g][0], s) for g, s in zip(faces, sups)])


def fold_report(p, tolerance=FOLD_TOLERANCE, layouts=max, vertices=min):
    """The exact check of every original triangle's image (issue #15), from the
    map's arrays: {"folded": [...faces], "unreached": n, "worst": x}. Corners in
    one base face: that face laid flat. Corners around one base vertex u: u's
    fan laid out isometrically (cut at a ring edge in the largest gap between
    the corners) and in its z^a chart; folded when both read clearly negative
    around some such u. Corners apart: the base faces between them unfolded
    across the edges, breadth first from the first corner's face.
    layouts / vertices: how the readings of a triangle around a vertex (the
    two layouts), and over the vertices u, are combined (max: folded only if
    every one is negative; min: if any is). The defaults are the definition
    the core's stats["inverted_images"] uses."""
    base = _Base(p.base_vertices, p.base_faces)
    F = np.asarray(p.faces)
    vf, w = np.asarray(p.vertex_face), np.asarray(p.vertex_bary)
    folded, unreached, worst = [], 0, 0.0
    for f, tri in enumerate(F.tolist()):
        faces = [int(vf[v]) for v in tri]
        if min(faces) < 0:
            unreached += 1
            continue
        sups = [_support(base.F, g, w[v]) for g, v in zip(faces, tri)]
        holders = [_holders(base, g, s) for g, s in zip(faces, sups)]
        common = [g for g in holders[0] if all(set(s) <= set(base.F[g].tolist()) for s in sups[1:])]
        if common:
            layout = _flat(base, common[0])
            reading = _rel([_at(base, common[0], layout, s) for s in sups])
        else:
            shared = set(base.F[holders[0]].ravel().tolist())
            readings, around = [], False
            for u in sorted(shared):
                in_u = [[g for g in h if u in base.F[g].tolist()] for h in holders]
                if not all(in_u):
                    continue
                around = True
                r = _fan_readings(base, u, sups, [x[0] for x in in_u])
                if r is not None:
                    readings.append(layouts(r))
            if around:
                reading = vertices(readings) if readings else None
            else:
                reading = _unfolded_reading(base, faces[0], sups, holders)
        if reading is None:
            unreached += 1
            continue
        worst = min(worst, reading)
        if reading < -tolerance:
            folded.append(f)
    return {"folded": folded, "unreached": unreached, "worst": worst}


def smallest_angles(V, F):
    """Each triangle's smallest angle, in degrees."""
    out = []
    for k in range(3):
        u, w = V[F[:, (k + 1) % 3]] - V[F[:, k]], V[F[:, (k + 2) % 3]] - V[F[:, k]]
        out.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))))
    return np.min(out, axis=0)

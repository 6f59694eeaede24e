"""Independent checks of a parameterization, computed from its arrays alone
(never from the core's stats): valid barycentrics, topology, orientation of the
image of every original triangle, and feature vertices on base edges.

The image of an original triangle is its three corners' parameter points. Its
orientation is measured in the natural chart of the base faces it touches:
the face's own plane when one face holds all three corners, else the z^a map
of the smallest common base vertex's 1-ring (the chart MAPS itself uses), else
the faces unfolded across their edges, breadth-first from corner 0's face.
"""
import math
from collections import defaultdict

import numpy as np

EPS = 1e-12


def topology(V, F):
    """(components, boundary loops, euler, genus) of the referenced part of (V, F)."""
    F = np.asarray(F, dtype=np.int64)
    used = np.unique(F)
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    parent = {int(v): int(v) for v in used}

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in uniq:
        parent[find(int(a))] = find(int(b))
    components = len({find(int(v)) for v in used})
    boundary = uniq[counts == 1]
    bparent = {int(v): int(v) for v in np.unique(boundary)}

    def bfind(x):
        while bparent[x] != x:
            bparent[x] = bparent[bparent[x]]
            x = bparent[x]
        return x

    for a, b in boundary:
        bparent[bfind(int(a))] = bfind(int(b))
    loops = len({bfind(v) for v in bparent})
    euler = len(used) - len(uniq) + len(F)
    genus = (2 * components - euler - loops) // 2
    return components, loops, euler, genus


class BaseCharts:
    """Planar charts of a base mesh: single faces, hinges, and vertex 1-rings."""

    def __init__(self, BV, BF):
        self.BV = np.asarray(BV, dtype=np.float64)
        self.BF = np.asarray(BF, dtype=np.int64)
        self.vertex_faces = defaultdict(list)
        for f, t in enumerate(self.BF):
            for v in t:
                self.vertex_faces[int(v)].append(f)
        self._rings = {}

    def faces_containing(self, support):
        first = next(iter(support))
        return [f for f in self.vertex_faces[first] if support <= set(int(v) for v in self.BF[f])]

    def _face_frame(self, f):
        a, b, c = (self.BV[v] for v in self.BF[f])
        e1 = b - a
        x = e1 / np.linalg.norm(e1)
        n = np.cross(e1, c - a)
        y = np.cross(n / np.linalg.norm(n), x)
        return {int(self.BF[f][0]): np.zeros(2), int(self.BF[f][1]): np.array([e1 @ x, 0.0]),
                int(self.BF[f][2]): np.array([(c - a) @ x, (c - a) @ y])}

    def face_chart(self, f):
        return self._face_frame(f)

    def across(self, f, u, v):
        """The face on the other side of edge (u, v) of face f, or None."""
        for g in self.vertex_faces[u]:
            if g != f and v in (int(x) for x in self.BF[g]):
                return g
        return None

    def unfold(self, pos, g, u, v):
        """Face g placed across edge (u, v) (traversed u -> v by the placed face)."""
        t = [int(x) for x in self.BF[g]]
        far = [x for x in t if x not in (u, v)][0]
        pu, pv = pos[u], pos[v]
        d = np.linalg.norm(pv - pu)
        lu = np.linalg.norm(self.BV[far] - self.BV[u])
        lv = np.linalg.norm(self.BV[far] - self.BV[v])
        along = (lu * lu - lv * lv + d * d) / (2 * d)
        height = math.sqrt(max(lu * lu - along * along, 0.0))
        ex = (pv - pu) / d
        ey = np.array([-ex[1], ex[0]])
        return {u: pu, v: pv, far: pu + along * ex - height * ey}

    def vertex_chart(self, w):
        """The z^a map of w's 1-ring: angles scaled to 2 pi (pi on a boundary)."""
        if w in self._rings:
            return self._rings[w]
        links = {}
        for f in self.vertex_faces[w]:
            t = [int(v) for v in self.BF[f]]
            k = t.index(w)
            links[t[(k + 1) % 3]] = t[(k + 2) % 3]
        targets = set(links.values())
        starts = [x for x in links if x not in targets]
        closed = not starts
        order = [starts[0] if starts else min(links)]
        while order[-1] in links and len(order) <= len(links):
            nxt = links[order[-1]]
            if nxt == order[0]:
                break
            order.append(nxt)
        c = self.BV[w]
        angles = []
        for i in range(len(order) - (0 if closed else 1)):
            u = self.BV[order[i]] - c
            v = self.BV[order[(i + 1) % len(order)]] - c
            angles.append(math.atan2(np.linalg.norm(np.cross(u, v)), u @ v))
        scale = (2 * math.pi if closed else math.pi) / sum(angles)
        radii = np.array([np.linalg.norm(self.BV[v] - c) for v in order])
        radii = (radii / radii.max()) ** scale
        pos, phi = {w: np.zeros(2)}, 0.0
        for i, v in enumerate(order):
            pos[v] = radii[i] * np.array([math.cos(phi), math.sin(phi)])
            if i < len(angles):
                phi += scale * angles[i]
        self._rings[w] = pos
        return pos


def _support(face, bary, BF):
    return {int(BF[face][k]): float(bary[k]) for k in range(3) if bary[k] > EPS}


def _canonical_positions(charts, BF, pts):
    """The 2D positions of one image triangle's corners in its chart: one face,
    else the z^a ring of the smallest common vertex, else faces unfolded
    breadth-first from corner 0's first face (the core's order too)."""
    cands = [sorted(charts.faces_containing(set(s))) for s in pts]
    common = set(cands[0]) & set(cands[1]) & set(cands[2])

    def combine(s, pos):
        return sum(wt * pos[v] for v, wt in s.items())

    if common:
        pos = charts.face_chart(min(common))
        return [combine(s, pos) for s in pts]
    verts = [set().union(*(set(int(v) for v in BF[f]) for f in c)) for c in cands]
    shared = sorted(verts[0] & verts[1] & verts[2])
    if shared:
        pos = charts.vertex_chart(shared[0])
        if not all(set(s) <= set(pos) for s in pts):
            return None
        return [combine(s, pos) for s in pts]
    root = cands[0][0]
    unfolded = [(root, charts.face_chart(root))]
    seen = {root}
    reached = [None, None, None]
    head = 0
    while head < len(unfolded) and len(unfolded) <= 64:
        f, pos = unfolded[head]
        for c in range(3):
            if reached[c] is None and f in cands[c]:
                reached[c] = pos
        if all(r is not None for r in reached):
            break
        t = [int(v) for v in BF[f]]
        for k in range(3):
            u, v = t[k], t[(k + 1) % 3]
            g = charts.across(f, u, v)
            if g is None or g in seen:
                continue
            seen.add(g)
            unfolded.append((g, charts.unfold(pos, g, u, v)))
        head += 1
    if any(r is None for r in reached):
        return None
    return [combine(s, r) for s, r in zip(pts, reached)]


def orientation_report(p, tolerance=1e-9):
    """Counts of original triangles whose image is inverted (signed area below
    -tolerance x longest edge^2), degenerate, or not held by any chart."""
    BF = np.asarray(p.base_faces)
    charts = BaseCharts(p.base_vertices, BF)
    inverted = degenerate = unplaced = 0
    worst = math.inf
    for tri in np.asarray(p.faces):
        pts = [_support(p.vertex_face[v], p.vertex_bary[v], BF) for v in tri]
        z = _canonical_positions(charts, BF, pts)
        if z is None:
            unplaced += 1
            continue
        area = (z[1][0] - z[0][0]) * (z[2][1] - z[0][1]) - (z[1][1] - z[0][1]) * (z[2][0] - z[0][0])
        scale = max(np.sum((z[1] - z[0]) ** 2), np.sum((z[2] - z[0]) ** 2), np.sum((z[2] - z[1]) ** 2))
        rel = area / scale if scale > 0 else 0.0
        worst = min(worst, rel)
        if rel < -tolerance:
            inverted += 1
        elif abs(rel) <= tolerance:
            degenerate += 1
    return {"inverted": inverted, "degenerate": degenerate, "unplaced": unplaced, "worst": worst}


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

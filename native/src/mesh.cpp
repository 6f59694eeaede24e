// mesh: the working mesh of the collapse hierarchy. See mesh.h.
#include "ecmaps/mesh.h"

#include "ecmaps/geometry.h"

#include <algorithm>
#include <cmath>

namespace ecmaps {
namespace {

// Up to this valence a fan's walk searches its links straight through, and
// the link condition each corner among the other end's faces (cheaper than
// sorting them for the few faces nearly every vertex has).
constexpr size_t kLinearRingValence = 16;

}  // namespace

int Ring::index_of(int32_t v) const {
  auto it = std::find(verts.begin(), verts.end(), v);
  return it == verts.end() ? -1 : int(it - verts.begin());
}

CollapseMesh::CollapseMesh(const MeshView& in)
    : pos_(in.num_vertices), faces_(in.num_faces), face_alive_(in.num_faces, 1), vfaces_(in.num_vertices) {
  for (int64_t v = 0; v < in.num_vertices; ++v) pos_[v] = in.vertex(v);
  for (int64_t f = 0; f < in.num_faces; ++f) {
    faces_[f] = in.face(f);
    for (int32_t v : faces_[f]) vfaces_[v].push_back(int32_t(f));
  }
  alive_faces_.value = in.num_faces;
  // Boundary status is fixed from here on: the hierarchy only collapses
  // boundary vertices along the boundary and into boundary vertices.
  boundary_.assign(in.num_vertices, 0);
  for (int32_t v = 0; v < int32_t(in.num_vertices); ++v)
    for (int32_t f : vfaces_[v]) {
      const Face& t = faces_[f];
      int32_t shared[2];
      if (shared_faces(v, t[(corner_of(t, v) + 1) % 3], shared) == 1) {
        boundary_[v] = 1;
        break;
      }
    }
}

bool CollapseMesh::ring(int32_t v, Ring& out) const {
  const auto& fs = vfaces_[v];
  const size_t n = fs.size();
  out.verts.clear();
  out.faces.clear();
  if (n == 0) return false;
  // Each face (v, x, y) links x -> y. Start at an x that is nobody's y (an
  // open fan) or, when the fan is closed, at the first face; each next face
  // is the first in fs (the lowest place) that starts at the last y.
  // Small fans (nearly all: valence 3 to 12) keep their links on the stack
  // and are searched straight through; above that, the links are sorted by x
  // (then place) and the ys, and searched by bisection: O(n log n) for a
  // vertex of valence n. Both give one walk.
  using Link = std::array<int32_t, 3>;  // (x, place in fs, y)
  const bool sorted = n > kLinearRingValence;
  Link small[kLinearRingValence];
  thread_local std::vector<Link> big;
  thread_local std::vector<int32_t> ys;
  if (sorted) big.resize(n);
  Link* links = sorted ? big.data() : small;
  for (size_t i = 0; i < n; ++i) {
    const Face& f = faces_[fs[i]];
    const int c = corner_of(f, v);
    links[i] = {f[(c + 1) % 3], int32_t(i), f[(c + 2) % 3]};
  }
  if (sorted) {
    ys.clear();
    for (size_t i = 0; i < n; ++i) ys.push_back(links[i][2]);
    std::sort(ys.begin(), ys.end());
  }
  auto is_a_y = [&](int32_t x) {
    if (sorted) return std::binary_search(ys.begin(), ys.end(), x);
    for (size_t i = 0; i < n; ++i)
      if (links[i][2] == x) return true;
    return false;
  };
  size_t start = 0;
  bool open = false;
  for (size_t i = 0; i < n && !open; ++i)
    if (!is_a_y(links[i][0])) start = i, open = true;
  if (sorted) std::sort(links, links + n);
  auto first_link_from = [&](int32_t x) {  // the face with the lowest place in fs that starts at x
    if (!sorted) {
      for (size_t i = 0; i < n; ++i)
        if (links[i][0] == x) return fs[i];
      return -1;
    }
    const Link* it = std::lower_bound(links, links + n, Link{x, -1, -1});
    return it != links + n && (*it)[0] == x ? fs[(*it)[1]] : -1;
  };
  int32_t face = fs[start];
  for (size_t step = 0; step < n; ++step) {
    const Face& f = faces_[face];
    int c = corner_of(f, v);
    int32_t x = f[(c + 1) % 3], y = f[(c + 2) % 3];
    if (step == 0)
      out.verts.push_back(x);
    else if (out.verts.back() != x)
      return false;
    out.faces.push_back(face);
    out.verts.push_back(y);
    if (step + 1 == n) break;
    face = first_link_from(y);
    if (face < 0) return false;
  }
  out.closed = !open;
  if (out.closed) {
    if (out.verts.back() != out.verts.front()) return false;
    out.verts.pop_back();
  }
  return true;
}

int CollapseMesh::shared_faces(int32_t a, int32_t b, int32_t out[2]) const {
  int n = 0;
  for (int32_t f : vfaces_[a])
    if (corner_of(faces_[f], b) >= 0) {
      if (n < 2) out[n] = f;
      ++n;
    }
  return n;
}

bool CollapseMesh::is_boundary_vertex(int32_t v) const {
  return boundary_[v] != 0;
}

bool CollapseMesh::can_collapse(int32_t a, int32_t b) const {
  int32_t shared[2];
  int ns = shared_faces(a, b, shared);
  if (ns < 1 || ns > 2) return false;
  const bool boundary_edge = ns == 1;
  const bool a_boundary = is_boundary_vertex(a), b_boundary = is_boundary_vertex(b);
  // An inner edge between two boundary vertices would pinch the surface.
  if (!boundary_edge && a_boundary && b_boundary) return false;

  // Link condition: the common neighbours of a and b are exactly the vertices
  // opposite (a, b) in the shared faces.
  int32_t opposite[2] = {-1, -1};
  for (int i = 0; i < ns; ++i)
    for (int32_t w : faces_[shared[i]])
      if (w != a && w != b) opposite[i] = w;
  auto other_common = [&](int32_t w) { return w != a && w != b && w != opposite[0] && w != opposite[1]; };
  if (vfaces_[a].size() <= kLinearRingValence && vfaces_[b].size() <= kLinearRingValence) {
    // Small fans (nearly all): each corner of b's faces looked for among a's.
    for (int32_t f : vfaces_[b])
      for (int32_t w : faces_[f])
        if (other_common(w))
          for (int32_t g : vfaces_[a])
            if (corner_of(faces_[g], w) >= 0) return false;
  } else {
    thread_local std::vector<int32_t> na, nb;  // the neighbour lists, kept between calls
    na.clear();
    nb.clear();
    for (int32_t f : vfaces_[a])
      for (int32_t w : faces_[f]) na.push_back(w);
    for (int32_t f : vfaces_[b])
      for (int32_t w : faces_[f]) nb.push_back(w);
    std::sort(na.begin(), na.end());
    na.erase(std::unique(na.begin(), na.end()), na.end());
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    for (int32_t w : na)
      if (other_common(w) && std::binary_search(nb.begin(), nb.end(), w)) return false;
  }
  // The opposite vertices lose an edge: they must keep a valid valence.
  for (int i = 0; i < ns; ++i) {
    int32_t x = opposite[i];
    size_t valence_faces = vfaces_[x].size();
    bool x_boundary = is_boundary_vertex(x);
    if (!x_boundary && valence_faces <= 3) return false;
    if (x_boundary && valence_faces <= 1) return false;
  }
  // A boundary loop of three edges cannot shrink further.
  if (boundary_edge && is_boundary_vertex(opposite[0])) {
    int32_t s[2];
    if (shared_faces(a, opposite[0], s) == 1 && shared_faces(b, opposite[0], s) == 1) return false;
  }
  return true;
}

void CollapseMesh::collapse(int32_t a, int32_t b, const Vec3& p, std::vector<int32_t>& deleted, Undo* undo) {
  if (undo) {
    undo->start(a, pos_[a]);
    record(vfaces_[b], *undo);
  }
  auto drop = [&](int32_t v, int32_t f) {
    auto& l = vfaces_[v];
    l.erase(std::find(l.begin(), l.end(), f));
  };
  for (int32_t f : std::vector<int32_t>(vfaces_[b])) {
    Face& t = faces_[f];
    if (corner_of(t, a) >= 0) {
      for (int32_t w : t) drop(w, f);
      face_alive_[f] = 0;
      alive_faces_.add(-1);
      deleted.push_back(f);
    } else {
      t[corner_of(t, b)] = a;
      vfaces_[a].push_back(f);
    }
  }
  vfaces_[b].clear();
  pos_[a] = p;
}

void CollapseMesh::undo(const Undo& u) {
  pos_[u.a] = u.position;
  for (const auto& [f, t] : u.faces) {
    if (!face_alive_[f]) alive_faces_.add(1);
    faces_[f] = t;
    face_alive_[f] = 1;
  }
  for (size_t i = 0; i < u.vertices.size(); ++i)
    vfaces_[u.vertices[i]].assign(u.lists.begin() + u.list_start[i], u.lists.begin() + u.list_start[i + 1]);
}

void CollapseMesh::record(const std::vector<int32_t>& fs, Undo& undo) const {
  for (int32_t f : fs) {
    undo.faces.push_back({f, faces_[f]});
    for (int32_t w : faces_[f]) {
      if (std::find(undo.vertices.begin(), undo.vertices.end(), w) != undo.vertices.end()) continue;
      undo.vertices.push_back(w);
      undo.lists.insert(undo.lists.end(), vfaces_[w].begin(), vfaces_[w].end());
      undo.list_start.push_back(int64_t(undo.lists.size()));
    }
  }
}

bool CollapseMesh::can_remove(int32_t v, const std::vector<Face>& fill) const {
  Ring r;
  if (!ring(v, r) || fill.empty()) return false;
  auto has_edge = [&](int32_t a, int32_t b) {
    for (int32_t f : vfaces_[a])
      if (corner_of(faces_[f], b) >= 0 && corner_of(faces_[f], v) < 0) return true;
    return false;
  };
  auto is_ring_edge = [&](int32_t a, int32_t b) {
    const int n = int(r.verts.size());
    for (int i = 0; i + (r.closed ? 0 : 1) < n; ++i)
      if ((r.verts[i] == a && r.verts[(i + 1) % n] == b) || (r.verts[i] == b && r.verts[(i + 1) % n] == a))
        return true;
    return false;
  };
  for (const Face& t : fill)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[k], b = t[(k + 1) % 3];
      if (r.index_of(a) < 0) return false;  // not a ring vertex
      // A new edge (a diagonal, or an open ring's closing edge) may not exist
      // already: it would join three faces.
      if (!is_ring_edge(a, b) && has_edge(a, b)) return false;
    }
  // No new face may repeat an existing one (a tetrahedron's last vertex).
  for (const Face& t : fill)
    for (int32_t f : vfaces_[t[0]])
      if (corner_of(faces_[f], v) < 0 && corner_of(faces_[f], t[1]) >= 0 && corner_of(faces_[f], t[2]) >= 0)
        return false;
  // Valence afterwards: an interior vertex keeps three faces, a boundary one one.
  for (int32_t x : r.verts) {
    int64_t after = int64_t(vfaces_[x].size());
    for (int32_t f : vfaces_[v]) after -= corner_of(faces_[f], x) >= 0;
    for (const Face& t : fill) after += corner_of(t, x) >= 0;
    if (after < (is_boundary_vertex(x) ? 1 : 3)) return false;
  }
  return true;
}

void CollapseMesh::remove_vertex(int32_t v, const std::vector<Face>& fill, std::vector<int32_t>& created,
                                 std::vector<int32_t>& deleted, Undo* undo) {
  const std::vector<int32_t> old = vfaces_[v];
  if (undo) {
    undo->start(v, pos_[v]);
    record(old, *undo);
  }
  for (int32_t f : old)
    for (int32_t w : faces_[f]) {
      auto& l = vfaces_[w];
      l.erase(std::find(l.begin(), l.end(), f));
    }
  for (size_t i = 0; i < old.size(); ++i) {
    const int32_t f = old[i];
    if (i < fill.size()) {
      faces_[f] = fill[i];
      for (int32_t w : fill[i]) vfaces_[w].push_back(f);
      created.push_back(f);
    } else {
      face_alive_[f] = 0;
      alive_faces_.add(-1);
      deleted.push_back(f);
    }
  }
}

bool CollapseMesh::flip_edge(int32_t a, int32_t c, Undo* undo) {
  int32_t two[2];
  if (shared_faces(a, c, two) != 2) return false;
  // f holds a -> c in its corner order, g holds c -> a.
  int32_t f = two[0], g = two[1];
  if (faces_[f][(corner_of(faces_[f], a) + 1) % 3] != c) std::swap(f, g);
  const int32_t b = faces_[f][(corner_of(faces_[f], c) + 1) % 3];
  const int32_t d = faces_[g][(corner_of(faces_[g], a) + 1) % 3];
  if (b == d || vfaces_[a].size() < 4 || vfaces_[c].size() < 4) return false;
  for (int32_t h : vfaces_[b])
    if (corner_of(faces_[h], d) >= 0) return false;  // (b, d) is an edge already
  if (undo) {
    undo->start(a, pos_[a]);
    record({f, g}, *undo);
  }
  auto drop = [&](int32_t v, int32_t h) {
    auto& l = vfaces_[v];
    l.erase(std::find(l.begin(), l.end(), h));
  };
  drop(a, g), drop(c, f);
  vfaces_[b].push_back(g), vfaces_[d].push_back(f);
  faces_[f] = {a, d, b};
  faces_[g] = {c, b, d};
  return true;
}

namespace {

// Both checks of a collapse's triangles in one loop; the turn of their normals
// only with kTurn (it needs each triangle's normal before, a cross product).
template <bool kTurn>
bool collapsed_triangles(const std::vector<std::vector<int32_t>>& vfaces, const std::vector<Face>& faces,
                         const std::vector<Vec3>& pos, int32_t a, int32_t b, const Vec3& p, double min_normal_cos,
                         double& min_quality) {
  min_quality = 1.0;
  for (int32_t end : {a, b}) {
    const int32_t other = end == a ? b : a;
    for (int32_t f : vfaces[end]) {
      const Face& t = faces[f];
      const int c = t[0] == end ? 0 : t[1] == end ? 1 : 2;
      const int32_t x = t[c == 2 ? 0 : c + 1], y = t[c == 0 ? 2 : c - 1];
      if (x == other || y == other) continue;  // a face of both ends disappears
      const Vec3& q1 = pos[x];
      const Vec3& q2 = pos[y];
      const Vec3 after = area_normal(p, q1, q2);
      const double edges2 = squared_edges(p, q1, q2);
      const double area2 = after.norm();
      if (is_sliver(area2, edges2)) return false;
      if (kTurn) {
        const Vec3 before = area_normal(pos[end], q1, q2);
        if (after.dot(before) < min_normal_cos * area2 * before.norm()) return false;
      }
      min_quality = std::min(min_quality, shape_quality(area2, edges2));
    }
  }
  return true;
}

}  // namespace

bool CollapseMesh::collapsed_triangles_ok(int32_t a, int32_t b, const Vec3& p, double min_normal_cos,
                                          double& min_quality) const {
  return collapsed_triangles<true>(vfaces_, faces_, pos_, a, b, p, min_normal_cos, min_quality);
}

bool CollapseMesh::collapsed_triangles_shape(int32_t a, int32_t b, const Vec3& p, double& min_quality) const {
  return collapsed_triangles<false>(vfaces_, faces_, pos_, a, b, p, 0.0, min_quality);
}

}  // namespace ecmaps

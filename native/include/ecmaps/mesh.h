// mesh: the working triangle mesh of the hierarchy (paper §2.1 notation).
// Flat position and face arrays plus per-vertex face lists give O(valence)
// adjacency. A collapse (a, b) -> V* keeps the id of a, so faces that survive
// keep their ids and points mapped into them stay valid.
//
//   can_collapse(a, b):  link condition, valence >= 3 (2 on the boundary) for
//                        the opposite vertices, no pinched boundary, no loop < 3
//   collapse(a, b, V*):  delete the faces on (a, b); b -> a in b's faces; a at V*
//   remove_vertex(v, T): v's faces replaced by T, a triangulation of its ring
//   flip_edge(a, c):     the two faces on (a, c) become the two on the other diagonal
#pragma once

#include <atomic>

#include "ecmaps/common.h"

namespace ecmaps {

// The ordered 1-ring of a vertex v: face i is (v, verts[i], verts[i+1]),
// counter-clockwise; a closed ring has verts.size() == faces.size().
struct Ring {
  std::vector<int32_t> verts;
  std::vector<int32_t> faces;
  bool closed = false;
  int index_of(int32_t v) const;  // position of v in verts, or -1
};

class CollapseMesh {
 public:
  explicit CollapseMesh(const MeshView& input);

  int64_t num_vertices() const { return int64_t(pos_.size()); }
  int64_t num_alive_faces() const { return alive_faces_.value.load(std::memory_order_relaxed); }
  int64_t num_face_slots() const { return int64_t(faces_.size()); }
  bool vertex_alive(int32_t v) const { return !vfaces_[v].empty(); }
  bool face_alive(int32_t f) const { return face_alive_[f] != 0; }
  const Face& face(int32_t f) const { return faces_[f]; }
  const Vec3& position(int32_t v) const { return pos_[v]; }
  const std::vector<int32_t>& vertex_faces(int32_t v) const { return vfaces_[v]; }

  // Fills the ordered ring of v; false when v's faces are not a single fan.
  bool ring(int32_t v, Ring& out) const;
  // Faces containing both a and b (1 on a boundary edge, 2 inside).
  int shared_faces(int32_t a, int32_t b, int32_t out[2]) const;
  bool is_boundary_vertex(int32_t v) const;  // as in the input: collapses keep it

  // Topological validity of (a, b) -> V*, independent of where V* goes.
  bool can_collapse(int32_t a, int32_t b) const;
  // What a collapse changed, so that a refused collapse can be taken back.
  // Flat arrays, so that one Undo kept by the caller is refilled without
  // allocating once it has grown.
  struct Undo {
    Vec3 position = Vec3::Zero();
    int32_t a = -1;                               // the vertex whose position is kept
    std::vector<std::pair<int32_t, Face>> faces;  // every face that changes, as it was
    std::vector<int32_t> vertices;                // the vertices whose face lists change ...
    std::vector<int64_t> list_start{0};           // ... their lists: lists[list_start[i], list_start[i+1])
    std::vector<int32_t> lists;
    void start(int32_t v, const Vec3& p) {
      a = v, position = p;
      faces.clear(), vertices.clear(), lists.clear();
      list_start.assign(1, 0);
    }
  };
  // Collapses b into a, placing a at p. Appends the deleted face ids.
  void collapse(int32_t a, int32_t b, const Vec3& p, std::vector<int32_t>& deleted, Undo* undo = nullptr);
  void undo(const Undo& undo);
  // Moves v (its faces keep their ids and corners): relax.h.
  void move_vertex(int32_t v, const Vec3& p, Undo* undo = nullptr) {
    if (undo) undo->start(v, pos_[v]);
    pos_[v] = p;
  }

  // Vertex removal (the MAPS baseline, vertex_removal.h): v's faces give way
  // to `fill`, a triangulation of its ring. Topological validity first: v's
  // faces form one fan, no new edge or face exists already elsewhere, and the
  // ring vertices keep a valid valence.
  bool can_remove(int32_t v, const std::vector<Face>& fill) const;
  // Removes v; the new faces take v's first face slots (their ids appended to
  // created), the other slots are deleted. undo() takes it back.
  void remove_vertex(int32_t v, const std::vector<Face>& fill, std::vector<int32_t>& created,
                     std::vector<int32_t>& deleted, Undo* undo = nullptr);

  // Edge flip (relax.h): faces f = (a, c, b) and g = (c, a, d) on the inner
  // edge (a, c) become (a, d, b) in slot f and (c, b, d) in slot g. False,
  // and nothing changes, when (a, c) is not an inner edge of two faces, edge
  // (b, d) exists already, or a or c would keep fewer than three faces.
  // undo() takes it back.
  bool flip_edge(int32_t a, int32_t c, Undo* undo = nullptr);

  // The triangles around V* = p after (a, b) -> V*: false when one of them
  // degenerates or turns its normal by more than acos(min_normal_cos). Gives the
  // worst shape quality 4 sqrt(3) area / (sum of squared edges), in [0, 1].
  bool collapsed_triangles_ok(int32_t a, int32_t b, const Vec3& p, double min_normal_cos, double& min_quality) const;
  // The same without the turn of the normals: false only when a triangle
  // degenerates. The hierarchy ranks every edge of a level by this, and tries
  // the turn only for the few it reaches unlocked (it holds or fails the same).
  bool collapsed_triangles_shape(int32_t a, int32_t b, const Vec3& p, double& min_quality) const;

 private:
  std::vector<Vec3> pos_;
  std::vector<Face> faces_;
  std::vector<char> face_alive_;
  std::vector<std::vector<int32_t>> vfaces_;
  std::vector<char> boundary_;  // fixed at construction (see the constructor)
  // Records into undo faces fs as they are, and the face lists of their corners.
  void record(const std::vector<int32_t>& fs, Undo& undo) const;
  // Collapses in disjoint parts of the mesh run on several threads at once
  // (hierarchy.cpp): they share only this count.
  struct Count {
    std::atomic<int64_t> value{0};
    Count() = default;
    Count(const Count& o) : value(o.value.load()) {}
    Count& operator=(const Count& o) {
      value.store(o.value.load());
      return *this;
    }
    void add(int64_t d) { value.fetch_add(d, std::memory_order_relaxed); }
  };
  Count alive_faces_;
};

// Index of v in face f (0..2), or -1.
inline int corner_of(const Face& f, int32_t v) {
  return f[0] == v ? 0 : f[1] == v ? 1 : f[2] == v ? 2 : -1;
}

}  // namespace ecmaps

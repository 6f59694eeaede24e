// surface_map: the map of the original surface onto the working mesh, carried
// through every collapse (paper §2.3, steps 2-3 of the level in §2.2).
//
// Each original vertex is either still a vertex of the working mesh, or a point
// (face, barycentric) in one of its faces. At a collapse (a, b) -> V*:
//   flatten the 1-rings of a and b with z^a (other end on +X), V* on the edge
//   for each point in the related faces R_f (and a, b themselves):
//       pick the chart of its side of the split line V*-x of the shared faces
//       locate it among the collapsed triangles of that chart, barycentric there
//   refuse when a point cannot be located or a collapsed triangle inverts;
//   otherwise collapse tentatively, and take it back when the image of an
//   original triangle with a moved corner (or a corner at V* or on its ring)
//   no longer faces the way the working mesh faces there (image_orientation)
//   if the paper's two charts fail, retry with one chart of the merged ring
//   around V* (z^a, then projected along its normal): docs/DESIGN.md decision 1
// Points on feature chains and boundaries are snapped onto the chain's edge, so
// feature vertices end on base edges (§2.5).
#pragma once

#include <functional>
#include <memory>

#include "ecmaps/constraint_graph.h"
#include "ecmaps/mesh.h"
#include "ecmaps/point_locations.h"

namespace ecmaps {

// Why a collapse was refused, for the per-level statistics.
enum class Refusal : int {
  None = 0,
  Topology,     // link condition, valence, pinched boundary, short loop
  FeatureRule,  // §2.5: both ends on chains but not along one, corner removal
  Flip3D,       // a collapsed triangle flips or degenerates in space
  Inverted2D,   // a collapsed triangle inverts in a z^a flattening
  Unlocated,    // a mapped point falls outside every collapsed triangle
  Orientation,  // an original triangle would fold in the star of V*
  SharpTurn,    // the chain vertex to remove turns by more than the corner angle (hierarchy.h)
  BoundaryReach,  // the boundary would pass too far from the boundary vertex to remove (hierarchy.h)
  Count
};
const char* refusal_name(Refusal r);

// A collapse to try: b disappears into a, and a moves to V* = a + t (b - a).
struct CollapseMove {
  int32_t a = -1, b = -1;
  double t = 0;  // 0 for a half-edge collapse into a
  Vec3 target = Vec3::Zero();
  // The caller has run CollapseMesh::collapsed_triangles_ok on this move, with
  // the same min_normal_cos, and the mesh around a and b has not changed since
  // (the hierarchy's locks guarantee it): try_collapse does not run it again.
  bool checked_in_space = false;
};

// What the map did, summed over its workers (counters()).
struct MapCounters {
  int64_t orientation_checks = 0;         // original triangles checked after collapses
  int64_t orientation_unplaced = 0;       // refusals because an image had no reliable outside
  int64_t snapped_points = 0;             // chain points snapped onto their chain edge
  int64_t two_chart_collapses = 0;        // mapped through the z^a charts of both ends (the paper)
  int64_t joint_chart_collapses = 0;      // mapped through one z^a chart of the merged ring (fallback)
  int64_t projected_chart_collapses = 0;  // ... or that ring projected along its normal (last resort)
  int64_t removals = 0;                   // vertex removals (the MAPS baseline scheme)
  int64_t relocations = 0;                // base vertices moved by relax.h
  int64_t flips = 0;                      // base edges flipped by relax.h
  int64_t exact_refusals = 0;             // changes refused because an image read folded by fold_check.h
  void add(const MapCounters& o);
};

// The collapses of one part of a level, run beside those of other parts
// (hierarchy.cpp, docs/DESIGN.md decision 14). Each working vertex belongs to
// one part; its *home* is that part when its whole 1-ring does too, else
// kMixed. A face's home is its corners' common part. A collapse in part P
// writes only P-homed faces, vertices and the points in them; when its check
// would read an image corner homed elsewhere, it is taken back and `deferred`
// is set: the level tries it again after all parts, alone.
struct PartWork {
  static constexpr uint8_t kMixed = 255;
  int worker = 0;    // which scratch space (0 .. workers - 1)
  uint8_t part = 0;  // the part this worker is in
  bool deferred = false;
};

class SurfaceMap {
 public:
  // original_faces: the input, for the per-collapse orientation check.
  SurfaceMap(const MeshView& original, const FeatureGraph& features);

  // Tries the collapse on mesh; on success it is applied to mesh, the map and
  // the constraint graph. On refusal nothing changes.
  // min_normal_cos: the least cosine between a collapsed triangle's normal
  // before and after. With `part`, it runs as a part's collapse (PartWork).
  Refusal try_collapse(CollapseMesh& mesh, const CollapseMove& move, double min_normal_cos, PartWork* part = nullptr);

  // The parallel phase of a level: scratch space for `workers` threads, and the
  // homes of the points from those of the working vertices and faces (as
  // PartWork says), fixed until end_parts. Points move only within their home
  // during the phase, so the homes stay true.
  // Original faces whose images get the exact reading of fold_check.h at
  // every change as well (1: watched; empty: none), parameterize.cpp's rounds.
  void watch(std::vector<uint8_t> faces) { watched_ = std::move(faces); }
  // Every image a change touches gets that exact reading too, watched or not
  // (relax.h: a few moves, each of which could fold an image the test in
  // space passes, and cost a whole round).
  void read_exactly_everywhere(bool on) { exact_everywhere_ = on; }
  void begin_parts(int workers, const std::vector<uint8_t>& vertex_home, const std::vector<uint8_t>& face_home);
  void end_parts();

  // Vertex removal (vertex_removal.h): v's faces give way to fill, a
  // triangulation of its ring; every point of v's faces (and v itself) is
  // located among the new triangles in the z^a chart of v's 1-ring, with the
  // same refusals and orientation check as a collapse. On refusal nothing
  // changes.
  Refusal try_remove(CollapseMesh& mesh, int32_t v, const std::vector<Face>& fill, double min_normal_cos);
  // Relocation (relax.h): interior vertex v moves to chart point c of its
  // ring's z^a chart (the removal chart below), in space to where c lies on
  // its old fan; every point of v's faces (and v itself) is located again in
  // the fan around c, with the same refusals and orientation check as a
  // collapse. On refusal nothing changes.
  Refusal try_relocate(CollapseMesh& mesh, int32_t v, const Vec2& c, double min_normal_cos);
  // Edge flip (relax.h): the two faces on inner edge (a, c), neither a
  // constraint edge, become the two on the other diagonal (b, d). The quad is
  // laid out flat, unfolded across (a, c) (each face keeps its shape), and
  // every point of the two faces is located again there, with the same
  // refusals and orientation check as a collapse. On refusal nothing changes.
  Refusal try_flip(CollapseMesh& mesh, int32_t a, int32_t c, double min_normal_cos);
  // Where chart point c of v's ring (ring and z from removal_chart) lies on
  // v's fan in space; false if c is outside the ring.
  bool relocation_point(const CollapseMesh& mesh, int32_t v, const Ring& ring, const std::vector<Vec2>& z,
                        const Vec2& c, Vec3& out) const;
  // The z^a chart of v's 1-ring that try_remove uses (chains kept straight):
  // ring order as CollapseMesh::ring, z[i] for ring.verts[i], v at the origin.
  bool removal_chart(const CollapseMesh& mesh, int32_t v, Ring& ring, std::vector<Vec2>& z) const;

  // Original vertex -> working face and barycentric (corner order of the face),
  // or face -1 when it is still the working vertex vertex_of(i).
  int32_t point_face(int64_t i) const { return points_.at[i].face; }
  const Eigen::Vector3d& point_bary(int64_t i) const { return points_.at[i].bary; }
  int32_t vertex_of(int64_t i) const { return points_.at[i].vertex_of; }
  // Working vertex -> the original vertex it still coincides with, or -1.
  int32_t origin(int32_t v) const { return points_.origin[v]; }
  // The feature chains and boundaries as they are on the working mesh now.
  const ConstraintGraph& constraints() const { return constraints_; }

  // The signed area of the image of original face f: the triangle through its
  // corners' points on the working mesh, against the outside there (the summed
  // unit normals of the faces holding the corners), relative to its longest
  // edge squared. NaN where those normals cancel (a knife-thin fold).
  double image_orientation(const CollapseMesh& mesh, int64_t f) const;

  // Images over all original faces that are inverted or degenerate (and, in
  // unplaced, the ones without a reliable outside).
  int64_t count_inverted_images(const CollapseMesh& mesh, int64_t& unplaced) const;

  MapCounters counters() const;

 private:
  // One thread's scratch marks and counters.
  class WorkingBase;  // the working mesh as fold_check reads a base (surface_map.cpp)
  struct Worker {
    Worker();
    Worker(Worker&&) noexcept;
    ~Worker();
    std::vector<int32_t> stamp;                    // original face -> checked in this collapse
    std::vector<int32_t> moved_stamp, moved_slot;  // original vertex -> its placement in this collapse
    int32_t stamp_now = 0;
    MapCounters counters;
    std::unique_ptr<WorkingBase> base;  // its fans are laid out once per change checked
  };
  // The exact reading of original face f's image on the working mesh
  // (fold_check.h image_reading, exact only where folded); NaN where it
  // cannot be laid out, and `reached` false when it needed what a part does
  // not own.
  double exact_reading(const CollapseMesh& mesh, int64_t f, Worker& w, bool& reached) const;
  struct Chart;
  struct Placement {
    int32_t point, face;
    Eigen::Vector3d bary;
    int32_t from_face = -1;  // the working face it was in (-1: it was a vertex)
    int32_t chart = -1;      // the chart it went through (its centre vertex)
    // It lay just outside its triangle (within the location slack) and was
    // moved onto it: no longer the affine image of where it was, so the
    // triangles at it are checked, never skipped as affinely mapped.
    bool clamped = false;
  };
  // One change of the working mesh in progress (a collapse, a removal or a
  // relocation): what it touches, so that it is taken back as a whole.
  struct Edit {
    CollapseMesh::Undo undo;                          // the mesh's faces and the moved vertex
    std::vector<std::pair<int32_t, Face>> old_faces;  // the faces that change, as they were (normals)
    ConstraintGraph::Snapshot constraint_before;     // the last entry is the removed vertex's
  };
  // Records the faces and the constraint lists (of `removed` and its chain
  // neighbours) that an edit is about to change.
  void begin_edit(const CollapseMesh& mesh, const std::vector<int32_t>& faces, int32_t removed, Edit& e) const;
  void take_back(CollapseMesh& mesh, const Edit& e);
  // One collapse in progress.
  struct Collapse {
    CollapseMove move;
    Vec3 old_a;
    Edit edit;                      // its faces: R_f before the collapse
    std::vector<int32_t> sources;   // faces whose points move
    std::vector<int32_t> deleted;
  };
  bool build_chart(const CollapseMesh& mesh, int32_t centre, int32_t other, Chart& chart) const;
  static bool fan_oriented(const Chart& chart, double max_turn);
  static bool locate_in_fan(const CollapseMesh& mesh, const Chart& chart, int32_t point, const Vec2& p,
                            std::vector<Placement>& out);
  Refusal two_chart_placements(const CollapseMesh& mesh, const CollapseMove& m, std::vector<Placement>& moved,
                               std::vector<int32_t>& sources) const;
  Refusal locate_all(const CollapseMesh& mesh, const CollapseMove& m, Chart* side_a, Chart& side_b,
                     std::vector<Placement>& out) const;
  Refusal joint_chart_placements(const CollapseMesh& mesh, Collapse& c, std::vector<Placement>& moved, bool projected);
  void commit(CollapseMesh& mesh, Collapse& c);
  // Locates v's own original vertex (at the chart's origin) and every point of
  // v's faces (their old chart positions from old_at) among the triangles `to`
  // (chart corners in their face's corner order), as faces ids[i].
  bool locate_ring_points(const CollapseMesh& mesh, int32_t v, const Ring& ring,
                          const std::function<Vec2(int32_t)>& old_at, const std::vector<std::array<Vec2, 3>>& to,
                          const std::vector<int32_t>& ids, std::vector<Placement>& moved) const;
  // After the mesh changed (a collapse, a removal or a relocation): snaps the
  // moved points onto their chains, puts them in place and checks the images
  // around `changed`; on refusal the points are as before and the caller takes
  // its mesh change back. On success the faces `emptied` give their points to
  // the new places.
  Refusal settle(const CollapseMesh& mesh, std::vector<Placement>& moved, const std::vector<int32_t>& changed,
                 const std::vector<int32_t>& emptied, PartWork* part);
  bool apply_if_oriented(const CollapseMesh& mesh, const Collapse& c, std::vector<Placement>& moved, PartWork* part);
  // The images of the original triangles at the moved points, and at the
  // working vertices whose faces changed, still face the way the mesh does.
  bool orientation_kept(const CollapseMesh& mesh, const std::vector<int32_t>& changed,
                        const std::vector<Placement>& moved, PartWork* part);
  enum class Snap { NotOnChain, OnChain, Snapped, Lost };
  // Puts a point of a feature chain or boundary exactly onto the chain's edge.
  Snap snap_to_chain(const CollapseMesh& mesh, Placement& p, Worker& w);

  const MeshView original_;
  std::vector<VertexKind> original_kind_;
  VertexFaces vertex_faces_;  // each original vertex's faces
  PointLocations points_;
  ConstraintGraph constraints_;
  std::vector<Worker> workers_;     // workers_[0] serves every call without a PartWork
  std::vector<uint8_t> point_home_;  // original vertex -> the part it may be read from (begin_parts)
  std::vector<uint8_t> vertex_home_;  // working vertex -> the part owning its whole fan (begin_parts)
  std::vector<uint8_t> watched_;      // original face -> read exactly at every change (watch)
  bool exact_everywhere_ = false;     // read_exactly_everywhere
  // Unit normals of working vertices (area weighted) and faces, cached for the
  // orientation check. Every mesh change forgets the entries it touches
  // (forget_normals), so a cached normal is always the one the mesh has now:
  // a collapse recomputes a few dozen normals, not every one it reads.
  const Vec3& vertex_normal(const CollapseMesh& mesh, int32_t v) const;
  const Vec3& face_unit_normal(const CollapseMesh& mesh, int32_t f) const;
  // The faces given (their slots, and every corner listed) changed shape.
  void forget_normals(const std::vector<std::pair<int32_t, Face>>& faces);
  mutable std::vector<Vec3> normal_cache_, face_normal_cache_;
  mutable std::vector<int32_t> normal_stamp_, face_normal_stamp_;  // valid when == normal_generation_
  mutable int32_t normal_generation_ = 1;
};

}  // namespace ecmaps

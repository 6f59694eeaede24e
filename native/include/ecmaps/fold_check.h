// fold_check: an exact check of the whole map, from its final arrays alone
// (base mesh, and each original vertex's base face and barycentrics), with
// none of the code that built it. Every original triangle's image is laid out
// in the plane the way the map is read, and its orientation taken there:
//
//   corners in one base face F (a corner on an edge or at a vertex of F counts):
//       F laid out isometrically; the sign of the image's determinant
//   else corners around one base vertex u (each corner in a face of u's fan):
//       u's fan laid out isometrically (angles at u and edge lengths kept, cut
//       at a ring edge in the largest angular gap between the corners), and
//       u's z^a chart as the map reads it (each fan face mapped linearly onto
//       the z^a images of its corners: angles x 2pi / total (pi / total on the
//       boundary), radii to the power a); folded when both are clearly negative
//       around some such u (where several base vertices qualify)
//   else corners apart: the base faces from the first corner's face to the
//       others' (shortest paths across base edges, the faces the triangle's
//       edges cross) unfolded isometrically into one plane; the sign there
//
// "Clearly negative": a determinant below -kFoldTolerance x the image's
// longest side squared, so round-off and images squashed flat at a base vertex
// are not counted. parameterize() reports the count as stats.inverted_images;
// tests/python/invariants.py checks it again with code of its own. The
// interface FoldBase lets the same reading run on another mesh than the
// compact base: the hierarchy's working mesh, where every collapse, removal
// and relocation is checked by this reading too (surface_map.cpp,
// docs/DESIGN.md decision 1).
#pragma once

#include <memory>
#include <unordered_map>

#include "ecmaps/forward_map.h"

namespace ecmaps {

constexpr double kFoldTolerance = 1e-3;
// The bary weight at or below which a corner is not in a base face's vertex:
// the one tolerance of forward_map.h, so that the check and the inverse side
// agree on which points sit on a base vertex or edge.
constexpr double kBaryZero = kBaryTolerance;

// What the check reads of a base: the compact base domain, or the working
// mesh of the hierarchy. A reading may find part of the base out of its
// reach (a part's collapse, decision 14): faces_around and fan then give no
// faces, across gives -1, and the caller does not trust the reading.
class FoldBase {
 public:
  struct FanLayout;  // a vertex's fan laid out around it, built once per vertex (fold_check.cpp)
  FoldBase();
  virtual ~FoldBase();
  const FanLayout& fan_layout(int32_t u) const;
  // Drops the fans laid out so far: the base they were read from changed.
  void forget_fans() const;
  virtual Face face(int32_t f) const = 0;
  virtual Vec3 position(int32_t v) const = 0;
  virtual int32_t across(int32_t f, int k) const = 0;  // the face across edge (f[k], f[k+1]), or -1
  virtual const std::vector<int32_t>& faces_around(int32_t u) const = 0;  // in any order
  // u's faces counter-clockwise, and whether they close around it.
  virtual void fan(int32_t u, std::vector<int32_t>& faces, bool& closed) const = 0;

 private:
  // Laid-out fans by vertex, as slots of a pool that keeps its arrays from
  // one change checked to the next (forget_fans empties the index only).
  mutable std::unordered_map<int32_t, int32_t> fan_slot_;
  mutable std::vector<std::unique_ptr<FanLayout>> fan_pool_;
};

// One corner of an image: a base face holding it and its barycentrics there
// (a point of the base, forward_map.h).
using ImageCorner = SurfacePoint;

enum class FoldLayout { OneFace, AroundVertex, AcrossFaces, Unreached };

// The relative orientation of one image where it is laid out (fold_check.h
// above; below -kFoldTolerance: folded), or NaN when it cannot be laid out.
// With only_if_folded, the value is exact only when the image is folded
// (below -kFoldTolerance); otherwise it is some reading at or above that,
// found with less work (a collapse's check needs no more).
double image_reading(const FoldBase& base, const std::array<ImageCorner, 3>& corners, FoldLayout& layout,
                     bool only_if_folded = false);

struct FoldCheck {
  int64_t in_one_face = 0;     // triangles laid out in one base face
  int64_t around_vertex = 0;   // ... in one base vertex's fan
  int64_t across_faces = 0;    // ... along a path of base faces
  int64_t unreached = 0;       // corners too far apart to unfold (not judged)
  int64_t folded = 0;          // clearly negative where they are laid out
  double worst = 0;            // the most negative relative determinant
  std::vector<int32_t> folded_faces;  // the original faces that fold
};

// Polls progress (stage "fold_check"): a cancel throws CancelledError. On
// `threads` cores (0: every core); the result is the same for any number.
FoldCheck check_folds(const MeshView& original, const MeshView& base, const int32_t* vertex_face,
                      const double* vertex_bary, const Progress& progress = {}, int threads = 0);

}  // namespace ecmaps

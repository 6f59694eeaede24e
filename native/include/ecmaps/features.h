// features: the feature-edge graph of §2.5. Feature edges come from a list of
// vertex pairs (Blender seams) or from a dihedral angle: an edge is a feature
// when its two face normals differ by more than the angle (the convention of
// Blender's Select Sharp Edges). Boundary edges join the same graph, since the
// paper's half-edge rules keep boundary loops exactly as they keep features.
//
//   constraint edges = feature edges  U  boundary edges
//   kind(v) = interior  (no constraint edge)
//             chain     (exactly two: v lies inside a chain or a boundary loop)
//             corner    (one, or three and more: a chain end; never removed)
#pragma once

#include "ecmaps/common.h"

namespace ecmaps {

enum class VertexKind : uint8_t { Interior = 0, Chain = 1, Corner = 2 };

struct FeatureOptions {
  // Explicit feature edges as vertex pairs (any order); need not be sorted.
  std::vector<std::array<int32_t, 2>> edges;
  // Dihedral angle in degrees; kOff (common.h) disables angle detection.
  double angle_degrees = kOff;
};

struct FeatureGraph {
  // constraint_neighbours[v]: the vertices joined to v by a constraint edge.
  std::vector<std::vector<int32_t>> constraint_neighbours;
  std::vector<VertexKind> kind;
  int64_t feature_edges = 0;
  int64_t boundary_edges = 0;
  int64_t corners = 0;
};

// Throws InvalidMeshError when a listed feature edge is not an edge of the mesh.
FeatureGraph build_features(const MeshView& mesh, const FeatureOptions& options, const Progress& progress = {});

inline VertexKind kind_from_degree(size_t constraint_degree) {
  return constraint_degree == 0   ? VertexKind::Interior
         : constraint_degree == 2 ? VertexKind::Chain
                                  : VertexKind::Corner;
}

}  // namespace ecmaps

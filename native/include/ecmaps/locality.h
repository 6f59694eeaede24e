// locality: the order in which the hierarchy holds the mesh (a data layout,
// not a stage of the paper). The collapses of §2.2 jump about the surface in
// priority order and each reads the 1-rings, faces and mapped points around
// one edge; with vertices numbered along a space-filling (Morton) curve those
// lie close together in memory, and the parts of a level (docs/DESIGN.md
// decision 14) write disjoint stretches of each array.
//
//   spatial_order(mesh): vertices sorted by the Morton code of their position
//       (ties by id), faces by their lowest new vertex id (stable); below
//       kSpatialOrderMinVertices the caller's order, unchanged (the working
//       set fits in cache, and the result stays exactly the caller-order one)
//   reordered(features): the feature graph in the new vertex ids
//
// parameterize() works in this order and maps every result back to the
// caller's ids, so nothing outside it sees the order.
#pragma once

#include "ecmaps/features.h"

namespace ecmaps {

constexpr int64_t kSpatialOrderMinVertices = int64_t(1) << 16;

struct SpatialOrder {
  std::vector<int32_t> vertex_order;  // new id -> caller's vertex id
  std::vector<int32_t> vertex_rank;   // caller's vertex id -> new id
  std::vector<int32_t> face_order;    // new face id -> caller's face id
  std::vector<double> vertices;       // the mesh in the new order
  std::vector<int32_t> faces;
  MeshView view() const {
    return {vertices.data(), int64_t(vertex_order.size()), faces.data(), int64_t(face_order.size())};
  }
};

SpatialOrder spatial_order(const MeshView& mesh);
FeatureGraph reordered(const FeatureGraph& features, const SpatialOrder& order);

}  // namespace ecmaps

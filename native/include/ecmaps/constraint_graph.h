// constraint_graph: the feature chains and boundary loops on the working mesh
// (paper §2.5), kept in step with its changes. It starts as the input's
// feature graph (features.h); a half-edge collapse or a removal of a chain
// vertex v splices v out of its chain (x - v - y becomes x - y), which is the
// only way the graph changes: chains only shorten along themselves, corners
// stay. An edit that may be taken back snapshots the lists it will change.
#pragma once

#include <algorithm>
#include <utility>

#include "ecmaps/features.h"

namespace ecmaps {

class ConstraintGraph {
 public:
  explicit ConstraintGraph(std::vector<std::vector<int32_t>> neighbours) : neighbours_(std::move(neighbours)) {}

  // The vertices joined to v by a constraint edge.
  const std::vector<int32_t>& neighbours(int32_t v) const { return neighbours_[v]; }
  VertexKind kind(int32_t v) const { return kind_from_degree(neighbours_[v].size()); }
  bool has_edge(int32_t u, int32_t v) const {
    return std::find(neighbours_[u].begin(), neighbours_[u].end(), v) != neighbours_[u].end();
  }
  // Chain vertex v's neighbour other than u.
  int32_t other(int32_t v, int32_t u) const { return neighbours_[v][0] == u ? neighbours_[v][1] : neighbours_[v][0]; }

  // Chain vertex v leaves its chain x - v - y, which becomes the edge x - y.
  void splice_out(int32_t v) {
    const int32_t x = neighbours_[v][0], y = neighbours_[v][1];
    std::replace(neighbours_[x].begin(), neighbours_[x].end(), v, y);
    std::replace(neighbours_[y].begin(), neighbours_[y].end(), v, x);
    neighbours_[v].clear();
  }

  // The lists a splice of `removed` would change (its neighbours' first, its
  // own last), to put back with restore.
  using Snapshot = std::vector<std::pair<int32_t, std::vector<int32_t>>>;
  void snapshot(int32_t removed, Snapshot& out) const {
    out.clear();
    for (int32_t v : neighbours_[removed]) out.push_back({v, neighbours_[v]});
    out.push_back({removed, neighbours_[removed]});
  }
  void restore(const Snapshot& s) {
    for (const auto& [v, l] : s) neighbours_[v] = l;
  }

 private:
  std::vector<std::vector<int32_t>> neighbours_;
};

}  // namespace ecmaps

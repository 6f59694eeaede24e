// loop_smooth: Loop subdivision and limit positions with OpenSubdiv Far (§4).
#include "ecmaps/loop_smooth.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace ecmaps {
namespace {

using namespace OpenSubdiv;

// The primvar type PrimvarRefiner interpolates.
struct Point {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const Point& s, float w) { p[0] += w * s.p[0], p[1] += w * s.p[1], p[2] += w * s.p[2]; }
};

constexpr float kInfinitelySharp = 10.0f;  // Sdc::Crease::SHARPNESS_INFINITE

// One number per vertex, for a limit point's shares of the control points.
struct Share {
  double x;
  void Clear(void* = nullptr) { x = 0; }
  void AddWithWeight(const Share& s, float w) { x += w * s.x; }
};

// The refiner of mesh m with o's creases and corners, refined `levels` times
// (0: the control mesh itself, for its limit).
std::unique_ptr<Far::TopologyRefiner> make_refiner(const MeshView& m, const LoopOptions& o, int levels) {
  std::vector<int> verts_per_face(m.num_faces, 3);
  std::vector<Far::Index> indices(m.faces, m.faces + 3 * m.num_faces);
  std::vector<Far::Index> crease_pairs;
  for (const auto& e : o.creases) crease_pairs.insert(crease_pairs.end(), {e[0], e[1]});
  std::vector<float> crease_weights(o.creases.size(), kInfinitelySharp);
  std::vector<Far::Index> corner_ids(o.corners.begin(), o.corners.end());
  std::vector<float> corner_weights(o.corners.size(), kInfinitelySharp);

  Far::TopologyDescriptor desc;
  desc.numVertices = int(m.num_vertices);
  desc.numFaces = int(m.num_faces);
  desc.numVertsPerFace = verts_per_face.data();
  desc.vertIndicesPerFace = indices.data();
  desc.numCreases = int(o.creases.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  desc.numCorners = int(o.corners.size());
  desc.cornerVertexIndices = corner_ids.data();
  desc.cornerWeights = corner_weights.data();

  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(Sdc::SCHEME_LOOP, sdc)));
  if (!refiner) throw InvalidMeshError("OpenSubdiv refused the mesh topology");
  Far::TopologyRefiner::UniformOptions uniform(levels);
  uniform.fullTopologyInLastLevel = true;  // Limit() needs the last level's full topology
  refiner->RefineUniform(uniform);
  return refiner;
}

// The points of the last level of a refiner made by make_refiner(levels):
// `control` (the level-0 values) interpolated level by level, then (limit)
// each taken to its Loop limit.
template <class T>
std::vector<T> refined_points(const Far::TopologyRefiner& refiner, const std::vector<T>& control, int levels, bool limit) {
  std::vector<T> buffer(refiner.GetNumVerticesTotal());
  std::copy(control.begin(), control.end(), buffer.begin());
  Far::PrimvarRefiner primvar(refiner);
  T* src = buffer.data();
  for (int level = 1; level <= levels; ++level) {
    T* dst = src + refiner.GetLevel(level - 1).GetNumVertices();
    primvar.Interpolate(level, src, dst);
    src = dst;
  }
  const int last = refiner.GetLevel(levels).GetNumVertices();
  std::vector<T> out(static_cast<size_t>(last));
  if (limit) {
    T* dst = out.data();  // Limit() takes its buffers by reference
    primvar.Limit(src, dst);
  } else {
    std::copy(src, src + last, out.begin());
  }
  return out;
}

std::vector<Point> points_of(const double* xyz, int64_t n) {
  std::vector<Point> out(static_cast<size_t>(n));
  for (int64_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) out[v].p[k] = xyz[3 * v + k];
  return out;
}

std::vector<int32_t> last_faces(const Far::TopologyRefiner& refiner, int levels) {
  const Far::TopologyLevel& last = refiner.GetLevel(levels);
  std::vector<int32_t> faces;
  faces.reserve(3 * size_t(last.GetNumFaces()));
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    Far::ConstIndexArray fv = last.GetFaceVertices(f);
    for (int k = 0; k < 3; ++k) faces.push_back(fv[k]);
  }
  return faces;
}

std::vector<double> flat(const std::vector<Point>& points) {
  std::vector<double> out(3 * points.size());
  for (size_t v = 0; v < points.size(); ++v)
    for (int k = 0; k < 3; ++k) out[3 * v + k] = points[v].p[k];
  return out;
}

}  // namespace

LoopResult loop_subdivide(const MeshView& m, const LoopOptions& o) {
  std::unique_ptr<Far::TopologyRefiner> refiner = make_refiner(m, o, o.levels);
  LoopResult out;
  out.vertices = flat(refined_points(*refiner, points_of(m.vertices, m.num_vertices), o.levels, o.limit));
  out.faces = last_faces(*refiner, o.levels);
  return out;
}

struct LoopLimit::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  int64_t num_vertices;
  int levels;  // refinement before the limit (0: the limit of the control mesh itself)
  int fit_steps = 0;
  std::unique_ptr<Far::TopologyRefiner> control_refiner;  // with fit_steps and levels: the control mesh's limit
  // The control mesh's topology, for influence()'s neighbourhoods.
  std::vector<int32_t> faces;
  VertexFaces faces_at;  // each control vertex's faces
  std::vector<std::vector<int32_t>> creases_at;  // per vertex: the crease edges (into options.creases) at it
  std::vector<char> corner;                       // per vertex
  LoopOptions options;
  std::vector<int32_t> last_faces;  // the faces of the last level (the control faces when levels is 0)
  // With fit_steps, a point's shares are read off its neighbours' columns:
  // each column found once (per kind: the control limit's, the last level's).
  mutable std::mutex columns_lock;
  mutable std::unordered_map<int64_t, std::vector<std::pair<int32_t, double>>> columns;

  // The control faces touching any of `verts`, and the corners of `fs`, sorted and once each.
  std::vector<int32_t> faces_touching(const std::vector<int32_t>& verts) const {
    std::vector<int32_t> out;
    for (int32_t u : verts)
      out.insert(out.end(), faces_at.around.begin() + faces_at.begin(u), faces_at.around.begin() + faces_at.end(u));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  std::vector<int32_t> corners_of(const std::vector<int32_t>& fs) const {
    std::vector<int32_t> out;
    for (int32_t f : fs) out.insert(out.end(), faces.begin() + 3 * f, faces.begin() + 3 * f + 3);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
};

LoopLimit::LoopLimit(const MeshView& control, const LoopOptions& o, int refine_levels, int fit_steps)
    : impl_(new Impl{make_refiner(control, o, refine_levels), control.num_vertices, refine_levels, fit_steps, nullptr,
                     std::vector<int32_t>(control.faces, control.faces + 3 * control.num_faces), {}, {}, {}, o, {}, {}, {}}) {
  Impl& m = *impl_;
  if (fit_steps > 0 && refine_levels > 0) m.control_refiner = make_refiner(control, o, 0);
  m.last_faces = refine_levels == 0 ? m.faces : ecmaps::last_faces(*m.refiner, refine_levels);
  m.creases_at.resize(size_t(m.num_vertices));
  for (size_t e = 0; e < o.creases.size(); ++e)
    for (int32_t u : o.creases[e]) m.creases_at[size_t(u)].push_back(int32_t(e));
  m.corner.assign(size_t(m.num_vertices), 0);
  for (int32_t c : o.corners) m.corner[size_t(c)] = 1;
  m.faces_at = vertex_faces(m.faces.data(), int64_t(m.faces.size() / 3), m.num_vertices);
}
LoopLimit::~LoopLimit() = default;

std::vector<double> LoopLimit::fitted(const std::vector<double>& points) const {
  const Impl& m = *impl_;
  std::vector<double> control = points;
  const Far::TopologyRefiner& at_control = m.control_refiner ? *m.control_refiner : *m.refiner;
  for (int step = 0; step < m.fit_steps; ++step) {  // C += S - L C
    const std::vector<double> limit = flat(refined_points(at_control, points_of(control.data(), m.num_vertices), 0, true));
    for (size_t i = 0; i < control.size(); ++i) control[i] += points[i] - limit[i];
  }
  return control;
}

std::vector<double> LoopLimit::positions(const std::vector<double>& points) const {
  const std::vector<double> control = fitted(points);
  return flat(refined_points(*impl_->refiner, points_of(control.data(), impl_->num_vertices), impl_->levels, true));
}

const std::vector<int32_t>& LoopLimit::faces() const { return impl_->last_faces; }

int LoopLimit::levels() const { return impl_->levels; }

namespace {

// The limit of a unit impulse at control vertex v, refined `levels` first,
// on `faces` of m alone (sorted), as a mesh of its own: its vertices
// numbered `first` first, then in the order the faces meet them; the crease
// edges passed are those with an end in `crease_ends` (each an edge of these
// faces: OpenSubdiv warns of a crease on an edge it does not have).
struct LocalLimit {
  std::unordered_map<int32_t, int32_t> local;  // control vertex -> local number
  std::vector<int32_t> global;                 // local number -> control vertex
  std::vector<int32_t> faces;                  // the last level's faces, locally numbered
  std::vector<Share> limit;                    // the impulse's limit at the last level's vertices
};

template <class Impl>
LocalLimit local_limit(const Impl& m, int32_t v, const std::vector<int32_t>& first, const std::vector<int32_t>& faces,
                       const std::vector<int32_t>& crease_ends, int levels) {
  LocalLimit out;
  auto id = [&](int32_t u) {
    auto [it, added] = out.local.emplace(u, int32_t(out.global.size()));
    if (added) out.global.push_back(u);
    return it->second;
  };
  for (int32_t u : first) id(u);
  std::vector<int32_t> control_faces;
  for (int32_t f : faces)
    for (int k = 0; k < 3; ++k) control_faces.push_back(id(m.faces[3 * size_t(f) + k]));
  std::vector<char> end(out.global.size(), 0);
  for (int32_t u : crease_ends) end[size_t(out.local[u])] = 1;
  LoopOptions o;
  for (size_t i = 0; i < out.global.size(); ++i) {
    for (int32_t e : m.creases_at[size_t(out.global[i])]) {
      const auto& c = m.options.creases[size_t(e)];
      const int32_t other = c[0] == out.global[i] ? c[1] : c[0];
      auto it = out.local.find(other);
      if (it == out.local.end() || size_t(it->second) <= i) continue;  // not here, or taken from its other end
      if (end[i] || end[size_t(it->second)]) o.creases.push_back({int32_t(i), it->second});
    }
    if (m.corner[size_t(out.global[i])]) o.corners.push_back(int32_t(i));
  }
  const std::vector<double> no_positions(3 * out.global.size(), 0.0);
  const MeshView mesh{no_positions.data(), int64_t(out.global.size()), control_faces.data(), int64_t(faces.size())};
  std::unique_ptr<Far::TopologyRefiner> refiner = make_refiner(mesh, o, levels);
  std::vector<Share> impulse(out.global.size(), Share{0.0});
  impulse[size_t(out.local[v])].x = 1.0;
  out.limit = refined_points(*refiner, impulse, levels, true);
  out.faces = levels == 0 ? control_faces : last_faces(*refiner, levels);
  return out;
}

}  // namespace

// The shares of point v's move in the limit points: the column of the
// limit's linear map (control_influence, refined_influence), and with
// fit_steps the columns of the control points that fitting moves with v.
std::vector<std::pair<int32_t, double>> LoopLimit::influence(int32_t v) const {
  const Impl& m = *impl_;
  if (m.fit_steps == 0) return m.levels > 0 ? refined_influence(v) : control_influence(v);
  // refined: the last level's column, else the control limit's (the same without levels).
  auto column = [&](int32_t u, bool refined) {
    refined = refined && m.levels > 0;
    const int64_t key = 2 * int64_t(u) + refined;
    {
      std::lock_guard<std::mutex> hold(m.columns_lock);
      auto it = m.columns.find(key);
      if (it != m.columns.end()) return it->second;
    }
    std::vector<std::pair<int32_t, double>> c = refined ? refined_influence(u) : control_influence(u);
    std::lock_guard<std::mutex> hold(m.columns_lock);
    return m.columns.emplace(key, std::move(c)).first->second;
  };
  // The fitted control points C_K = sum_{j <= K} (I - L)^j S: point v moves
  // them by that sum applied to a unit move of v, and the limit by each
  // moved control point's column.
  std::map<int32_t, double> moved{{v, 1.0}}, term{{v, 1.0}};
  for (int step = 0; step < m.fit_steps; ++step) {
    std::map<int32_t, double> next = term;
    for (const auto& [u, x] : term)
      for (const auto& [w, share] : column(u, false)) next[w] -= x * share;
    term = std::move(next);
    for (const auto& [u, x] : term) moved[u] += x;
  }
  std::map<int32_t, double> shares;
  for (const auto& [u, x] : moved)
    for (const auto& [w, share] : column(u, true)) shares[w] += x * share;
  std::vector<std::pair<int32_t, double>> out;
  for (const auto& [w, share] : shares)
    if (share != 0) out.push_back({w, share});
  return out;
}

// A limit point depends on its control point and that point's ring (Loop's
// limit masks), so v moves the limit points of v and its ring only. Their
// shares come from OpenSubdiv's Limit of a unit impulse at v on the faces
// around v's ring alone: there each of those points has all its faces, edge
// tags and boundary as in the whole mesh, so its mask is the same (the
// neighbourhood's own border, two edges out, is nobody's ring that counts).
// O(ring) instead of a limit of the whole mesh per vertex.
std::vector<std::pair<int32_t, double>> LoopLimit::control_influence(int32_t v) const {
  const Impl& m = *impl_;
  // v's closed ring (v first), then every face touching it.
  std::vector<int32_t> ring{v};
  for (int32_t f : m.faces_touching({v}))
    for (int k = 0; k < 3; ++k) ring.push_back(m.faces[3 * size_t(f) + k]);
  std::sort(ring.begin() + 1, ring.end());
  ring.erase(std::unique(ring.begin() + 1, ring.end()), ring.end());
  ring.erase(std::remove(ring.begin() + 1, ring.end(), v), ring.end());
  const LocalLimit l = local_limit(m, v, ring, m.faces_touching(ring), ring, 0);
  std::vector<std::pair<int32_t, double>> out;
  for (size_t i = 0; i < ring.size(); ++i)  // the points whose whole ring is here
    if (l.limit[i].x != 0) out.push_back({l.global[i], l.limit[i].x});
  std::sort(out.begin(), out.end());
  return out;
}

// With refinement first, the limit surface over a control face depends on the
// control points of its corners' rings, so v moves the refined limit points
// of the faces touching v's closed ring (A). Each of those faces is exact in
// the neighbourhood of every face touching its corners, that is of every
// face touching A's vertices: refined there (uniform refinement numbers the
// 4^levels children of a face after its parent's number, corners in the
// parent's order), a child of a face of A is the whole mesh's child of the
// same number, corner for corner.
std::vector<std::pair<int32_t, double>> LoopLimit::refined_influence(int32_t v) const {
  const Impl& m = *impl_;
  const std::vector<int32_t> moved_faces = m.faces_touching(m.corners_of(m.faces_touching({v})));  // A
  const std::vector<int32_t> reach = m.corners_of(moved_faces);
  const std::vector<int32_t> faces = m.faces_touching(reach);
  const LocalLimit l = local_limit(m, v, {}, faces, reach, m.levels);
  const int64_t children = int64_t(1) << (2 * m.levels);
  std::unordered_map<int32_t, double> shares;
  for (size_t lf = 0; lf < faces.size(); ++lf) {
    if (!std::binary_search(moved_faces.begin(), moved_faces.end(), faces[lf])) continue;
    for (int64_t c = 0; c < children; ++c) {
      const int64_t j = int64_t(lf) * children + c, J = int64_t(faces[lf]) * children + c;
      for (int k = 0; k < 3; ++k) {
        const double x = l.limit[size_t(l.faces[3 * size_t(j) + k])].x;
        if (x != 0) shares[m.last_faces[3 * size_t(J) + k]] = x;
      }
    }
  }
  std::vector<std::pair<int32_t, double>> out(shares.begin(), shares.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ecmaps

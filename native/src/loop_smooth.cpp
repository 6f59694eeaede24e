// loop_smooth: Loop subdivision and limit positions with OpenSubdiv Far (§4).
#include "ecmaps/loop_smooth.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <memory>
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

}  // namespace

LoopResult loop_subdivide(const MeshView& m, const LoopOptions& o) {
  std::unique_ptr<Far::TopologyRefiner> refiner = make_refiner(m, o, o.levels);

  std::vector<Point> buffer(refiner->GetNumVerticesTotal());
  for (int64_t v = 0; v < m.num_vertices; ++v)
    for (int k = 0; k < 3; ++k) buffer[v].p[k] = m.vertices[3 * v + k];
  Far::PrimvarRefiner primvar(*refiner);
  Point* src = buffer.data();
  for (int level = 1; level <= o.levels; ++level) {
    Point* dst = src + refiner->GetLevel(level - 1).GetNumVertices();
    primvar.Interpolate(level, src, dst);
    src = dst;
  }
  const Far::TopologyLevel& last = refiner->GetLevel(o.levels);
  std::vector<Point> limit;
  if (o.limit) {
    limit.resize(last.GetNumVertices());
    Point* dst = limit.data();  // Limit() takes its buffers by reference
    primvar.Limit(src, dst);
    src = dst;
  }
  LoopResult out;
  out.vertices.resize(3 * size_t(last.GetNumVertices()));
  for (int v = 0; v < last.GetNumVertices(); ++v)
    for (int k = 0; k < 3; ++k) out.vertices[3 * v + k] = src[v].p[k];
  out.faces.reserve(3 * size_t(last.GetNumFaces()));
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    Far::ConstIndexArray fv = last.GetFaceVertices(f);
    for (int k = 0; k < 3; ++k) out.faces.push_back(fv[k]);
  }
  return out;
}

struct LoopLimit::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  int64_t num_vertices;
  // The control mesh's topology, for influence()'s neighbourhoods.
  std::vector<int32_t> faces;
  std::vector<int64_t> start;    // vertex v's faces: around[start[v] .. start[v+1])
  std::vector<int32_t> around;
  std::vector<std::vector<int32_t>> creases_at;  // per vertex: the crease edges (into options.creases) at it
  std::vector<char> corner;                       // per vertex
  LoopOptions options;
};

LoopLimit::LoopLimit(const MeshView& control, const LoopOptions& o)
    : impl_(new Impl{make_refiner(control, o, 0), control.num_vertices,
                     std::vector<int32_t>(control.faces, control.faces + 3 * control.num_faces), {}, {}, {}, {}, o}) {
  Impl& m = *impl_;
  m.creases_at.resize(size_t(m.num_vertices));
  for (size_t e = 0; e < o.creases.size(); ++e)
    for (int32_t u : o.creases[e]) m.creases_at[size_t(u)].push_back(int32_t(e));
  m.corner.assign(size_t(m.num_vertices), 0);
  for (int32_t c : o.corners) m.corner[size_t(c)] = 1;
  m.start.assign(size_t(m.num_vertices) + 1, 0);
  for (int32_t x : m.faces) ++m.start[size_t(x) + 1];
  for (int64_t v = 0; v < m.num_vertices; ++v) m.start[v + 1] += m.start[v];
  m.around.resize(m.faces.size());
  std::vector<int64_t> fill(m.start.begin(), m.start.end() - 1);
  for (size_t f = 0; f < m.faces.size() / 3; ++f)
    for (int k = 0; k < 3; ++k) m.around[size_t(fill[m.faces[3 * f + k]]++)] = int32_t(f);
}
LoopLimit::~LoopLimit() = default;

std::vector<double> LoopLimit::positions(const std::vector<double>& control) const {
  std::vector<Point> src(size_t(impl_->num_vertices)), dst(src.size());
  for (size_t v = 0; v < src.size(); ++v)
    for (int k = 0; k < 3; ++k) src[v].p[k] = control[3 * v + k];
  Far::PrimvarRefiner(*impl_->refiner).Limit(src, dst);
  std::vector<double> out(3 * src.size());
  for (size_t v = 0; v < dst.size(); ++v)
    for (int k = 0; k < 3; ++k) out[3 * v + k] = dst[v].p[k];
  return out;
}

// A limit point depends on its control point and that point's ring (Loop's
// limit masks), so v moves the limit points of v and its ring only. Their
// shares come from OpenSubdiv's Limit of a unit impulse at v on the faces
// around v's ring alone: there each of those points has all its faces, edge
// tags and boundary as in the whole mesh, so its mask is the same (the
// neighbourhood's own border, two edges out, is nobody's ring that counts).
// O(ring) instead of a limit of the whole mesh per vertex.
std::vector<std::pair<int32_t, double>> LoopLimit::influence(int32_t v) const {
  const Impl& m = *impl_;
  auto faces_of = [&](int32_t u) { return std::make_pair(m.around.begin() + m.start[u], m.around.begin() + m.start[u + 1]); };
  // v's closed ring, then every face touching it.
  std::vector<int32_t> ring{v};
  for (auto [b, e] = faces_of(v); b != e; ++b)
    for (int k = 0; k < 3; ++k) ring.push_back(m.faces[3 * size_t(*b) + k]);
  std::sort(ring.begin() + 1, ring.end());
  ring.erase(std::unique(ring.begin() + 1, ring.end()), ring.end());
  ring.erase(std::remove(ring.begin() + 1, ring.end(), v), ring.end());
  std::vector<int32_t> faces;
  for (int32_t u : ring)
    for (auto [b, e] = faces_of(u); b != e; ++b) faces.push_back(*b);
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  // The neighbourhood as a mesh of its own, its vertices numbered in order met (v first).
  std::unordered_map<int32_t, int32_t> local;
  std::vector<int32_t> global, local_faces;
  auto id = [&](int32_t u) {
    auto [it, added] = local.emplace(u, int32_t(global.size()));
    if (added) global.push_back(u);
    return it->second;
  };
  for (int32_t u : ring) id(u);
  for (int32_t f : faces)
    for (int k = 0; k < 3; ++k) local_faces.push_back(id(m.faces[3 * size_t(f) + k]));
  LoopOptions o;  // the creases at the ring's points (the only ones that count, and edges of these faces) and corners
  for (size_t i = 0; i < global.size(); ++i) {
    for (int32_t e : m.creases_at[size_t(global[i])]) {
      const auto& c = m.options.creases[size_t(e)];
      const int32_t other = c[0] == global[i] ? c[1] : c[0];
      auto it = local.find(other);
      if (it == local.end() || size_t(it->second) <= i) continue;  // not here, or taken from its other end
      // Two points two edges out may be joined outside these faces: OpenSubdiv
      // would warn of a crease on an edge it does not have.
      if (i < ring.size() || size_t(it->second) < ring.size()) o.creases.push_back({int32_t(i), it->second});
    }
    if (m.corner[size_t(global[i])]) o.corners.push_back(int32_t(i));
  }
  const std::vector<double> no_positions(3 * global.size(), 0.0);
  const MeshView mesh{no_positions.data(), int64_t(global.size()), local_faces.data(), int64_t(faces.size())};
  std::unique_ptr<Far::TopologyRefiner> refiner = make_refiner(mesh, o, 0);
  std::vector<Share> src(global.size(), Share{0.0}), dst(src.size());
  src[0].x = 1.0;
  Far::PrimvarRefiner(*refiner).Limit(src, dst);
  std::vector<std::pair<int32_t, double>> out;
  for (size_t i = 0; i < ring.size(); ++i)  // the points whose whole ring is here
    if (dst[i].x != 0) out.push_back({global[i], dst[i].x});
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ecmaps

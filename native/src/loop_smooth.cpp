// loop_smooth: Loop subdivision and limit positions with OpenSubdiv Far (§4).
#include "ecmaps/loop_smooth.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <memory>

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
};

LoopLimit::LoopLimit(const MeshView& control, const LoopOptions& o)
    : impl_(new Impl{make_refiner(control, o, 0), control.num_vertices}) {}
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

std::vector<std::pair<int32_t, double>> LoopLimit::influence(int32_t v) const {
  std::vector<Share> src(size_t(impl_->num_vertices), Share{0.0}), dst(src.size());
  src[size_t(v)].x = 1.0;
  Far::PrimvarRefiner(*impl_->refiner).Limit(src, dst);
  std::vector<std::pair<int32_t, double>> out;
  for (size_t u = 0; u < dst.size(); ++u)
    if (dst[u].x != 0) out.push_back({int32_t(u), dst[u].x});
  return out;
}

}  // namespace ecmaps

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

}  // namespace

LoopResult loop_subdivide(const MeshView& m, const LoopOptions& o) {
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
  Far::TopologyRefiner::UniformOptions uniform(o.levels);
  uniform.fullTopologyInLastLevel = true;  // Limit() needs the last level's full topology
  refiner->RefineUniform(uniform);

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

}  // namespace ecmaps

// parameterize: the forward pipeline of §2. See parameterize.h.
#include "ecmaps/parameterize.h"

#include "ecmaps/fold_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ecmaps/geometry.h"
#include "ecmaps/locality.h"
#include "ecmaps/quadric.h"
#include "ecmaps/relax.h"
#include "ecmaps/threads.h"

namespace ecmaps {
namespace {

class StageClock {
 public:
  explicit StageClock(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  // A stage run again (a round of build_base) adds to its time.
  void lap(const char* stage) {
    auto now = std::chrono::steady_clock::now();
    const double seconds = seconds_between(last_, now);
    auto it = std::find_if(out_.begin(), out_.end(), [&](const auto& e) { return e.first == stage; });
    if (it != out_.end())
      it->second += seconds;
    else
      out_.push_back({stage, seconds});
    last_ = now;
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Rounds of the hierarchy with the exact check for more images, at most (the
// first around the folds, the last for every image), and the rings of
// original faces around each folded one that the first watches.
constexpr int kFoldRounds = 2;
constexpr int kFoldWatchRings = 2;

// "1 face", "2 faces": the counts in the warnings.
std::string faces_text(int64_t n) { return std::to_string(n) + (n == 1 ? " face" : " faces"); }

// Adds to `watched` the faces within `rings` vertex rings of the faces given.
void watch_around(const MeshView& mesh, const std::vector<int32_t>& faces, int rings, std::vector<uint8_t>& watched) {
  std::vector<uint8_t> near_vertex(mesh.num_vertices, 0);
  for (int32_t f : faces) {
    watched[f] = 1;
    for (int32_t v : mesh.face(f)) near_vertex[v] = 1;
  }
  for (int r = 0; r < rings; ++r) {
    std::vector<int32_t> grown;
    for (int64_t f = 0; f < mesh.num_faces; ++f) {
      const Face t = mesh.face(f);
      if (watched[f] || !(near_vertex[t[0]] || near_vertex[t[1]] || near_vertex[t[2]])) continue;
      watched[f] = 1;
      grown.push_back(int32_t(f));
    }
    for (int32_t f : grown)
      for (int32_t v : mesh.face(f)) near_vertex[v] = 1;
  }
}

// One build of the base and the map: the hierarchy on the reordered mesh,
// relax, and the result compacted into `out` in the caller's ids (its
// stats are those of this build). `watched` (caller's face ids, empty: none):
// the images checked exactly at every change.
void build_base(const MeshView& mesh, const ParameterizeOptions& options, const HierarchyOptions& ho,
                double bbox_diagonal, const SpatialOrder& order, const FeatureGraph& local_features,
                const std::vector<uint8_t>& watched, Parameterization& out, StageClock& clock,
                const Progress& progress) {
  ParameterizeStats& st = out.stats;
  const MeshView local = order.view();
  progress.report("quadric", 0.0);
  std::vector<Quadric> quadrics =
      vertex_quadrics(local, local_features.constraint_neighbours, options.constraint_weight, progress);
  clock.lap("quadric");

  progress.report("hierarchy", 0.0);
  auto working_ptr = std::make_unique<CollapseMesh>(local);
  CollapseMesh& working = *working_ptr;
  clock.lap("working_mesh");
  progress.tick("hierarchy");
  auto map_ptr = std::make_unique<SurfaceMap>(local, local_features);
  SurfaceMap& map = *map_ptr;
  if (!watched.empty()) {
    std::vector<uint8_t> local_watched(order.face_order.size());
    for (size_t j = 0; j < local_watched.size(); ++j) local_watched[j] = watched[order.face_order[j]];
    map.watch(std::move(local_watched));
  }
  clock.lap("surface_map");
  HierarchyResult h;
  RelaxStats relaxed;
  try {
    h = build_hierarchy(working, map, quadrics, ho, bbox_diagonal, progress);
    clock.lap("hierarchy");
    if (options.relax_passes_for_scheme() > 0)
      relaxed = relax_base(working, map, ho.min_normal_cos, options.relax_passes_for_scheme(), 0.5, progress);
  } catch (const CancelledError&) {
    // Freeing millions of small per-vertex lists takes longer than the 100 ms
    // a cancel may: it happens on a thread of its own, after the answer.
    std::thread([w = std::move(working_ptr), m = std::move(map_ptr), q = std::move(quadrics)]() mutable {
      m.reset();
      w.reset();
    }).detach();
    throw;
  }
  st.levels = h.levels;
  st.target_reached = h.target_reached;
  st.released_turn_corners = h.released_turn_corners;
  st.released_boundary_reach = h.released_boundary_reach;
  const MapCounters counted = map.counters();
  st.orientation_checks = counted.orientation_checks;
  st.orientation_unplaced = counted.orientation_unplaced;
  st.snapped_points = counted.snapped_points;
  st.two_chart_collapses = counted.two_chart_collapses;
  st.joint_chart_collapses = counted.joint_chart_collapses;
  st.projected_chart_collapses = counted.projected_chart_collapses;
  st.exact_refusals = counted.exact_refusals;
  st.removals = counted.removals;
  st.relax_moves = relaxed.moves, st.relax_refused = relaxed.refused;
  st.relax_flips = relaxed.flips, st.relax_flips_refused = relaxed.flips_refused;
  clock.lap("relax");
  st.images_against_normals = map.count_inverted_images(working, st.images_without_normal);
  clock.lap("verify");

  // Compact the working mesh into the base domain, in the caller's order: a
  // working vertex keeps the id of the original vertex it started as, a face
  // its original face's (so a mesh at or below its target comes back as it is).
  out.base_vertices.clear(), out.base_faces.clear(), out.base_vertex_origin.clear();
  out.base_constraint_edges.clear(), out.base_corners.clear();
  std::vector<int32_t> base_id(working.num_vertices(), -1), face_id(working.num_face_slots(), -1);
  for (int32_t i = 0; i < working.num_vertices(); ++i) {
    const int32_t v = order.vertex_rank[i];
    if (!working.vertex_alive(v)) continue;
    base_id[v] = int32_t(out.base_vertex_origin.size());
    out.base_vertex_origin.push_back(map.origin(v) >= 0 ? order.vertex_order[map.origin(v)] : -1);
    const Vec3& p = working.position(v);
    out.base_vertices.insert(out.base_vertices.end(), {p.x(), p.y(), p.z()});
    for (int32_t w : map.constraints().neighbours(v))
      if (order.vertex_order[w] > i) out.base_constraint_edges.insert(out.base_constraint_edges.end(), {v, w});
    if (map.constraints().kind(v) == VertexKind::Corner || sharp_chain_turn(working, map, v, ho.corner_turn_cos))
      out.base_corners.push_back(base_id[v]);
  }
  for (auto& e : out.base_constraint_edges) e = base_id[e];
  std::vector<int32_t> face_rank(order.face_order.size());
  for (size_t j = 0; j < face_rank.size(); ++j) face_rank[order.face_order[j]] = int32_t(j);
  for (int32_t g = 0; g < working.num_face_slots(); ++g) {
    const int32_t f = face_rank[g];
    if (!working.face_alive(f)) continue;
    face_id[f] = int32_t(out.base_faces.size() / 3);
    for (int32_t v : working.face(f)) out.base_faces.push_back(base_id[v]);
  }
  const int64_t n = mesh.num_vertices;
  out.vertex_face.assign(n, -1);
  out.vertex_bary.assign(3 * n, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const int32_t k = order.vertex_rank[i];  // i in the hierarchy's order
    int32_t f = map.point_face(k);
    Eigen::Vector3d w = map.point_bary(k);
    if (f < 0) {
      int32_t v = map.vertex_of(k);
      if (v < 0 || !working.vertex_alive(v)) continue;  // unreferenced
      f = working.vertex_faces(v).front();
      w = Eigen::Vector3d::Zero();
      w[corner_of(working.face(f), v)] = 1.0;
    }
    out.vertex_face[i] = face_id[f];
    for (int k = 0; k < 3; ++k) out.vertex_bary[3 * i + k] = w[k];
  }
  // The working state is not needed any more: freed before the checks and the
  // copies into the caller's arrays, so that the peak is the hierarchy's.
  progress.tick("output");
  map_ptr.reset();  // each of these frees up to a few hundred thousand small lists: ticks between
  progress.tick("output");
  working_ptr.reset();
  progress.tick("output");
  quadrics = {};
  st.base_faces = int64_t(out.base_faces.size() / 3);
  st.base_vertices = int64_t(out.base_vertex_origin.size());
}


// Weights and angles that would give priorities of NaN (an order std::sort
// may not be given) or a base no collapse could build: refused by name, in the
// spelling of the Python API and the command line.
void check_options(const ParameterizeOptions& o) {
  auto refuse = [](const char* name, const char* what, double got) {
    std::ostringstream s;
    s << name << " must be " << what << ", got " << got;
    throw std::invalid_argument(s.str());
  };
  if (!(std::isfinite(o.shape_weight) && o.shape_weight >= 0)) refuse("shape_weight", "a finite number >= 0", o.shape_weight);
  if (!(std::isfinite(o.constraint_weight) && o.constraint_weight >= 0))
    refuse("constraint_weight", "a finite number >= 0", o.constraint_weight);
  if (!(o.max_normal_turn_degrees > 0 && o.max_normal_turn_degrees <= 180))
    refuse("max_normal_turn", "more than 0 and at most 180 degrees", o.max_normal_turn_degrees);
  if (!(std::isfinite(o.ratio) && o.ratio >= 0)) refuse("ratio", "a finite number >= 0", o.ratio);
}

}  // namespace

Parameterization parameterize(const MeshView& mesh, const ParameterizeOptions& options, const Progress& progress) {
  check_options(options);
  Parameterization out;
  ParameterizeStats& st = out.stats;
  StageClock clock(st.seconds);
  progress.report("validate", 0.0);
  ValidationReport report = validate(mesh, progress);
  st.input_vertices = mesh.num_vertices;
  st.input_faces = mesh.num_faces;
  st.unreferenced_vertices = report.unreferenced_vertices;
  st.input_topology = topology(mesh, progress);
  clock.lap("validate");

  progress.report("features", 0.0);
  FeatureGraph features = build_features(mesh, options.features, progress);
  st.feature_edges = features.feature_edges;
  st.boundary_edges = features.boundary_edges;
  st.corners = features.corners;
  clock.lap("features");

  // The hierarchy works on the mesh in a Morton order (locality.h) and every
  // result below is mapped back to the caller's ids.
  auto order_ptr = std::make_unique<SpatialOrder>(spatial_order(mesh));
  const SpatialOrder& order = *order_ptr;
  FeatureGraph local_features = reordered(features, order);
  features.constraint_neighbours = {};  // only the kinds are read below, in the caller's ids
  clock.lap("spatial_order");

  st.target_faces = options.target_faces >= 0
                        ? options.target_faces
                        : int64_t(std::llround(std::max(0.0, options.ratio) * double(mesh.num_faces)));
  HierarchyOptions ho;
  ho.target_faces = st.target_faces;
  ho.shape_weight = options.shape_weight;
  ho.min_normal_cos = std::cos(std::clamp(options.max_normal_turn_degrees, 0.0, 180.0) * M_PI / 180.0);
  ho.debug_checks = options.debug_checks;
  ho.threads = thread_count(options.threads);
  ho.scheme = options.scheme;
  ho.max_valence = options.max_valence;
  ho.corner_turn_cos = is_off(options.corner_angle_degrees)
                           ? HierarchyOptions::kNoTurnRule
                           : std::cos(std::min(options.corner_angle_degrees, 180.0) * M_PI / 180.0);
  if (options.boundary_deviation > 0 && st.target_faces > 0) {
    double area = 0.0;  // twice the input's area
    for (int64_t f = 0; f < mesh.num_faces; ++f) {
      const Face t = mesh.face(f);
      area += area_normal(mesh.vertex(t[0]), mesh.vertex(t[1]), mesh.vertex(t[2])).norm();
    }
    // The edge of an equilateral triangle of the mean base face area.
    const double edge = std::sqrt(2.0 * area / (std::sqrt(3.0) * double(st.target_faces)));
    ho.boundary_reach = options.boundary_deviation * edge;
  }

  // The exact fold check at every change is costly (on the 828k-face fandisk it
  // more than doubles the hierarchy's time) and refuses nothing on most meshes:
  // it runs for the images the final check found folded and those around
  // them, and the base is built again (docs/DESIGN.md decision 1). `watched`
  // is in the caller's face ids.
  std::vector<uint8_t> watched;
  bool watching_all = options.exact_every_change;
  if (watching_all) watched.assign(mesh.num_faces, 1);
  try {
    for (int round = 0;; ++round) {
      build_base(mesh, options, ho, report.bbox_diagonal, order, local_features, watched, out, clock, progress);
      const MeshView base{out.base_vertices.data(), st.base_vertices, out.base_faces.data(), st.base_faces};
      // The exact check of every image, from the final arrays alone (fold_check.h).
      st.folds = check_folds(mesh, base, out.vertex_face.data(), out.vertex_bary.data(), progress, ho.threads);
      clock.lap("fold_check");
      if (st.folds.folded == 0 || watching_all) break;
      st.fold_rounds = round + 1;
      if (round + 1 == kFoldRounds) {
        watched.assign(mesh.num_faces, 1);  // the last round: every image
        watching_all = true;
      } else {
        watched.resize(mesh.num_faces, 0);
        watch_around(mesh, st.folds.folded_faces, kFoldWatchRings, watched);
      }
    }
  } catch (const CancelledError&) {
    // As in build_base: the per-vertex lists are freed after the answer.
    std::thread([o = std::move(order_ptr), f = std::move(local_features)]() mutable { o.reset(); }).detach();
    throw;
  }
  st.watched_faces = int64_t(std::count(watched.begin(), watched.end(), uint8_t(1)));
  // What the output needs of the reordered mesh is copied: the order is freed.
  out.vertex_kind.resize(mesh.num_vertices);
  for (int64_t i = 0; i < mesh.num_vertices; ++i) out.vertex_kind[i] = uint8_t(features.kind[i]);
  order_ptr.reset();
  local_features = {};
  st.inverted_images = st.folds.folded;
  st.unplaced_images = st.folds.unreached;
  MeshView base{out.base_vertices.data(), st.base_vertices, out.base_faces.data(), st.base_faces};
  st.base_topology = topology(base);
  st.base_quality = triangle_quality(base);
  progress.tick("output");
  int64_t chord = 0;
  st.distortion = distortion(mesh, base_images(mesh, base, out.vertex_face.data(), out.vertex_bary.data(), chord));
  st.distortion.chord_images = chord;
  if (!st.target_reached) {
    // A target from a ratio says so (1% of a 12-face cube is "0 faces", which
    // reads like a bug); a base at the fewest faces its topology allows (a
    // tetrahedron for a sphere, one triangle for a disc) is said to be that,
    // elsewhere the collapse rules' and the map's checks are the floor.
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%g", options.ratio);
    const std::string asked = "target of " + faces_text(st.target_faces) +
                              (options.target_faces >= 0 ? std::string()
                                                         : " (ratio " + std::string(ratio) + " of " +
                                                               std::to_string(mesh.num_faces) + ")");
    const Topology& t = st.base_topology;
    const int64_t fewest = t.components != 1 || t.genus != 0 ? -1 : t.boundary_loops == 0 ? 4
                                                              : t.boundary_loops == 1   ? 1
                                                                                        : -1;
    if (st.base_faces == fewest)
      st.warnings.push_back(asked + " not reached: " + faces_text(st.base_faces) +
                            (fewest == 4 ? " are the fewest a closed surface of genus 0" : " is the fewest a disc") +
                            " can have");
    else
      st.warnings.push_back(asked + " not reached: at " + faces_text(st.base_faces) +
                            " the collapse rules (topology, features) and the map's checks refuse every "
                            "remaining collapse");
  } else if (st.target_faces >= mesh.num_faces) {
    st.warnings.push_back("target of " + faces_text(st.target_faces) + " is not below the input's " +
                          std::to_string(mesh.num_faces) + ": nothing was collapsed, the base is the input mesh");
  }
  clock.lap("output");
  progress.report("done", 1.0);
  return out;
}

}  // namespace ecmaps

// Python binding of the forward pipeline (validate ... hierarchy, surface_map).
#include "bindings.h"
#include "ecmaps/parameterize.h"

namespace ecmaps::py_bind {
namespace {

py::dict topology_dict(const Topology& t) {
  py::dict d;
  d["vertices"] = t.vertices, d["edges"] = t.edges, d["faces"] = t.faces;
  d["components"] = t.components, d["boundary_loops"] = t.boundary_loops;
  d["euler"] = t.euler, d["genus"] = t.genus;
  return d;
}

py::dict stats_dict(const ParameterizeStats& s) {
  py::dict d;
  d["input_vertices"] = s.input_vertices, d["input_faces"] = s.input_faces;
  d["unreferenced_vertices"] = s.unreferenced_vertices;
  d["target_faces"] = s.target_faces, d["base_faces"] = s.base_faces, d["base_vertices"] = s.base_vertices;
  d["target_reached"] = s.target_reached;
  d["warnings"] = s.warnings;
  d["feature_edges"] = s.feature_edges, d["boundary_edges"] = s.boundary_edges, d["corners"] = s.corners;
  d["released_turn_corners"] = s.released_turn_corners;
  d["relax_moves"] = s.relax_moves, d["relax_refused"] = s.relax_refused;
  d["orientation_checks"] = s.orientation_checks;
  d["orientation_unplaced"] = s.orientation_unplaced;
  d["inverted_images"] = s.inverted_images, d["unplaced_images"] = s.unplaced_images;
  d["snapped_points"] = s.snapped_points;
  d["two_chart_collapses"] = s.two_chart_collapses, d["joint_chart_collapses"] = s.joint_chart_collapses;
  d["projected_chart_collapses"] = s.projected_chart_collapses;
  d["removals"] = s.removals;
  d["input_topology"] = topology_dict(s.input_topology);
  d["base_topology"] = topology_dict(s.base_topology);
  py::dict q;
  q["min_angle_mean"] = s.base_quality.min_angle_mean, q["min_angle_min"] = s.base_quality.min_angle_min;
  q["min_angle_p01"] = s.base_quality.min_angle_p01, q["radius_ratio_mean"] = s.base_quality.radius_ratio_mean;
  d["base_quality"] = q;
  py::dict dist;
  dist["conformal_mean"] = s.distortion.conformal_mean, dist["conformal_max"] = s.distortion.conformal_max;
  dist["area_mean"] = s.distortion.area_mean, dist["area_max"] = s.distortion.area_max;
  dist["l2_stretch"] = s.distortion.l2_stretch, dist["degenerate"] = s.distortion.degenerate;
  dist["chord_images"] = s.distortion.chord_images;
  d["distortion"] = dist;
  py::list levels;
  int64_t collapses = 0;
  py::dict refusals_total;
  for (int r = 1; r < int(Refusal::Count); ++r) refusals_total[refusal_name(Refusal(r))] = 0;
  for (const LevelStats& l : s.levels) {
    py::dict ld;
    ld["faces_before"] = l.faces_before, ld["faces_after"] = l.faces_after;
    ld["candidates"] = l.candidates, ld["collapses"] = l.collapses, ld["half_collapses"] = l.half_collapses;
    ld["half_collapse_retries"] = l.half_collapse_retries;
    ld["triangulations_rated"] = l.triangulations_rated, ld["greedy_holes"] = l.greedy_holes;
    ld["seconds"] = l.seconds;
    py::dict rd;
    for (int r = 1; r < int(Refusal::Count); ++r) {
      rd[refusal_name(Refusal(r))] = l.refusals[r];
      refusals_total[refusal_name(Refusal(r))] =
          refusals_total[refusal_name(Refusal(r))].cast<int64_t>() + l.refusals[r];
    }
    ld["refusals"] = rd;
    levels.append(ld);
    collapses += l.collapses;
  }
  d["levels"] = levels;
  d["num_levels"] = py::int_(s.levels.size());
  d["collapses"] = collapses;
  d["refusals"] = refusals_total;
  py::dict secs;
  for (const auto& [k, v] : s.seconds) secs[k.c_str()] = v;
  d["seconds"] = secs;
  return d;
}

}  // namespace

void bind_parameterize(py::module_& m) {
  m.def(
      "parameterize",
      [](VerticesRef V, FacesRef F,
         std::optional<Eigen::Ref<const Eigen::Matrix<int32_t, Eigen::Dynamic, 2, Eigen::RowMajor>>> feature_edges,
         double feature_angle, int64_t target_faces, double ratio, double shape_weight, double constraint_weight,
         double max_normal_turn, bool debug_checks, py::object progress, const std::string& scheme,
         int max_valence, double corner_angle, int relax_passes) {
        ParameterizeOptions o;
        o.target_faces = target_faces;
        o.ratio = ratio;
        o.shape_weight = shape_weight;
        o.constraint_weight = constraint_weight;
        o.max_normal_turn_degrees = max_normal_turn;
        o.debug_checks = debug_checks;
        if (scheme == "vertex_removal")
          o.scheme = Scheme::VertexRemoval;
        else if (scheme != "edge_collapse")
          throw py::value_error("unknown scheme '" + scheme + "': 'edge_collapse' or 'vertex_removal'");
        if (max_valence < 3) throw py::value_error("max_valence must be at least 3");
        o.max_valence = max_valence;
        o.features.angle_degrees = feature_angle;
        o.corner_angle_degrees = corner_angle;
        if (relax_passes < 0) throw py::value_error("relax must be a non-negative number of passes");
        o.relax_passes = relax_passes;
        if (feature_edges)
          for (Eigen::Index i = 0; i < feature_edges->rows(); ++i)
            o.features.edges.push_back({(*feature_edges)(i, 0), (*feature_edges)(i, 1)});
        Parameterization p;
        PythonProgress{progress, nullptr}.run([&](const Progress& pr) { p = parameterize(view_of(V, F), o, pr); });
        py::dict d;
        d["base_vertices"] = to_numpy(p.base_vertices, 3);
        d["base_faces"] = to_numpy(p.base_faces, 3);
        d["base_vertex_origin"] = to_numpy(p.base_vertex_origin, 0);
        d["base_constraint_edges"] = to_numpy(p.base_constraint_edges, 2);
        d["base_corners"] = to_numpy(p.base_corners, 0);
        d["vertex_face"] = to_numpy(p.vertex_face, 0);
        d["vertex_bary"] = to_numpy(p.vertex_bary, 3);
        d["vertex_kind"] = to_numpy(p.vertex_kind, 0);
        d["stats"] = stats_dict(p.stats);
        return d;
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("feature_edges") = py::none(),
      py::arg("feature_angle") = -1.0, py::arg("target_faces") = -1, py::arg("ratio") = 0.01,
      py::arg("shape_weight") = 1.0, py::arg("constraint_weight") = 10.0, py::arg("max_normal_turn") = 90.0,
      py::arg("debug_checks") = false, py::arg("progress") = py::none(), py::arg("scheme") = "edge_collapse",
      py::arg("max_valence") = 12, py::arg("corner_angle") = 80.0, py::arg("relax_passes") = 3,
      "Builds the base domain and the map of every original vertex onto it (paper §2).");
}

}  // namespace ecmaps::py_bind

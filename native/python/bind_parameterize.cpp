// Python binding of the forward pipeline (validate ... hierarchy, surface_map).
#include "bindings.h"
#include "ecmaps/parameterize.h"
#include "ecmaps/repair.h"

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
  d["released_boundary_reach"] = s.released_boundary_reach;
  d["relax_moves"] = s.relax_moves, d["relax_refused"] = s.relax_refused;
  d["relax_flips"] = s.relax_flips, d["relax_flips_refused"] = s.relax_flips_refused;
  d["orientation_checks"] = s.orientation_checks;
  d["orientation_unplaced"] = s.orientation_unplaced;
  d["inverted_images"] = s.inverted_images, d["unplaced_images"] = s.unplaced_images;
  d["fold_check"] = fold_check_dict(s.folds);
  d["images_against_normals"] = s.images_against_normals, d["images_without_normal"] = s.images_without_normal;
  d["snapped_points"] = s.snapped_points;
  d["two_chart_collapses"] = s.two_chart_collapses, d["joint_chart_collapses"] = s.joint_chart_collapses;
  d["projected_chart_collapses"] = s.projected_chart_collapses;
  d["exact_refusals"] = s.exact_refusals;
  d["fold_rounds"] = s.fold_rounds;
  d["watched_faces"] = s.watched_faces;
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
    ld["removals"] = l.removals;
    ld["half_collapse_retries"] = l.half_collapse_retries;
    ld["reused_refusals"] = l.reused_refusals;
    ld["deferred"] = l.deferred;
    ld["part_collapses"] = l.part_collapses;
    ld["triangulations_rated"] = l.triangulations_rated, ld["greedy_holes"] = l.greedy_holes;
    ld["seconds"] = l.seconds;
    py::dict phases;
    phases["list"] = l.phase_seconds.list, phases["rank"] = l.phase_seconds.rank;
    phases["sort"] = l.phase_seconds.sort, phases["parts"] = l.phase_seconds.parts;
    phases["sequential"] = l.phase_seconds.sequential;
    ld["phase_seconds"] = phases;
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
  d["collapses"] = collapses;  // edge collapses; vertex removals are d["removals"], counted apart
  d["refusals"] = refusals_total;
  py::dict secs;
  for (const auto& [k, v] : s.seconds) secs[k.c_str()] = v;
  d["seconds"] = secs;
  return d;
}

const char* scheme_name(Scheme s) { return s == Scheme::EdgeCollapse ? "edge_collapse" : "vertex_removal"; }

// The defaults of ParameterizeOptions and RepairOptions in Python's terms
// (degrees; None for off and for "no absolute target").
py::dict parameterize_defaults() {
  const ParameterizeOptions d;
  const RepairOptions r;
  auto angle = [](double degrees) { return is_off(degrees) ? py::object(py::none()) : py::object(py::float_(degrees)); };
  py::dict out, relax;
  out["target_faces"] = d.target_faces < 0 ? py::object(py::none()) : py::object(py::int_(d.target_faces));
  out["ratio"] = d.ratio;
  out["feature_angle"] = angle(d.features.angle_degrees);
  out["corner_angle"] = angle(d.corner_angle_degrees);
  out["boundary_deviation"] = d.boundary_deviation;
  relax["edge_collapse"] = int(ParameterizeOptions::kRelaxEdgeCollapse);
  relax["vertex_removal"] = int(ParameterizeOptions::kRelaxVertexRemoval);
  out["relax"] = relax;
  out["shape_weight"] = d.shape_weight;
  out["constraint_weight"] = d.constraint_weight;
  out["max_normal_turn"] = d.max_normal_turn_degrees;
  out["max_valence"] = d.max_valence;
  out["threads"] = d.threads;
  out["scheme"] = scheme_name(d.scheme);
  out["repair_tolerance"] = r.merge_tolerance;
  return out;
}

}  // namespace

void bind_parameterize(py::module_& m) {
  const ParameterizeOptions d;  // py::arg defaults below come from here
  m.def("parameterize_defaults", &parameterize_defaults,
        "The defaults of every parameterize() option, from the native options struct (None: off).");
  m.def(
      "parameterize",
      [](VerticesRef V, FacesRef F,
         std::optional<Eigen::Ref<const Eigen::Matrix<int32_t, Eigen::Dynamic, 2, Eigen::RowMajor>>> feature_edges,
         std::optional<double> feature_angle, int64_t target_faces, double ratio, double shape_weight,
         double constraint_weight, double max_normal_turn, bool debug_checks, py::object progress,
         const std::string& scheme, int max_valence, std::optional<double> corner_angle,
         std::optional<int> relax_passes, int threads, double boundary_deviation) {
        ParameterizeOptions o;
        if (threads < 0) throw py::value_error("threads must be 0 (every core) or a positive number");
        o.threads = threads;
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
        // None is off; so is a negative angle, the core's own spelling (kOff).
        o.features.angle_degrees = feature_angle.value_or(kOff);
        o.corner_angle_degrees = corner_angle.value_or(kOff);
        if (!(boundary_deviation >= 0)) throw py::value_error("boundary_deviation must be 0 (off) or positive");
        o.boundary_deviation = boundary_deviation;
        if (relax_passes && *relax_passes < 0) throw py::value_error("relax must be a non-negative number of passes");
        o.relax_passes = relax_passes.value_or(ParameterizeOptions::kSchemeDefault);
        if (feature_edges)
          for (Eigen::Index i = 0; i < feature_edges->rows(); ++i)
            o.features.edges.push_back({(*feature_edges)(i, 0), (*feature_edges)(i, 1)});
        Parameterization p;
        PythonProgress{progress, nullptr}.run([&](const Progress& pr) { p = parameterize(view_of(V, F), o, pr); });
        py::dict out;
        out["base_vertices"] = to_numpy(p.base_vertices, 3);
        out["base_faces"] = to_numpy(p.base_faces, 3);
        out["base_vertex_origin"] = to_numpy(p.base_vertex_origin, 0);
        out["base_constraint_edges"] = to_numpy(p.base_constraint_edges, 2);
        out["base_corners"] = to_numpy(p.base_corners, 0);
        out["vertex_face"] = to_numpy(p.vertex_face, 0);
        out["vertex_bary"] = to_numpy(p.vertex_bary, 3);
        out["vertex_kind"] = to_numpy(p.vertex_kind, 0);
        out["stats"] = stats_dict(p.stats);
        return out;
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("feature_edges") = py::none(),
      py::arg("feature_angle") = py::none(), py::arg("target_faces") = d.target_faces, py::arg("ratio") = d.ratio,
      py::arg("shape_weight") = d.shape_weight, py::arg("constraint_weight") = d.constraint_weight,
      py::arg("max_normal_turn") = d.max_normal_turn_degrees, py::arg("debug_checks") = d.debug_checks,
      py::arg("progress") = py::none(), py::arg("scheme") = scheme_name(d.scheme), py::arg("max_valence") = d.max_valence,
      py::arg("corner_angle") = d.corner_angle_degrees, py::arg("relax_passes") = py::none(),
      py::arg("threads") = d.threads, py::arg("boundary_deviation") = d.boundary_deviation,
      "Builds the base domain and the map of every original vertex onto it (paper §2).");
}

}  // namespace ecmaps::py_bind

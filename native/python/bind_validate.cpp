// Python binding of the validate and repair stages.
#include "bindings.h"
#include "ecmaps/fold_check.h"
#include "ecmaps/metrics.h"
#include "ecmaps/repair.h"
#include "ecmaps/validate.h"

namespace ecmaps::py_bind {

py::dict fold_check_dict(const FoldCheck& c) {
  py::dict d;
  d["in_one_face"] = c.in_one_face, d["around_vertex"] = c.around_vertex, d["across_faces"] = c.across_faces;
  d["unreached"] = c.unreached, d["folded"] = c.folded, d["worst"] = c.worst;
  d["folded_faces"] = c.folded_faces;
  return d;
}

void bind_validate(py::module_& m) {
  m.def(
      "fold_check",
      [](VerticesRef V, FacesRef F, VerticesRef BV, FacesRef BF,
         Eigen::Ref<const Eigen::Matrix<int32_t, Eigen::Dynamic, 1>> vertex_face, VerticesRef vertex_bary) {
        if (vertex_face.rows() != V.rows() || vertex_bary.rows() != V.rows())
          throw py::value_error("fold_check: one base face and one barycentric row per vertex");
        for (Eigen::Index i = 0; i < vertex_face.rows(); ++i)
          if (vertex_face(i) < -1 || vertex_face(i) >= BF.rows()) throw py::value_error("fold_check: vertex_face out of range");
        for (Eigen::Index i = 0; i < F.size(); ++i)
          if (F.data()[i] < 0 || F.data()[i] >= V.rows()) throw py::value_error("fold_check: bad faces");
        for (Eigen::Index i = 0; i < BF.size(); ++i)
          if (BF.data()[i] < 0 || BF.data()[i] >= BV.rows()) throw py::value_error("fold_check: bad base faces");
        FoldCheck c;
        {
          py::gil_scoped_release release;
          c = check_folds(view_of(V, F), view_of(BV, BF), vertex_face.data(), vertex_bary.data());
        }
        return fold_check_dict(c);
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("BV").noconvert(), py::arg("BF").noconvert(),
      py::arg("vertex_face").noconvert(), py::arg("vertex_bary").noconvert(),
      "The exact fold check (fold_check.h) of any map's arrays: what stats['fold_check'] reports.");
  m.def(
      "validate",
      [](VerticesRef V, FacesRef F) {
        ValidationReport r;
        Topology t;
        {
          py::gil_scoped_release release;
          r = validate(view_of(V, F));
          t = topology(view_of(V, F));
        }
        py::dict d;
        d["unreferenced_vertices"] = r.unreferenced_vertices;
        d["boundary_edges"] = r.boundary_edges;
        d["bbox_diagonal"] = r.bbox_diagonal;
        d["components"] = t.components;
        d["boundary_loops"] = t.boundary_loops;
        d["euler"] = t.euler;
        d["genus"] = t.genus;
        return d;
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(),
      "Checks a mesh; raises InvalidMeshError naming the first defect class.");
  m.def(
      "defects",
      [](VerticesRef V, FacesRef F) {
        std::vector<Defect> all;
        {
          py::gil_scoped_release release;
          validate(view_of(V, F), {}, &all);
        }
        py::list out;
        for (const Defect& d : all) {
          py::dict e;
          e["name"] = d.name, e["elements"] = d.elements;
          e["indices"] = d.elements == "edges" ? to_numpy(d.indices, 2) : to_numpy(d.indices, 0);
          out.append(e);
        }
        return out;
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(),
      "Every defect class with all its offending elements (faces, vertices or vertex pairs); [] for a valid mesh.");
  m.def(
      "repair",
      [](VerticesRef V, FacesRef F, double tolerance) {
        RepairedMesh r;
        {
          py::gil_scoped_release release;
          RepairOptions o;
          o.merge_tolerance = tolerance;
          r = repair(view_of(V, F), o);
        }
        py::dict d, report;
        d["vertices"] = to_numpy(r.vertices, 3);
        d["faces"] = to_numpy(r.faces, 3);
        d["source_vertex"] = to_numpy(r.source_vertex, 0);
        d["source_face"] = to_numpy(r.source_face, 0);
        d["source_corner"] = to_numpy(r.source_corner, 3);
        const RepairReport& s = r.report;
        report["merged_vertices"] = s.merged_vertices, report["degenerate_faces"] = s.degenerate_faces;
        report["duplicate_faces"] = s.duplicate_faces, report["cut_edges"] = s.cut_edges;
        report["split_vertices"] = s.split_vertices, report["flipped_faces"] = s.flipped_faces;
        report["components"] = s.components, report["non_orientable"] = s.non_orientable;
        report["removed_vertices"] = s.removed_vertices;
        d["report"] = report;
        return d;
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("tolerance") = RepairOptions().merge_tolerance,
      "Merges, drops, splits and orients (repair.h); raises InvalidMeshError for what it cannot mend.");
}

}  // namespace ecmaps::py_bind

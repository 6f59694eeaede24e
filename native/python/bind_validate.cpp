// Python binding of the validate stage.
#include "bindings.h"
#include "ecmaps/metrics.h"
#include "ecmaps/validate.h"

namespace ecmaps::py_bind {

void bind_validate(py::module_& m) {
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
}

}  // namespace ecmaps::py_bind

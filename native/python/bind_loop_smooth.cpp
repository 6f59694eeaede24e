// Python binding of the loop_smooth stage (OpenSubdiv Loop refinement and limit).
#include "bindings.h"
#include "ecmaps/loop_smooth.h"

namespace ecmaps::py_bind {

void bind_loop_smooth(py::module_& m) {
  m.def(
      "loop_subdivide",
      [](VerticesRef V, FacesRef F, int levels, bool limit,
         std::optional<Eigen::Ref<const Eigen::Matrix<int32_t, Eigen::Dynamic, 2, Eigen::RowMajor>>> creases,
         std::optional<std::vector<int32_t>> corners) {
        if (levels < 0 || levels > 8) throw py::value_error("levels must be in 0..8");
        LoopOptions o;
        o.levels = levels;
        o.limit = limit;
        if (creases)
          for (Eigen::Index i = 0; i < creases->rows(); ++i) o.creases.push_back({(*creases)(i, 0), (*creases)(i, 1)});
        if (corners) o.corners = *corners;
        for (int32_t c : o.corners)
          if (c < 0 || c >= V.rows()) throw py::value_error("loop_subdivide: corner vertex out of range");
        for (const auto& e : o.creases)
          if (e[0] < 0 || e[0] >= V.rows() || e[1] < 0 || e[1] >= V.rows())
            throw py::value_error("loop_subdivide: crease edge out of range");
        LoopResult r;
        {
          py::gil_scoped_release release;
          // Topology only: OpenSubdiv needs a manifold, but zero-area faces are
          // its business (a remesh may carry a few, and they are reported).
          for (Eigen::Index i = 0; i < F.size(); ++i)
            if (F.data()[i] < 0 || F.data()[i] >= V.rows())
              throw InvalidMeshError("loop_subdivide: face index out of range");
          r = loop_subdivide(view_of(V, F), o);
        }
        return py::make_tuple(to_numpy(r.vertices, 3), to_numpy(r.faces, 3));
      },
      py::arg("V").noconvert(), py::arg("F").noconvert(), py::arg("levels") = 1, py::arg("limit") = false,
      py::arg("creases") = py::none(), py::arg("corners") = py::none(),
      "Loop subdivision (OpenSubdiv): (V, F) refined `levels` times; creases are infinitely sharp.");
}

}  // namespace ecmaps::py_bind

// The compiled core of EC-MAPS as the Python module ecmaps._core.
#include "bindings.h"

namespace ecmaps::py_bind {

PYBIND11_MODULE(_core, m) {
  m.doc() = "EC-MAPS native core: edge-collapse base domains and MAPS-style parameterization";
  py::register_exception<InvalidMeshError>(m, "InvalidMeshError", PyExc_ValueError);
  py::register_exception<CancelledError>(m, "CancelledError", PyExc_RuntimeError);
  bind_validate(m);
  bind_parameterize(m);
  bind_loop_smooth(m);
  bind_inverse_map(m);
}

}  // namespace ecmaps::py_bind

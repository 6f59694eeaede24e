// Shared helpers of the pybind11 bindings: borrowing numpy arrays without copies
// and handing std::vector results back as numpy arrays.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "ecmaps/common.h"
#include "ecmaps/fold_check.h"

namespace ecmaps::py_bind {

namespace py = pybind11;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatrixXi = Eigen::Matrix<int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;
using VerticesRef = Eigen::Ref<const RowMatrixXd>;
using FacesRef = Eigen::Ref<const RowMatrixXi>;

inline MeshView view_of(const VerticesRef& V, const FacesRef& F) {
  return MeshView{V.data(), V.rows(), F.data(), F.rows()};
}

// A (rows x cols) numpy array holding a copy of v.
template <typename T>
py::array_t<T> to_numpy(const std::vector<T>& v, py::ssize_t cols) {
  py::ssize_t rows = cols > 0 ? py::ssize_t(v.size()) / cols : py::ssize_t(v.size());
  std::vector<py::ssize_t> shape = cols > 0 ? std::vector<py::ssize_t>{rows, cols} : std::vector<py::ssize_t>{rows};
  py::array_t<T> a(shape);
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

// A Progress whose callback is a Python callable, called with the GIL held
// from native code that runs without it. A Python exception in the callback
// cancels the run and is re-raised afterwards.
struct PythonProgress {
  py::object callable;
  std::shared_ptr<py::error_already_set> error;
  Progress progress() {
    Progress p;
    if (callable.is_none()) return p;
    p.callback = [this](const char* stage, double fraction) {
      py::gil_scoped_acquire gil;
      try {
        py::object r = callable(stage, fraction);
        return r.is_none() || r.cast<bool>();
      } catch (py::error_already_set& e) {
        error = std::make_shared<py::error_already_set>(std::move(e));
        return false;
      }
    };
    return p;
  }
  void rethrow() {
    if (error) throw *error;
  }
  // Runs fn(progress) without the GIL; a cancel (or an exception raised in
  // the callback) is re-raised once the GIL is held again.
  template <typename Fn>
  void run(Fn&& fn) {
    bool cancelled = false;
    {
      py::gil_scoped_release release;
      try {
        fn(progress());
      } catch (const CancelledError&) {
        cancelled = true;
      }
    }
    if (cancelled) {
      rethrow();
      throw CancelledError();
    }
  }
};

// The exact fold check's report as a dict (stats["fold_check"], _core.fold_check).
py::dict fold_check_dict(const FoldCheck& c);
void bind_validate(py::module_& m);
void bind_parameterize(py::module_& m);
void bind_loop_smooth(py::module_& m);
void bind_inverse_map(py::module_& m);

}  // namespace ecmaps::py_bind

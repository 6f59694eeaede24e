// Python binding of the inverse map and the base-vertex back-mapping (§3).
#include <mutex>

#include "bindings.h"
#include "ecmaps/backmap.h"
#include "ecmaps/base_charts.h"
#include "ecmaps/edge_classification.h"
#include "ecmaps/overlay.h"
#include "ecmaps/inverse_map.h"
#include "ecmaps/remesh.h"

namespace ecmaps::py_bind {
namespace {

using IndexArray = py::array_t<int32_t, py::array::c_style | py::array::forcecast>;
using RealArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Owns references to the numpy arrays the native map reads, so they outlive it.
struct PyInverseMap {
  py::object keep[7];
  ForwardMap forward;
  std::unique_ptr<InverseMap> map;
  std::unique_ptr<EdgeClassification> classification;  // built on first use
  std::unique_ptr<OriginalIndex> index;                // the mending's search tree, built on the first remesh
  std::once_flag index_once;
  int64_t base_faces = 0;
  const EdgeClassification& classified() {
    if (!classification) {
      py::gil_scoped_release release;
      // In the inverse map's own charts: the classification's sides are the images'.
      classification = std::make_unique<EdgeClassification>(map->classification());
    }
    return *classification;
  }
  // The paper's area test against exact location (backmap.h), made once.
  std::unique_ptr<AreaTestStats> area;
  const AreaTestStats& area_test() {
    const EdgeClassification& ec = classified();
    if (!area) {
      py::gil_scoped_release release;
      area = std::make_unique<AreaTestStats>(area_test_backmap(forward, ec, base_points()));
    }
    return *area;
  }
  // The back-map, read from the inverse map (backmap.h).
  std::vector<SurfacePoint> base_points(BackmapStats* stats = nullptr) const {
    BackmapStats counts;
    std::vector<SurfacePoint> out = backmap(*map, counts);
    if (stats) *stats = counts;
    return out;
  }
};

}  // namespace

void bind_inverse_map(py::module_& m) {
  m.def(
      "remesh_defaults",
      [] {
        const RemeshOptions d;
        py::dict out;
        out["levels"] = d.levels, out["max_levels"] = int(RemeshOptions::kMaxLevels);
        out["smooth_levels"] = d.smooth_levels, out["max_smooth_levels"] = int(RemeshOptions::kMaxSmoothLevels);
        out["smooth"] = d.smooth;
        out["untangle"] = d.untangle;
        out["fit"] = d.fit;
        out["widen"] = d.widen;
        return out;
      },
      "The defaults and ranges of remesh() (remesh.h RemeshOptions).");
  py::class_<PyInverseMap>(m, "InverseMap")
      .def(py::init([](RealArray V, IndexArray F, RealArray BV, IndexArray BF, IndexArray vertex_face,
                       RealArray vertex_bary, IndexArray base_vertex_origin, py::object progress, int threads) {
             if (threads < 0) throw py::value_error("inverse map: threads must be 0 (every core) or more");
             auto shape_ok = [](const py::array& a, py::ssize_t cols) {
               return (cols == 0 && a.ndim() == 1) || (a.ndim() == 2 && a.shape(1) == cols);
             };
             if (!shape_ok(V, 3) || !shape_ok(F, 3) || !shape_ok(BV, 3) || !shape_ok(BF, 3) ||
                 !shape_ok(vertex_face, 0) || !shape_ok(vertex_bary, 3) || !shape_ok(base_vertex_origin, 0) ||
                 vertex_face.shape(0) != V.shape(0) || vertex_bary.shape(0) != V.shape(0) ||
                 base_vertex_origin.shape(0) != BV.shape(0))
               throw py::value_error("inverse map: inconsistent array shapes");
             const int32_t* vf = vertex_face.data();
             for (py::ssize_t i = 0; i < vertex_face.shape(0); ++i)
               if (vf[i] < -1 || vf[i] >= BF.shape(0)) throw py::value_error("inverse map: vertex_face out of range");
             for (py::ssize_t i = 0; i < 3 * BF.shape(0); ++i)
               if (BF.data()[i] < 0 || BF.data()[i] >= BV.shape(0))
                 throw py::value_error("inverse map: bad base faces");
             for (py::ssize_t i = 0; i < 3 * F.shape(0); ++i) {
               const int32_t v = F.data()[i];
               if (v < 0 || v >= V.shape(0)) throw py::value_error("inverse map: bad faces");
               // A vertex some face uses must be on the base (a map file may have been edited).
               if (vf[v] < 0) throw py::value_error("inverse map: a vertex of a face has no base face");
             }
             for (py::ssize_t i = 0; i < base_vertex_origin.shape(0); ++i) {
               const int32_t o = base_vertex_origin.data()[i];
               if (o < -1 || o >= V.shape(0)) throw py::value_error("inverse map: base_vertex_origin out of range");
             }
             auto self = std::make_unique<PyInverseMap>();
             self->keep[0] = V, self->keep[1] = F, self->keep[2] = BV, self->keep[3] = BF;
             self->keep[4] = vertex_face, self->keep[5] = vertex_bary, self->keep[6] = base_vertex_origin;
             ForwardMap fm{{V.data(), V.shape(0), F.data(), F.shape(0)},
                           {BV.data(), BV.shape(0), BF.data(), BF.shape(0)},
                           vertex_face.data(),
                           vertex_bary.data(),
                           base_vertex_origin.data()};
             self->base_faces = BF.shape(0);
             self->forward = fm;
             PythonProgress{progress, nullptr}.run(
                 [&](const Progress& pr) { self->map = std::make_unique<InverseMap>(fm, pr, threads); });
             return self;
           }),
           py::arg("V"), py::arg("F"), py::arg("BV"), py::arg("BF"), py::arg("vertex_face"), py::arg("vertex_bary"),
           py::arg("base_vertex_origin"), py::arg("progress") = py::none(), py::arg("threads") = 0)
      .def(
          "locate",
          [](const PyInverseMap& self, IndexArray face, RealArray bary) {
            if (face.ndim() != 1 || bary.ndim() != 2 || bary.shape(1) != 3 || bary.shape(0) != face.shape(0))
              throw py::value_error("to_surface: expected faces (k,) and barycentrics (k, 3)");
            const py::ssize_t k = face.shape(0);
            for (py::ssize_t i = 0; i < k; ++i)
              if (face.data()[i] < 0 || face.data()[i] >= self.base_faces)
                throw py::value_error("to_surface: base face index out of range at " + std::to_string(i));
            py::array_t<int32_t> out_face(k);
            py::array_t<double> out_bary({k, py::ssize_t(3)});
            const int32_t* f = face.data();
            const double* w = bary.data();
            int32_t* of = out_face.mutable_data();
            double* ob = out_bary.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < k; ++i) {
                SurfacePoint s = self.map->locate(f[i], Eigen::Vector3d(w[3 * i], w[3 * i + 1], w[3 * i + 2]));
                of[i] = s.face;
                for (int c = 0; c < 3; ++c) ob[3 * i + c] = s.bary[c];
              }
            }
            return py::make_tuple(out_face, out_bary);
          },
          py::arg("face"), py::arg("bary"), "(base face, barycentric) -> (original face, barycentric), batched")
      .def("base_vertex_points",
           [](const PyInverseMap& self) {
             const py::ssize_t nb = py::ssize_t(py::array(self.keep[2]).shape(0));
             py::array_t<int32_t> face(nb);
             py::array_t<double> bary({nb, py::ssize_t(3)});
             for (py::ssize_t j = 0; j < nb; ++j) {
               const SurfacePoint& s = self.map->base_vertex_point(int32_t(j));
               face.mutable_data()[j] = s.face;
               for (int c = 0; c < 3; ++c) bary.mutable_data()[3 * j + c] = s.bary[c];
             }
             return py::make_tuple(face, bary);
           })
      .def("patch_of_face",
           [](const PyInverseMap& self) {
             std::vector<int32_t> p;
             {
               py::gil_scoped_release release;
               p = self.map->patch_of_face();
             }
             return to_numpy(p, 0);
           })
      .def("classification",
           [](PyInverseMap& self) {
             const EdgeClassification& ec = self.classified();
             const AreaTestStats& at = self.area_test();
             py::dict d, cases;
             const char* names[] = {"", "same_face", "shared_edge", "shared_vertex", "four_faces", "traced", "failed"};
             for (int c = 1; c <= 6; ++c) cases[names[c]] = ec.case_count[c];
             d["edges"] = py::int_(ec.edges.size());
             d["cases"] = cases;
             d["cross_points"] = py::int_(ec.cross_points.size());
             d["divided_points"] = ec.divided_points;
             d["rerouted"] = ec.rerouted;
             d["division_deviation_mean"] = ec.division_deviation_mean;
             d["division_deviation_max"] = ec.division_deviation_max;
             py::dict a;
             a["new_base_vertices"] = at.new_vertices, a["found"] = at.found, a["agree"] = at.agree;
             a["disagree"] = at.disagree, a["claims"] = at.claims;
             d["area_test"] = a;
             BackmapStats bs;
             self.base_points(&bs);
             py::dict b;
             b["original_vertices"] = bs.original_vertices, b["located"] = bs.located;
             b["nearest"] = bs.nearest, b["anywhere"] = bs.anywhere;
             d["backmap"] = b;
             return d;
           })
      .def("area_test_faces",
           [](PyInverseMap& self) { return to_numpy(self.area_test().face, 0); })
      .def(
          "sequences",
          [](PyInverseMap& self) {
            const EdgeClassification& ec = self.classified();
            std::vector<int32_t> edges, cases;
            for (size_t e = 0; e < ec.edges.size(); ++e) {
              edges.insert(edges.end(), {ec.edges[e][0], ec.edges[e][1]});
              cases.push_back(int32_t(ec.cases[e]));
            }
            std::vector<int64_t> start(ec.sequence_start.begin(), ec.sequence_start.end());
            return py::make_tuple(to_numpy(edges, 2), to_numpy(cases, 0), to_numpy(start, 0),
                                  to_numpy(ec.sequence_faces, 0));
          },
          "(edges (E,2), cases (E,), CSR start (E+1,), faces): the cross sequence of every original edge")
      .def("base_edge_curves",
           [](PyInverseMap& self) {
             const EdgeClassification& ec = self.classified();
             std::vector<BaseEdgeCurve> curves;
             {
               py::gil_scoped_release release;
               curves = base_edge_curves(self.forward, ec, self.base_points());
             }
             py::list lines, via;
             std::vector<int32_t> ends;
             for (const auto& c : curves) {
               std::vector<double> flat;
               for (const Vec3& p : c.points) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
               lines.append(to_numpy(flat, 3));
               via.append(py::make_tuple(to_numpy(c.via_edge, 0), to_numpy(c.via_t, 0)));
               ends.insert(ends.end(), {c.u, c.v});
             }
             const EdgeClassification& e = self.classified();
             std::vector<int32_t> edges;
             for (const auto& x : e.edges) edges.insert(edges.end(), {x[0], x[1]});
             return py::make_tuple(lines, to_numpy(ends, 2), via, to_numpy(edges, 2));
           })
      .def(
          "remesh",
          [](PyInverseMap& self, int levels, IndexArray constraint_edges, bool untangle, py::object progress, bool limit,
             std::vector<int32_t> extra_corners, int refine_levels, bool fit, bool widen) {
            if (levels < 0 || levels > RemeshOptions::kMaxLevels)
              throw py::value_error("remesh: levels must be in 0.." + std::to_string(RemeshOptions::kMaxLevels));
            if (constraint_edges.ndim() != 2 || constraint_edges.shape(1) != 2)
              throw py::value_error("remesh: constraint edges must be (k, 2)");
            const py::ssize_t nb = self.forward.base.num_vertices;
            for (py::ssize_t i = 0; i < constraint_edges.size(); ++i)
              if (constraint_edges.data()[i] < 0 || constraint_edges.data()[i] >= nb)
                throw py::value_error("remesh: a constraint edge names a base vertex that does not exist");
            for (int32_t c : extra_corners)
              if (c < 0 || c >= nb) throw py::value_error("remesh: a corner names a base vertex that does not exist");
            Remesh r;
            PythonProgress{progress, nullptr}.run([&](const Progress& pr) {
              if (untangle)
                std::call_once(self.index_once,
                               [&] { self.index = std::make_unique<OriginalIndex>(self.forward.original); });
              r = remesh(self.forward, *self.map, levels, constraint_edges.data(), constraint_edges.shape(0), untangle, pr,
                         limit, extra_corners, self.index.get(), refine_levels, fit, widen);
            });
            py::dict d;
            d["vertices"] = to_numpy(r.vertices, 3);
            d["faces"] = to_numpy(r.faces, 3);
            d["vertex_face"] = to_numpy(r.vertex_face, 0);
            d["vertex_bary"] = to_numpy(r.vertex_bary, 3);
            d["crease_edges"] = to_numpy(r.crease_edges, 2);
            d["corner_vertices"] = to_numpy(r.corner_vertices, 0);
            if (refine_levels > 0) {
              py::dict control;
              control["vertices"] = to_numpy(r.control_vertices, 3);
              control["faces"] = to_numpy(r.control_faces, 3);
              control["vertex_face"] = to_numpy(r.control_vertex_face, 0);
              control["vertex_bary"] = to_numpy(r.control_vertex_bary, 3);
              d["control"] = control;
            }
            py::dict folds;
            folds["folded_before"] = r.folds.folded_before;
            folds["folded_after"] = r.folds.folded_after;
            folds["vertices_moved"] = r.folds.vertices_moved;
            folds["vertices_widened"] = r.folds.vertices_widened;
            folds["vertices_fitted"] = r.folds.vertices_fitted;
            d["folds"] = folds;
            return d;
          },
          py::arg("levels"), py::arg("constraint_edges"), py::arg("untangle") = RemeshOptions{}.untangle,
          py::arg("progress") = py::none(), py::arg("limit") = false, py::arg("extra_corners") = std::vector<int32_t>{},
          py::arg("refine_levels") = 0, py::arg("fit") = RemeshOptions{}.fit, py::arg("widen") = RemeshOptions{}.widen,
          "remesh.h remesh(): the lattice on the surface, mended unless untangle is false; with limit, at its Loop "
          "limit (creases, chain ends and extra_corners sharp), refined refine_levels Loop levels first, the limit's "
          "folds mended too.")
      .def_property_readonly("fallbacks", [](const PyInverseMap& self) { return self.map->fallbacks(); })
      .def_property_readonly("images", [](const PyInverseMap& self) { return self.map->images(); })
      .def(
          "holders",
          [](const PyInverseMap& self, IndexArray face, RealArray bary, double margin) {
            std::vector<int32_t> count(size_t(face.size()));
            for (py::ssize_t i = 0; i < face.size(); ++i)
              count[size_t(i)] = int32_t(self.map->holders(face.data()[i], Eigen::Vector3d(bary.data() + 3 * i), margin).size());
            return to_numpy(count, 0);
          },
          py::arg("face"), py::arg("bary"), py::arg("margin") = 1e-9,
          "Per parameter point: how many original triangles' images hold it (1 where the map is bijective).")
      .def(
          "holders_of",
          [](const PyInverseMap& self, int32_t face, RealArray bary, double margin) {
            if (bary.size() != 3) throw py::value_error("holders_of: bary must hold 3 numbers");
            return self.map->holders(face, Eigen::Vector3d(bary.data()), margin);
          },
          py::arg("face"), py::arg("bary"), py::arg("margin") = 1e-9,
          "The original triangles whose images hold one parameter point (see holders).")
      .def_property_readonly("outside_pieces", [](const PyInverseMap& self) { return self.map->outside_pieces(); })
      .def_property_readonly(
          "overlay",
          [](const PyInverseMap& self) {
            const Overlay& o = self.map->overlay();
            py::dict d;
            d["flat"] = o.flat;
            d["laid_out"] = o.laid_out;
            d["not_laid_out"] = o.not_laid_out;
            d["pieces"] = int64_t(o.pieces.size());
            d["reordered"] = o.reordered;
            d["chart_of_triangle"] = to_numpy(o.chart_of_triangle, 0);
            std::vector<int32_t> triangle, chart;
            std::vector<double> z, bary;
            for (const OverlayPiece& q : o.pieces) {
              triangle.push_back(q.triangle), chart.push_back(q.chart);
              for (int k = 0; k < 3; ++k) {
                z.insert(z.end(), {q.z[k].x(), q.z[k].y()});
                bary.insert(bary.end(), {q.bary[k][0], q.bary[k][1], q.bary[k][2]});
              }
            }
            d["piece_triangle"] = to_numpy(triangle, 0);
            d["piece_chart"] = to_numpy(chart, 0);
            d["piece_z"] = to_numpy(z, 6);
            d["piece_bary"] = to_numpy(bary, 9);
            return d;
          },
          "The map as pieces (overlay.h): how many original triangles lie in one base face (flat), were cut "
          "into pieces in one chart (laid_out) or not (not_laid_out), and each triangle's chart (-1 flat, -2 not "
          "laid out), and the pieces: their triangle, chart, corners in the chart (z, 3 x 2 per row) and on the "
          "triangle (bary, 3 x 3 per row).");
}

}  // namespace ecmaps::py_bind

// validate: the input checks that every later stage relies on (manifoldness,
// orientation, no degenerate or duplicate faces). See validate.h.
#include "ecmaps/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <type_traits>

namespace ecmaps {
namespace {

constexpr size_t kShownIndices = 5;

// What is wrong with the elements, for one of them and for several.
struct What {
  const char* one;
  const char* many;
};

constexpr What kMissingVertices{"face refers to missing vertices", "faces refer to missing vertices"};
constexpr What kNonFinite{"vertex has non-finite coordinates", "vertices have non-finite coordinates"};
constexpr What kDegenerate{"face has a repeated vertex or zero area", "faces have a repeated vertex or zero area"};
constexpr What kDuplicate{"face repeats another face's vertices", "faces repeat another face's vertices"};
constexpr What kNonManifoldEdge{"edge is shared by more than two faces", "edges are shared by more than two faces"};
constexpr What kMisoriented{"edge is traversed in the same direction by both faces",
                            "edges are traversed in the same direction by both faces"};
constexpr What kNonManifoldVertex{"vertex joins separate fans of faces", "vertices join separate fans of faces"};

// Formats "defect: N <what> (first: a, b, c)" on one line.
template <typename T, typename Fmt>
[[noreturn]] void fail(const char* defect, What what, const std::vector<T>& items, Fmt fmt) {
  std::ostringstream s;
  s << defect << ": " << items.size() << " " << (items.size() == 1 ? what.one : what.many) << " (first: ";
  for (size_t i = 0; i < std::min(items.size(), kShownIndices); ++i) {
    if (i) s << ", ";
    fmt(s, items[i]);
  }
  if (items.size() > kShownIndices) s << ", ...";
  s << ")";
  throw InvalidMeshError(s.str());
}

// A defect found: thrown as the one-line message, or (all != nullptr) kept
// with every offending element, and the list emptied for the next check.
template <typename T, typename Fmt>
void found(std::vector<Defect>* all, const char* defect, What what, const char* elements, std::vector<T>& items,
           Fmt fmt) {
  if (items.empty()) return;
  if (!all) fail(defect, what, items, fmt);
  Defect d{defect, elements, {}};
  for (const auto& item : items) {
    if constexpr (std::is_same_v<T, int64_t>) {
      d.indices.push_back(item);
    } else {
      d.indices.push_back(item.first);
      d.indices.push_back(item.second);
    }
  }
  all->push_back(std::move(d));
  items.clear();
}

void fmt_index(std::ostream& s, int64_t i) {
  s << i;
}
void fmt_edge(std::ostream& s, const std::pair<int32_t, int32_t>& e) {
  s << "(" << e.first << ", " << e.second << ")";
}

struct HalfEdge {
  int32_t lo, hi;  // undirected key
  int32_t face;
  bool forward;  // true when the face traverses lo -> hi
  bool operator<(const HalfEdge& o) const { return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : face < o.face; }
};

}  // namespace

ValidationReport check_elements(const MeshView& m, const Progress& progress, std::vector<Defect>* all) {
  ValidationReport report;
  if (m.num_faces == 0 || m.num_vertices == 0)
    throw InvalidMeshError("empty mesh: the mesh has " + std::to_string(m.num_vertices) + " vertices and " +
                           std::to_string(m.num_faces) + " faces");
  if (m.num_vertices > INT32_MAX || m.num_faces > INT32_MAX / 3)
    throw InvalidMeshError("mesh too large: at most 2^31 vertices and 7e8 faces are supported");

  std::vector<int64_t> bad;
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("validate");
    for (int k = 0; k < 3; ++k)
      if (m.faces[3 * f + k] < 0 || m.faces[3 * f + k] >= m.num_vertices) {
        bad.push_back(f);
        break;
      }
  }
  if (!bad.empty() && all) {  // the indices cannot be followed: nothing more to check
    found(all, "out-of-range index", kMissingVertices, "faces", bad, fmt_index);
    return report;
  }
  found(all, "out-of-range index", kMissingVertices, "faces", bad, fmt_index);

  std::vector<char> referenced(m.num_vertices, 0);
  for (int64_t i = 0; i < 3 * m.num_faces; ++i) referenced[m.faces[i]] = 1;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (int64_t v = 0; v < m.num_vertices; ++v) {
    if (!referenced[v]) {
      ++report.unreferenced_vertices;
      continue;
    }
    Vec3 p = m.vertex(v);
    if (!p.allFinite()) {
      bad.push_back(v);
      continue;
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  found(all, "NaN/Inf coordinate", kNonFinite, "vertices", bad, fmt_index);
  report.bbox_diagonal = (hi - lo).norm();
  if (!std::isfinite(report.bbox_diagonal))
    throw InvalidMeshError("coordinate overflow: the bounding box diagonal is not finite");
  // The collapse error is an area times a squared distance, a 4th power of
  // the size: past these it overflows or underflows a double, and nothing
  // collapses (1e80) or every face reads as degenerate (1e-80).
  if (report.bbox_diagonal > kMaxDiagonal || (report.bbox_diagonal > 0 && report.bbox_diagonal < kMinDiagonal)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "coordinate scale: the bounding box diagonal is %.3g, outside the %.0e to %.0e EC-MAPS works in: "
                  "scale the mesh",
                  report.bbox_diagonal, kMinDiagonal, kMaxDiagonal);
    throw InvalidMeshError(text);
  }
  return report;
}

ValidationReport validate(const MeshView& m, const Progress& progress, std::vector<Defect>* all) {
  ValidationReport report = check_elements(m, progress, all);
  if (all && !all->empty() && all->back().name == "out-of-range index") return report;
  std::vector<int64_t> bad;

  // Degenerate: a repeated index, or zero area (validate.h).
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("validate");
    Face t = m.face(f);
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      bad.push_back(f);
      continue;
    }
    const Vec3 a = m.vertex(t[0]), b = m.vertex(t[1]), c = m.vertex(t[2]);
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;  // NaN/Inf is its own defect
    if (zero_area(a, b, c)) bad.push_back(f);
  }
  found(all, "degenerate face", kDegenerate, "faces", bad, fmt_index);

  std::vector<std::pair<Face, int64_t>> sorted_faces(m.num_faces);
  for (int64_t f = 0; f < m.num_faces; ++f) {
    Face t = m.face(f);
    std::sort(t.begin(), t.end());
    sorted_faces[f] = {t, f};
  }
  sort_by_vertex(sorted_faces, m.num_vertices, [](const std::pair<Face, int64_t>& x) { return x.first[0]; }, progress,
                 "validate");
  for (size_t i = 1; i < sorted_faces.size(); ++i)
    if (sorted_faces[i].first == sorted_faces[i - 1].first) bad.push_back(sorted_faces[i].second);
  std::sort(bad.begin(), bad.end());
  found(all, "duplicate face", kDuplicate, "faces", bad, fmt_index);

  std::vector<HalfEdge> half(3 * m.num_faces);
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("validate");
    for (int k = 0; k < 3; ++k) {
      int32_t u = m.faces[3 * f + k], v = m.faces[3 * f + (k + 1) % 3];
      half[3 * f + k] = {std::min(u, v), std::max(u, v), int32_t(f), u < v};
    }
  }
  sort_by_vertex(half, m.num_vertices, [](const HalfEdge& h) { return h.lo; }, progress, "validate");
  std::vector<std::pair<int32_t, int32_t>> nonmanifold, misoriented;
  for (size_t i = 0; i < half.size();) {
    progress.poll("validate");
    size_t j = i;
    while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    if (j - i > 2)
      nonmanifold.push_back({half[i].lo, half[i].hi});
    else if (j - i == 2 && half[i].forward == half[i + 1].forward)
      misoriented.push_back({half[i].lo, half[i].hi});
    else if (j - i == 1)
      ++report.boundary_edges;
    i = j;
  }
  found(all, "non-manifold edge", kNonManifoldEdge, "edges", nonmanifold, fmt_edge);
  found(all, "inconsistent orientation", kMisoriented, "edges", misoriented, fmt_edge);

  // Non-manifold vertex: the faces around a vertex form more than one fan.
  // Each face (v, x, y) links x -> y around v; a manifold vertex has one chain.
  std::vector<int64_t> start(m.num_vertices + 1, 0);
  for (int64_t i = 0; i < 3 * m.num_faces; ++i) ++start[m.faces[i] + 1];
  for (int64_t v = 0; v < m.num_vertices; ++v) start[v + 1] += start[v];
  std::vector<std::pair<int32_t, int32_t>> links(3 * m.num_faces);
  std::vector<int64_t> fill(start.begin(), start.end() - 1);
  for (int64_t f = 0; f < m.num_faces; ++f) {
    progress.poll("validate");
    for (int k = 0; k < 3; ++k)
      links[fill[m.faces[3 * f + k]]++] = {m.faces[3 * f + (k + 1) % 3], m.faces[3 * f + (k + 2) % 3]};
  }
  for (int64_t v = 0; v < m.num_vertices; ++v) {
    progress.poll("validate");
    auto first = links.begin() + start[v], last = links.begin() + start[v + 1];
    int64_t n = last - first;
    if (n == 0) continue;
    std::sort(first, last);
    // Walk from a chain start (an x that is no y), else from anywhere (closed
    // fan); the vertex is manifold when one walk visits every face around it.
    std::vector<int32_t> targets;
    targets.reserve(n);
    for (auto it = first; it != last; ++it) targets.push_back(it->second);
    std::sort(targets.begin(), targets.end());
    int32_t origin = first->first;
    for (auto it = first; it != last; ++it)
      if (!std::binary_search(targets.begin(), targets.end(), it->first)) {
        origin = it->first;
        break;
      }
    int32_t cur = origin;
    int64_t walked = 0;
    while (walked < n) {
      auto it = std::lower_bound(first, last, std::make_pair(cur, INT32_MIN));
      if (it == last || it->first != cur) break;
      cur = it->second;
      ++walked;
      if (cur == origin) break;
    }
    if (walked != n) bad.push_back(v);
  }
  found(all, "non-manifold vertex", kNonManifoldVertex, "vertices", bad, fmt_index);
  return report;
}

}  // namespace ecmaps

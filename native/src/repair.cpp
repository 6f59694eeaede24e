// repair: merge, drop, split and orient on request. See repair.h.
#include "ecmaps/repair.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "ecmaps/validate.h"

namespace ecmaps {
namespace {

// Union-find whose root is always the smallest member, so that a merged or
// joined group is named by its first index: deterministic and stable.
struct Groups {
  std::vector<int32_t> up;
  explicit Groups(size_t n) : up(n) { std::iota(up.begin(), up.end(), 0); }
  int32_t find(int32_t a) {
    while (up[a] != a) a = up[a] = up[up[a]];
    return a;
  }
  void join(int32_t a, int32_t b) {
    a = find(a), b = find(b);
    if (a != b) up[std::max(a, b)] = std::min(a, b);
  }
};

// Step 1: each vertex's representative (itself, or the first vertex it is
// merged with).
std::vector<int32_t> merge_vertices(const MeshView& m, const std::vector<char>& used, double h,
                                    RepairReport& report) {
  const int32_t n = int32_t(m.num_vertices);
  Groups groups(n);
  std::vector<int32_t> order;
  for (int32_t v = 0; v < n; ++v)
    if (used[v]) order.push_back(v);
  // Exact duplicates by sorting: however many share a point, this is n log n.
  auto coords = [&](int32_t v) { return std::array<double, 3>{m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]}; };
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) { return coords(a) != coords(b) ? coords(a) < coords(b) : a < b; });
  for (size_t i = 1; i < order.size(); ++i)
    if (coords(order[i]) == coords(order[i - 1])) groups.join(order[i], order[i - 1]);
  if (h > 0) {
    // Distinct points in a grid of cell size h: neighbours are in the 27 cells around.
    std::vector<std::pair<std::array<int64_t, 3>, int32_t>> cells;
    for (size_t i = 0; i < order.size(); ++i) {
      if (i > 0 && coords(order[i]) == coords(order[i - 1])) continue;
      const Vec3 p = m.vertex(order[i]) / h;
      cells.push_back({{int64_t(std::floor(p.x())), int64_t(std::floor(p.y())), int64_t(std::floor(p.z()))}, order[i]});
    }
    std::sort(cells.begin(), cells.end());
    for (const auto& [key, v] : cells)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const std::array<int64_t, 3> k = {key[0] + dx, key[1] + dy, key[2] + dz};
            auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(k, INT32_MIN));
            for (; it != cells.end() && it->first == k; ++it)
              if (it->second != v && (m.vertex(it->second) - m.vertex(v)).norm() <= h) groups.join(v, it->second);
          }
  }
  std::vector<int32_t> rep(n);
  for (int32_t v = 0; v < n; ++v) {
    rep[v] = groups.find(v);
    if (used[v] && rep[v] != v) ++report.merged_vertices;
  }
  return rep;
}

struct HalfEdge {
  int32_t lo, hi, face;
  int8_t corner;  // the face's corner where the edge starts
  bool operator<(const HalfEdge& o) const { return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : face < o.face; }
};

std::vector<HalfEdge> half_edges(const std::vector<int32_t>& F) {
  std::vector<HalfEdge> half(F.size());
  for (size_t f = 0; f < F.size() / 3; ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t u = F[3 * f + k], v = F[3 * f + (k + 1) % 3];
      half[3 * f + k] = {std::min(u, v), std::max(u, v), int32_t(f), int8_t(k)};
    }
  std::sort(half.begin(), half.end());
  return half;
}

// The pairs of faces joined across each edge: every edge keeps at most one
// pair, preferring two faces that run it in opposite directions.
std::vector<std::array<HalfEdge, 2>> joined_pairs(const std::vector<int32_t>& F, RepairReport& report) {
  const std::vector<HalfEdge> half = half_edges(F);
  std::vector<std::array<HalfEdge, 2>> pairs;
  auto forward = [&](const HalfEdge& h) { return F[3 * h.face + h.corner] == h.lo; };
  for (size_t i = 0; i < half.size();) {
    size_t j = i;
    while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    if (j - i > 2) ++report.cut_edges;
    if (j - i >= 2) {
      size_t other = i + 1;
      for (size_t k = i + 1; k < j; ++k)
        if (forward(half[k]) != forward(half[i])) {
          other = k;
          break;
        }
      pairs.push_back({half[i], half[other]});
    }
    i = j;
  }
  return pairs;
}

}  // namespace

RepairedMesh repair(const MeshView& m, const RepairOptions& options) {
  const ValidationReport checked = check_elements(m);
  RepairedMesh out;
  RepairReport& report = out.report;
  std::vector<char> used(m.num_vertices, 0);
  for (int64_t i = 0; i < 3 * m.num_faces; ++i) used[m.faces[i]] = 1;

  // 1-2. Merge, then drop degenerate and repeated faces.
  const double h = std::max(options.merge_tolerance, 0.0) * checked.bbox_diagonal;
  const std::vector<int32_t> rep = merge_vertices(m, used, h, report);
  std::vector<int32_t> F;
  std::vector<int32_t> source_face;
  {
    std::vector<std::pair<std::array<int32_t, 3>, int32_t>> keyed;
    for (int64_t f = 0; f < m.num_faces; ++f) {
      std::array<int32_t, 3> t = {rep[m.faces[3 * f]], rep[m.faces[3 * f + 1]], rep[m.faces[3 * f + 2]]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || zero_area(m.vertex(t[0]), m.vertex(t[1]), m.vertex(t[2]))) {
        ++report.degenerate_faces;
        continue;
      }
      std::array<int32_t, 3> key = t;
      std::sort(key.begin(), key.end());
      keyed.push_back({key, int32_t(f)});
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<int32_t> kept;
    for (size_t i = 0; i < keyed.size(); ++i) {
      if (i > 0 && keyed[i].first == keyed[i - 1].first) {
        ++report.duplicate_faces;
        continue;
      }
      kept.push_back(keyed[i].second);
    }
    std::sort(kept.begin(), kept.end());  // input order
    for (int32_t f : kept) {
      for (int k = 0; k < 3; ++k) F.push_back(rep[m.faces[3 * f + k]]);
      source_face.push_back(f);
    }
  }
  const int32_t nf = int32_t(source_face.size());

  // 3. Fans: corners (face, k) joined across kept edge pairs; each group of
  // corners at a vertex is one fan, and each fan past the first gets a copy.
  const std::vector<std::array<HalfEdge, 2>> pairs = joined_pairs(F, report);
  {
    Groups corners(F.size());
    for (const auto& [a, b] : pairs)
      for (int32_t v : {a.lo, a.hi}) {
        auto corner_of = [&](const HalfEdge& e) {
          return 3 * e.face + (F[3 * e.face + e.corner] == v ? e.corner : (e.corner + 1) % 3);
        };
        corners.join(corner_of(a), corner_of(b));
      }
    std::vector<int32_t> fan_vertex(F.size(), -1), first_fan(m.num_vertices, -1);
    std::vector<int32_t> source_vertex(m.num_vertices);
    std::iota(source_vertex.begin(), source_vertex.end(), 0);
    for (size_t c = 0; c < F.size(); ++c) {
      const int32_t root = corners.find(int32_t(c)), v = F[c];
      if (fan_vertex[root] < 0) {
        if (first_fan[v] < 0) {
          first_fan[v] = root;
          fan_vertex[root] = v;
        } else {
          fan_vertex[root] = int32_t(source_vertex.size());
          source_vertex.push_back(v);
          ++report.split_vertices;
        }
      }
      F[c] = fan_vertex[root];
    }
    // 5 (done here, while the map is at hand): only the vertices faces use.
    std::vector<int32_t> index(source_vertex.size(), -1);
    for (int32_t& v : F) {
      if (index[v] < 0) {
        index[v] = int32_t(out.source_vertex.size());
        out.source_vertex.push_back(source_vertex[v]);
      }
      v = index[v];
    }
    // Removed: neither kept nor merged (unused, or all their faces dropped).
    std::vector<char> kept(m.num_vertices, 0);
    for (int32_t s : out.source_vertex) kept[s] = 1;
    for (int64_t v = 0; v < m.num_vertices; ++v)
      if (!kept[v] && !(used[v] && rep[v] != v)) ++report.removed_vertices;
  }
  // Vertices in order of first use are fine for the core, but users expect
  // their own order: renumber by source vertex (copies after their original).
  {
    std::vector<int32_t> order(out.source_vertex.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int32_t a, int32_t b) { return out.source_vertex[a] < out.source_vertex[b]; });
    std::vector<int32_t> index(order.size());
    std::vector<int32_t> sv(order.size());
    for (size_t i = 0; i < order.size(); ++i) index[order[i]] = int32_t(i), sv[i] = out.source_vertex[order[i]];
    for (int32_t& v : F) v = index[v];
    out.source_vertex.swap(sv);
  }

  // 4. Orientation, breadth-first over faces joined by an edge used by two.
  out.source_corner.resize(F.size());
  for (size_t c = 0; c < F.size(); ++c) out.source_corner[c] = int32_t(c % 3);
  {
    std::vector<std::vector<std::pair<int32_t, bool>>> next(nf);  // neighbour, same direction?
    const std::vector<HalfEdge> half = half_edges(F);
    std::vector<char> open_face(nf, 0);
    for (size_t i = 0; i < half.size();) {
      size_t j = i;
      while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
      if (j - i == 2) {
        const HalfEdge &a = half[i], &b = half[i + 1];
        const bool same = (F[3 * a.face + a.corner] == a.lo) == (F[3 * b.face + b.corner] == b.lo);
        next[a.face].push_back({b.face, same});
        next[b.face].push_back({a.face, same});
      } else {
        for (size_t k = i; k < j; ++k) open_face[half[k].face] = 1;
      }
      i = j;
    }
    std::vector<int8_t> flip(nf, -1);
    std::vector<int32_t> queue, members;
    for (int32_t seed = 0; seed < nf; ++seed) {
      if (flip[seed] >= 0) continue;
      ++report.components;
      bool orientable = true, open = false;
      queue.assign(1, seed);
      members.clear();
      flip[seed] = 0;
      for (size_t q = 0; q < queue.size(); ++q) {
        const int32_t f = queue[q];
        members.push_back(f);
        open |= open_face[f] != 0;
        for (const auto& [g, same] : next[f]) {
          const int8_t want = int8_t(flip[f] ^ (same ? 1 : 0));
          if (flip[g] < 0) {
            flip[g] = want;
            queue.push_back(g);
          } else if (flip[g] != want) {
            orientable = false;
          }
        }
      }
      if (!orientable) {  // a Moebius band: nothing consistent to turn it to
        ++report.non_orientable;
        for (int32_t f : members) flip[f] = 0;
        continue;
      }
      int64_t flips = 0;
      for (int32_t f : members) flips += flip[f];
      bool invert = 2 * flips > int64_t(members.size());  // fewer turns
      if (!open) {  // closed: outward, by the sign of the enclosed volume
        // Relative to one of its points: far from the origin (an offset of
        // 1e7) the triple products would cancel to noise.
        const Vec3 o = m.vertex(out.source_vertex[F[3 * seed]]);
        double volume = 0;
        for (int32_t f : members) {
          const int32_t* t = F.data() + 3 * f;
          const Vec3 a = m.vertex(out.source_vertex[t[0]]) - o, b = m.vertex(out.source_vertex[t[1]]) - o,
                     c = m.vertex(out.source_vertex[t[2]]) - o;
          volume += (flip[f] ? -1.0 : 1.0) * a.dot(b.cross(c));
        }
        invert = volume < 0;
      }
      for (int32_t f : members) {
        if ((flip[f] != 0) != invert) {
          std::swap(F[3 * f + 1], F[3 * f + 2]);
          std::swap(out.source_corner[3 * f + 1], out.source_corner[3 * f + 2]);
          ++report.flipped_faces;
        }
      }
    }
  }

  out.vertices.resize(3 * out.source_vertex.size());
  for (size_t v = 0; v < out.source_vertex.size(); ++v)
    for (int c = 0; c < 3; ++c) out.vertices[3 * v + c] = m.vertices[3 * int64_t(out.source_vertex[v]) + c];
  out.faces = std::move(F);
  out.source_face = std::move(source_face);
  return out;
}

}  // namespace ecmaps

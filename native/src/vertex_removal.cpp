// vertex_removal: triangulations of a removed vertex's hole (MAPS baseline).
// See vertex_removal.h.
#include "ecmaps/vertex_removal.h"

#include <cmath>
#include <limits>

namespace ecmaps {
namespace {

// All triangulations of the sub-polygon i..j (consecutive positions), appended
// to out; the triangle (i, k, j) holds the edge (i, j).
void triangulate(int i, int j, std::vector<Triangulation>& out) {
  if (j - i < 2) {
    out.push_back({});
    return;
  }
  for (int k = i + 1; k < j; ++k) {
    std::vector<Triangulation> left, right;
    triangulate(i, k, left);
    triangulate(k, j, right);
    for (const Triangulation& l : left)
      for (const Triangulation& r : right) {
        Triangulation t = l;
        t.insert(t.end(), r.begin(), r.end());
        t.push_back({i, k, j});
        out.push_back(std::move(t));
      }
  }
}

}  // namespace

std::vector<Triangulation> triangulations(int n) {
  std::vector<Triangulation> out;
  if (n >= 3) triangulate(0, n - 1, out);
  return out;
}

int64_t catalan(int k) {
  int64_t c = 1;  // C(k+1) = C(k) * 2 (2k + 1) / (k + 2), exact in integers
  for (int i = 0; i < k; ++i) c = c * 2 * (2 * i + 1) / (i + 2);
  return c;
}

TriangulationChoice best_triangulation(int n, const std::function<double(int, int, int)>& score, int max_valence) {
  TriangulationChoice best;
  best.score = std::numeric_limits<double>::infinity();
  if (n < 3) return best;
  if (n <= max_valence) {
    for (const Triangulation& t : triangulations(n)) {
      ++best.rated;
      double s = 0;
      for (const auto& tri : t) s += score(tri[0], tri[1], tri[2]);
      if (s < best.score) best.score = s, best.triangles = t;
    }
    return best;
  }
  // Greedy: cut the best-scoring ear (three consecutive corners) until a
  // triangle is left; n - 2 cuts, each rating the remaining ears.
  best.greedy = true;
  best.score = 0;
  std::vector<int> ring(n);
  for (int i = 0; i < n; ++i) ring[i] = i;
  while (ring.size() > 3) {
    const int m = int(ring.size());
    int pick = -1;
    double pick_score = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i) {
      const double s = score(ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
      if (s < pick_score) pick_score = s, pick = i;
    }
    ++best.rated;
    if (pick < 0) {  // every ear forbidden
      best.score = std::numeric_limits<double>::infinity();
      best.triangles.clear();
      return best;
    }
    best.triangles.push_back({ring[(pick + m - 1) % m], ring[pick], ring[(pick + 1) % m]});
    best.score += pick_score;
    ring.erase(ring.begin() + pick);
  }
  best.score += score(ring[0], ring[1], ring[2]);
  best.triangles.push_back({ring[0], ring[1], ring[2]});
  return best;
}

}  // namespace ecmaps

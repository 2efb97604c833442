// Crack-free dicing in ptex space; see dicing.h for the scheme and its sources.
#include "geometry/subdiv/dicing.h"

#include <algorithm>
#include <cmath>

#include "src/core/check.h"

namespace dermis {

namespace {

uint64_t quad_triangles(uint64_t n0, uint64_t n1, uint64_t n2, uint64_t n3) {
  if (n0 == 1 && n1 == 1 && n2 == 1 && n3 == 1) return 2;
  uint64_t ru = std::max({n0, n2, uint64_t(2)}), rv = std::max({n1, n3, uint64_t(2)});
  // interior grid + one stitched strip per side (n outer + m inner segments each)
  return 2 * (ru - 2) * (rv - 2) + n0 + n1 + n2 + n3 + 2 * (ru - 2) + 2 * (rv - 2);
}

uint64_t tri_triangles(uint64_t n0, uint64_t n1, uint64_t n2) {
  if (n0 == 1 && n1 == 1 && n2 == 1) return 1;
  if (n0 == 2 && n1 == 2 && n2 == 2) return 4;
  uint64_t r = std::max({n0, n1, n2, uint64_t(3)});
  return (r - 3) * (r - 3) + n0 + n1 + n2 + 3 * (r - 3);
}

uint32_t rate_at(const Cage& cage, const CageEdges& edges, const std::vector<uint32_t>& rate, uint32_t f, uint32_t k) {
  return rate[edges.face_edge[edges.face_offset[f] + k % cage.face_vertex_counts[f]]];
}

uint64_t face_triangles(const Cage& cage, const CageEdges& edges, PatchLayout layout, const std::vector<uint32_t>& rate,
                        uint32_t f) {
  uint32_t n = cage.face_vertex_counts[f];
  auto r = [&](uint32_t k) -> uint64_t { return rate_at(cage, edges, rate, f, k); };
  if (layout == PatchLayout::triangles) return tri_triangles(r(0), r(1), r(2));
  if (n == 4) return quad_triangles(r(0), r(1), r(2), r(3));
  uint64_t s = 1;
  for (uint32_t k = 0; k < n; ++k) s = std::max(s, r(k) / 2);
  uint64_t total = 0;
  for (uint32_t k = 0; k < n; ++k) total += quad_triangles(r(k) / 2, s, s, r(k + n - 1) / 2);
  return total;
}

DicingPlan finish_plan(const Cage& cage, const CageEdges& edges, PatchLayout layout, std::vector<uint32_t> rate) {
  // why: a non-quad face is split at its edge midpoints, so its edges need even rates for
  // the midpoint to be one of the shared edge vertices.
  if (layout == PatchLayout::quads)
    for (uint32_t f = 0; f < cage.face_count(); ++f)
      if (cage.face_vertex_counts[f] != 4)
        for (uint32_t k = 0; k < cage.face_vertex_counts[f]; ++k) {
          uint32_t& r = rate[edges.face_edge[edges.face_offset[f] + k]];
          r += r & 1u;
        }
  std::vector<uint8_t> skip = faces_without_surface(cage);
  DicingPlan plan;
  for (uint32_t f = 0; f < cage.face_count(); ++f)
    if (!skip[f]) plan.triangles += face_triangles(cage, edges, layout, rate, f);
  if (!rate.empty()) {
    plan.min_rate = *std::min_element(rate.begin(), rate.end());
    plan.max_rate = *std::max_element(rate.begin(), rate.end());
  }
  plan.edge_rate = std::move(rate);
  return plan;
}

struct Corner {
  uint32_t vertex, site;
};

class Dicer {
 public:
  Dicer(const Cage& cage, const CageEdges& edges, PatchLayout layout, const DicingPlan& plan,
        const std::vector<uint8_t>& corner_vertex)
      : cage_(cage),
        edges_(edges),
        layout_(layout),
        rate_(plan.edge_rate),
        corner_vertex_(corner_vertex),
        cage_vertex_(cage.positions.size(), kNoIndex),
        edge_first_(edges.edge_count(), kNoIndex) {
    // why: reserving from the estimate avoids regrowing arrays of tens of millions.
    out.indices.reserve(3 * plan.triangles);
    out.corner_sites.reserve(3 * plan.triangles);
  }

  void face(uint32_t f, uint32_t ptex) {
    uint32_t n = cage_.face_vertex_counts[f];
    if (layout_ == PatchLayout::triangles) return triangle_face(f, ptex);
    if (n == 4) return quad_face(f, ptex);
    polygon_face(f, ptex, n);
  }

  DicedMesh out;

 private:
  uint32_t corner(uint32_t f, uint32_t k) const {
    return cage_.face_vertex_indices[edges_.face_offset[f] + k % cage_.face_vertex_counts[f]];
  }
  uint32_t edge(uint32_t f, uint32_t k) const {
    return edges_.face_edge[edges_.face_offset[f] + k % cage_.face_vertex_counts[f]];
  }

  uint32_t new_vertex() {
    out.position_site.push_back(kNoIndex);
    return uint32_t(out.position_site.size() - 1);
  }
  uint32_t cage_vertex(uint32_t cv) {
    if (cage_vertex_[cv] == kNoIndex) cage_vertex_[cv] = new_vertex();
    return cage_vertex_[cv];
  }
  /// Point j (0..rate) of edge e counted from cage vertex `from`.
  uint32_t edge_point(uint32_t e, uint32_t from, uint32_t j) {
    // why: a degenerate edge (a face repeating a vertex) is infinitely sharp; when its
    // vertex is an infinitely sharp corner too, every refinement of the edge stays at the
    // vertex, so the edge's whole limit is that one point.
    if (edges_.v0[e] == edges_.v1[e] && corner_vertex_[edges_.v0[e]]) return cage_vertex(edges_.v0[e]);
    uint32_t r = rate_[e];
    if (from != edges_.v0[e]) j = r - j;
    if (j == 0) return cage_vertex(edges_.v0[e]);
    if (j == r) return cage_vertex(edges_.v1[e]);
    if (edge_first_[e] == kNoIndex) {
      edge_first_[e] = uint32_t(out.position_site.size());
      for (uint32_t i = 1; i < r; ++i) new_vertex();
    }
    return edge_first_[e] + j - 1;
  }
  Corner site(uint32_t vertex, uint32_t ptex, float u, float v) {
    uint32_t id = uint32_t(out.sites.size());
    out.sites.push_back({ptex, u, v});
    if (out.position_site[vertex] == kNoIndex) out.position_site[vertex] = id;
    return {vertex, id};
  }
  void tri(Corner a, Corner b, Corner c) {
    // why: next to a collapsed (degenerate) edge the stitching meets the same vertex twice;
    // such a triangle has no area.
    if (a.vertex == b.vertex || b.vertex == c.vertex || a.vertex == c.vertex) return;
    out.indices.insert(out.indices.end(), {a.vertex, b.vertex, c.vertex});
    out.corner_sites.insert(out.corner_sites.end(), {a.site, b.site, c.site});
  }

  /// Triangulate the strip between an outer polyline (n+1 points) and an inner one (m+1,
  /// parallel, to its left), advancing whichever side's next segment midpoint comes first.
  void stitch(const std::vector<Corner>& outer, const std::vector<Corner>& inner) {
    size_t n = outer.size() - 1, m = inner.size() - 1, i = 0, j = 0;
    while (i < n || j < m) {
      bool advance_outer = j == m || (i < n && (2 * i + 1) * m <= (2 * j + 1) * n);
      if (advance_outer) {
        tri(outer[i], outer[i + 1], inner[j]);
        ++i;
      } else {
        tri(outer[i], inner[j + 1], inner[j]);
        ++j;
      }
    }
  }

  /// Side s of a ring (counter-clockwise boundary loop starting at the patch's (0,0)).
  static std::vector<Corner> side(const std::vector<Corner>& ring, const uint32_t* n, int s) {
    size_t start = 0;
    for (int k = 0; k < s; ++k) start += n[k];
    std::vector<Corner> pts;
    for (size_t k = 0; k <= n[s]; ++k) pts.push_back(ring[(start + k) % ring.size()]);
    return pts;
  }

  void quad_patch(uint32_t ptex, const std::vector<Corner>& ring, const uint32_t n[4]) {
    if (n[0] == 1 && n[1] == 1 && n[2] == 1 && n[3] == 1) {
      tri(ring[0], ring[1], ring[2]);
      tri(ring[0], ring[2], ring[3]);
      return;
    }
    uint32_t ru = std::max({n[0], n[2], 2u}), rv = std::max({n[1], n[3], 2u});
    std::vector<Corner> grid(size_t(ru + 1) * (rv + 1));
    auto g = [&](uint32_t i, uint32_t j) -> Corner& { return grid[size_t(j) * (ru + 1) + i]; };
    for (uint32_t j = 1; j < rv; ++j)
      for (uint32_t i = 1; i < ru; ++i) g(i, j) = site(new_vertex(), ptex, float(i) / float(ru), float(j) / float(rv));
    for (uint32_t j = 1; j + 1 < rv; ++j)
      for (uint32_t i = 1; i + 1 < ru; ++i) {
        tri(g(i, j), g(i + 1, j), g(i + 1, j + 1));
        tri(g(i, j), g(i + 1, j + 1), g(i, j + 1));
      }
    std::vector<Corner> inner[4];
    for (uint32_t i = 1; i < ru; ++i) inner[0].push_back(g(i, 1));
    for (uint32_t j = 1; j < rv; ++j) inner[1].push_back(g(ru - 1, j));
    for (uint32_t i = ru - 1; i >= 1; --i) inner[2].push_back(g(i, rv - 1));
    for (uint32_t j = rv - 1; j >= 1; --j) inner[3].push_back(g(1, j));
    for (int s = 0; s < 4; ++s) stitch(side(ring, n, s), inner[s]);
  }

  void tri_patch(uint32_t ptex, const std::vector<Corner>& ring, const uint32_t n[3]) {
    if (n[0] == 1 && n[1] == 1 && n[2] == 1) return tri(ring[0], ring[1], ring[2]);
    if (n[0] == 2 && n[1] == 2 && n[2] == 2) {  // the regular level-1 split
      tri(ring[0], ring[1], ring[5]);
      tri(ring[1], ring[2], ring[3]);
      tri(ring[5], ring[3], ring[4]);
      tri(ring[1], ring[3], ring[5]);
      return;
    }
    uint32_t r = std::max({n[0], n[1], n[2], 3u});
    std::vector<Corner> grid(size_t(r + 1) * (r + 1));
    auto g = [&](uint32_t i, uint32_t j) -> Corner& { return grid[size_t(j) * (r + 1) + i]; };
    for (uint32_t j = 1; j + 1 < r; ++j)
      for (uint32_t i = 1; i + j < r; ++i) g(i, j) = site(new_vertex(), ptex, float(i) / float(r), float(j) / float(r));
    for (uint32_t j = 1; j + 1 < r; ++j)
      for (uint32_t i = 1; i + j < r; ++i) {
        if (i + j + 1 <= r - 1) tri(g(i, j), g(i + 1, j), g(i, j + 1));
        if (i + j + 2 <= r - 1) tri(g(i + 1, j), g(i + 1, j + 1), g(i, j + 1));
      }
    std::vector<Corner> inner[3];
    for (uint32_t i = 1; i + 1 < r; ++i) inner[0].push_back(g(i, 1));
    for (uint32_t j = 1; j + 1 < r; ++j) inner[1].push_back(g(r - 1 - j, j));
    for (uint32_t j = r - 2; j >= 1; --j) inner[2].push_back(g(1, j));
    for (int s = 0; s < 3; ++s) stitch(side(ring, n, s), inner[s]);
  }

  /// Ring points of face side k (edge k, corner k to k+1) without its last point.
  template <typename UV>
  void add_side(std::vector<Corner>& ring, uint32_t f, uint32_t k, uint32_t ptex, UV uv) {
    uint32_t e = edge(f, k), r = rate_[e];
    for (uint32_t j = 0; j < r; ++j) {
      auto [u, v] = uv(float(j) / float(r), float(r - j) / float(r));
      ring.push_back(site(edge_point(e, corner(f, k), j), ptex, u, v));
    }
  }

  void quad_face(uint32_t f, uint32_t ptex) {
    std::vector<Corner> ring;
    // ptex quad: (0,0) at corner 0, u toward corner 1, v toward corner 3.
    add_side(ring, f, 0, ptex, [](float t, float) { return std::pair{t, 0.0f}; });
    add_side(ring, f, 1, ptex, [](float t, float) { return std::pair{1.0f, t}; });
    add_side(ring, f, 2, ptex, [](float, float t1) { return std::pair{t1, 1.0f}; });
    add_side(ring, f, 3, ptex, [](float, float t1) { return std::pair{0.0f, t1}; });
    uint32_t n[4] = {rate_[edge(f, 0)], rate_[edge(f, 1)], rate_[edge(f, 2)], rate_[edge(f, 3)]};
    quad_patch(ptex, ring, n);
  }

  void triangle_face(uint32_t f, uint32_t ptex) {
    std::vector<Corner> ring;
    // Loop ptex triangle: (0,0) at corner 0, (1,0) at corner 1, (0,1) at corner 2.
    add_side(ring, f, 0, ptex, [](float t, float) { return std::pair{t, 0.0f}; });
    add_side(ring, f, 1, ptex, [](float t, float t1) { return std::pair{t1, t}; });
    add_side(ring, f, 2, ptex, [](float, float t1) { return std::pair{0.0f, t1}; });
    uint32_t n[3] = {rate_[edge(f, 0)], rate_[edge(f, 1)], rate_[edge(f, 2)]};
    tri_patch(ptex, ring, n);
  }

  /// An n-gon as n ptex quads: quad k has (0,0) at corner k, (1,0) at the midpoint of edge
  /// k, (0,1) at the midpoint of edge k-1 and (1,1) at the face centre.
  void polygon_face(uint32_t f, uint32_t ptex0, uint32_t n) {
    uint32_t s = 1;
    for (uint32_t k = 0; k < n; ++k) s = std::max(s, rate_[edge(f, k)] / 2);
    uint32_t center = new_vertex();
    // spoke k: midpoint of edge k (t = 0) to the centre (t = s)
    std::vector<std::vector<uint32_t>> spoke(n);
    for (uint32_t k = 0; k < n; ++k) {
      spoke[k].push_back(edge_point(edge(f, k), corner(f, k), rate_[edge(f, k)] / 2));
      for (uint32_t t = 1; t < s; ++t) spoke[k].push_back(new_vertex());
      spoke[k].push_back(center);
    }
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t km = (k + n - 1) % n, ptex = ptex0 + k;
      uint32_t e = edge(f, k), em = edge(f, km), half = rate_[e] / 2, half_m = rate_[em] / 2;
      std::vector<Corner> ring;
      for (uint32_t j = 0; j < half; ++j)
        ring.push_back(site(edge_point(e, corner(f, k), j), ptex, float(j) / float(half), 0));
      for (uint32_t t = 0; t < s; ++t) ring.push_back(site(spoke[k][t], ptex, 1, float(t) / float(s)));
      for (uint32_t t = s; t > 0; --t) ring.push_back(site(spoke[km][t], ptex, float(t) / float(s), 1));
      for (uint32_t j = half_m; j < 2 * half_m; ++j)
        ring.push_back(site(edge_point(em, corner(f, km), j), ptex, 0, float(2 * half_m - j) / float(half_m)));
      uint32_t sides[4] = {half, s, s, half_m};
      quad_patch(ptex, ring, sides);
    }
  }

  const Cage& cage_;
  const CageEdges& edges_;
  PatchLayout layout_;
  const std::vector<uint32_t>& rate_;
  const std::vector<uint8_t>& corner_vertex_;
  std::vector<uint32_t> cage_vertex_;
  std::vector<uint32_t> edge_first_;
};

}  // namespace

DicingPlan plan_uniform(const Cage& cage, const CageEdges& edges, PatchLayout layout, int level) {
  return finish_plan(cage, edges, layout, std::vector<uint32_t>(edges.edge_count(), 1u << level));
}

DicingPlan plan_adaptive(const Cage& cage, const CageEdges& edges, PatchLayout layout,
                         const std::vector<float>& edge_pixels, float max_edge_pixels, int max_level) {
  DERMIS_CHECK(edge_pixels.size() == edges.edge_count());
  const uint32_t max_rate = 1u << max_level;
  std::vector<uint32_t> rate(edges.edge_count());
  for (size_t e = 0; e < rate.size(); ++e) {
    double segments = std::ceil(double(edge_pixels[e]) / double(max_edge_pixels));
    // why: an edge behind the camera or with a NaN length gets the finest rate, not 1.
    rate[e] = std::isfinite(segments) ? uint32_t(std::clamp(segments, 1.0, double(max_rate))) : max_rate;
  }
  return finish_plan(cage, edges, layout, std::move(rate));
}

std::vector<uint32_t> ptex_offsets(const Cage& cage, PatchLayout layout) {
  std::vector<uint32_t> first(cage.face_count() + 1, 0);
  for (size_t f = 0; f < cage.face_count(); ++f) {
    uint32_t n = cage.face_vertex_counts[f];
    first[f + 1] = first[f] + ((layout == PatchLayout::triangles || n == 4) ? 1 : n);
  }
  return first;
}

DicedMesh dice(const Cage& cage, const CageEdges& edges, PatchLayout layout, const DicingPlan& plan,
               const std::vector<uint8_t>& skip_face, const std::vector<uint8_t>& corner_vertex) {
  DERMIS_CHECK(skip_face.size() == cage.face_count());
  const std::vector<uint8_t> none(corner_vertex.empty() ? cage.positions.size() : 0, 0);
  DERMIS_CHECK(corner_vertex.empty() || corner_vertex.size() == cage.positions.size());
  std::vector<uint32_t> ptex = ptex_offsets(cage, layout);
  Dicer dicer(cage, edges, layout, plan, corner_vertex.empty() ? none : corner_vertex);
  for (uint32_t f = 0; f < cage.face_count(); ++f)
    if (!skip_face[f]) dicer.face(f, ptex[f]);
  return std::move(dicer.out);
}

}  // namespace dermis

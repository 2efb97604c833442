#include "src/tools/seams.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "src/render/render_scene.h"

namespace dermis {

namespace {

/// A boundary edge of one object (world positions).
struct Edge {
  Vec3 p, q;
  uint32_t object;
  Vec3 n;  ///< unit normal of the edge's triangle
};

uint64_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

/// Edges used by exactly one triangle, after welding bit-equal positions.
void boundary_edges(const SeamMesh& m, uint32_t object, std::vector<Edge>& out) {
  // Weld: the first vertex with each exact position represents it.
  std::unordered_map<uint64_t, std::vector<uint32_t>> by_hash;
  std::vector<uint32_t> weld(m.positions.size());
  for (uint32_t i = 0; i < m.positions.size(); ++i) {
    const Vec3 p = m.positions[i];
    const uint64_t h = (bits(p.x) * 0x9e3779b97f4a7c15ULL) ^ (bits(p.y) * 0xc2b2ae3d27d4eb4fULL) ^ (bits(p.z) << 7);
    auto& list = by_hash[h];
    weld[i] = i;
    for (uint32_t j : list)
      if (m.positions[j].x == p.x && m.positions[j].y == p.y && m.positions[j].z == p.z) {
        weld[i] = j;
        break;
      }
    if (weld[i] == i) list.push_back(i);
  }
  std::unordered_map<uint64_t, int> count;
  auto key = [](uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); };
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = weld[m.indices[t + k]], b = weld[m.indices[t + (k + 1) % 3]];
      if (a != b) ++count[key(a, b)];
    }
  // why: iterate triangles again (not the hash map) so that the order is deterministic.
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const Vec3 p0 = m.positions[m.indices[t]], p1 = m.positions[m.indices[t + 1]], p2 = m.positions[m.indices[t + 2]];
    const Vec3 c = cross(p1 - p0, p2 - p0);
    const float l = length(c);
    const Vec3 n = l > 0 ? c / l : Vec3{};
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = weld[m.indices[t + k]], b = weld[m.indices[t + (k + 1) % 3]];
      if (a != b && count[key(a, b)] == 1) out.push_back({m.positions[a], m.positions[b], object, n});
    }
  }
}

double point_segment_distance(Vec3 x, Vec3 p, Vec3 q) {
  const Vec3 d = q - p;
  const double l2 = double(dot(d, d));
  double t = l2 > 0 ? double(dot(x - p, d)) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const Vec3 c = p + d * float(t);
  return double(length(x - c));
}

/// A uniform grid over boundary segments: each segment is registered in the cells around
/// points along it, so that a point query looks at one cell only.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<Edge>& edges, double cell) : edges_(edges), cell_(cell) {
    for (uint32_t i = 0; i < edges.size(); ++i) {
      const Edge& e = edges[i];
      const double len = double(length(e.q - e.p));
      const int steps = int(std::min(1e6, std::ceil(len / (0.5 * cell_)))) + 1;
      std::set<uint64_t> cells;
      for (int s = 0; s <= steps; ++s) {
        const Vec3 x = e.p + (e.q - e.p) * (float(s) / float(steps));
        const long cx = coord(x.x), cy = coord(x.y), cz = coord(x.z);
        for (long dx = -1; dx <= 1; ++dx)
          for (long dy = -1; dy <= 1; ++dy)
            for (long dz = -1; dz <= 1; ++dz) cells.insert(key(cx + dx, cy + dy, cz + dz));
      }
      for (uint64_t c : cells) grid_[c].push_back(i);
    }
  }
  /// Objects (other than `self`) with a boundary segment within `tol` of x.
  std::vector<uint32_t> near(Vec3 x, uint32_t self, double tol) const {
    std::vector<uint32_t> out;
    auto it = grid_.find(key(coord(x.x), coord(x.y), coord(x.z)));
    if (it == grid_.end()) return out;
    for (uint32_t i : it->second) {
      const Edge& e = edges_[i];
      if (e.object == self || std::find(out.begin(), out.end(), e.object) != out.end()) continue;
      if (point_segment_distance(x, e.p, e.q) <= tol) out.push_back(e.object);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  long coord(float v) const { return long(std::floor(double(v) / cell_)); }
  static uint64_t key(long x, long y, long z) {
    return (uint64_t(x) * 0x9e3779b97f4a7c15ULL) ^ (uint64_t(y) * 0xc2b2ae3d27d4eb4fULL) ^
           (uint64_t(z) * 0x165667b19e3779f9ULL);
  }
  const std::vector<Edge>& edges_;
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid_;
};

std::vector<uint32_t> intersect(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  std::vector<uint32_t> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

float plen(Vec2 v) { return std::sqrt(v.x * v.x + v.y * v.y); }

float luma(const float* p) { return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]; }

}  // namespace

double scene_diagonal(const std::vector<SeamMesh>& meshes) {
  Vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  bool any = false;
  for (const SeamMesh& m : meshes)
    for (Vec3 p : m.positions) {
      lo = vmin(lo, p);
      hi = vmax(hi, p);
      any = true;
    }
  return any ? double(length(hi - lo)) : 0.0;
}

std::vector<Seam> find_seams(const std::vector<SeamMesh>& meshes, double tolerance) {
  std::vector<Edge> edges;
  for (uint32_t i = 0; i < meshes.size(); ++i) boundary_edges(meshes[i], i, edges);
  if (edges.empty()) return {};
  // why: the median edge length keeps a cell at a few segments; never below the tolerance.
  std::vector<double> lengths;
  for (const Edge& e : edges) lengths.push_back(double(length(e.q - e.p)));
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const double cell = std::max({lengths[lengths.size() / 2], 4 * tolerance, 1e-12});
  SegmentGrid grid(edges, cell);
  std::map<std::pair<uint32_t, uint32_t>, Seam> seams;
  for (const Edge& e : edges) {
    std::vector<uint32_t> on = grid.near(e.p, e.object, tolerance);
    if (on.empty()) continue;
    on = intersect(on, grid.near(e.q, e.object, tolerance));
    if (on.empty()) continue;
    on = intersect(on, grid.near((e.p + e.q) * 0.5f, e.object, tolerance));
    for (uint32_t other : on) {
      // why: each shared edge is found from both sides; keep the lower id's edges.
      if (other < e.object) continue;
      Seam& s = seams[{e.object, other}];
      s.a = e.object;
      s.b = other;
      s.segments.push_back(e.p);
      s.segments.push_back(e.q);
      s.normals.push_back(e.n);
      s.length += double(length(e.q - e.p));
    }
  }
  std::vector<Seam> out;
  for (auto& [k, s] : seams) out.push_back(std::move(s));
  return out;
}

std::vector<SeamMesh> seam_meshes(const RenderScene& scene, float time) {
  std::vector<SeamMesh> out;
  for (uint32_t id = 0; id < scene.accel.mesh_count(); ++id) {
    const TriangleMesh& m = scene.accel.mesh(id);
    SeamMesh s;
    s.indices = m.indices;
    // Deforming meshes: between the two time steps around `time`.
    const size_t steps = m.time_steps();
    const float f = time * float(steps - 1);
    const size_t k0 = std::min(size_t(f), steps - 1), k1 = std::min(k0 + 1, steps - 1);
    const float w = f - float(k0);
    const auto& p0 = m.step_positions(k0);
    const auto& p1 = m.step_positions(k1);
    s.positions.resize(p0.size());
    for (size_t i = 0; i < p0.size(); ++i) s.positions[i] = p0[i] * (1 - w) + p1[i] * w;
    const std::vector<Trs>& inst = scene.accel.instance_steps(id);
    if (!inst.empty()) {
      const Transform xf = interpolate_steps(inst, time).transform();
      for (Vec3& p : s.positions) p = xf.point(p);
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<int> object_id_map(const RenderScene& scene, int width, int height) {
  std::vector<int> ids(size_t(width) * height, -1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Ray r = scene.camera->generate_ray({float(x) + 0.5f, float(y) + 0.5f}, {0.5f, 0.5f}, 0.5f);
      if (auto h = scene.accel.intersect(r)) ids[size_t(y) * width + x] = int(h->mesh);
    }
  return ids;
}

std::vector<Vec2> visible_seam_points(const RenderScene& scene, const Seam& seam, int width, int height,
                                      float min_cos) {
  std::vector<Vec2> out;
  const Camera& cam = *scene.camera;
  const Vec3 eye = cam.camera_to_world(0.5f).point({0, 0, 0});
  for (size_t i = 0; i + 1 < seam.segments.size(); i += 2) {
    const Vec3 p = seam.segments[i], q = seam.segments[i + 1];
    Vec2 rp, rq;
    const bool fp = cam.project(p, 0.5f, rp), fq = cam.project(q, 0.5f, rq);
    // Enough points that consecutive ones are at most half a pixel apart on screen.
    const float span = fp && fq ? plen(rq - rp) : 64.0f;
    const int n = std::clamp(int(std::ceil(span / 0.5f)), 1, 100000);
    for (int k = 0; k <= n; ++k) {
      const Vec3 x = p + (q - p) * (float(k) / float(n));
      Vec2 r;
      if (!cam.project(x, 0.5f, r) || !(r.x >= 0 && r.y >= 0 && r.x < float(width) && r.y < float(height))) continue;
      const Vec3 to = x - eye;
      const float dist = length(to);
      if (!(dist > 0)) continue;
      Ray ray{eye, to / dist, 0.0f, dist * 1.001f, 0.5f};
      // why: the seam lies on the surfaces themselves; a hit within 0.1 % of the distance
      // (float error, the other side's facets) is the seam, not an occluder.
      auto h = scene.accel.intersect(ray);
      if (h && h->t < dist * 0.999f) continue;
      // The surface's normal there: the hit's, or (a ray through the very edge may slip
      // between its triangles) that of a's triangle on the edge.
      const Vec3 n = h ? scene.accel.surface(*h, ray).ng : seam.normals[i / 2];
      if (std::abs(dot(n, ray.d)) < min_cos) continue;
      out.push_back(r);
    }
  }
  return out;
}

SeamContrast seam_contrast(const Seam& seam, const std::vector<Vec2>& points, const std::vector<int>& ids,
                           const Image& first, const Image& second, const SeamContrastOptions& options) {
  SeamContrast c;
  c.visible_points = int(points.size());
  for (size_t i = 1; i < points.size(); ++i) {
    const float d = plen(points[i] - points[i - 1]);
    if (d < 1.5f) c.visible_px += d;  // why: gaps between hidden parts are not seam length
  }
  const int W = first.width, H = first.height;
  if (points.empty() || second.width != W || second.height != H) return c;
  const float band = std::max(options.band, 0.5f);
  const float reach = 4 * band;
  // Distance of each pixel centre near the seam to the nearest visible seam point.
  std::vector<float> dist(size_t(W) * H, std::numeric_limits<float>::infinity());
  const int r = int(std::ceil(reach)) + 1;
  for (Vec2 p : points) {
    const int x0 = std::max(0, int(p.x) - r), x1 = std::min(W - 1, int(p.x) + r);
    const int y0 = std::max(0, int(p.y) - r), y1 = std::min(H - 1, int(p.y) + r);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const float d = plen(Vec2{float(x) + 0.5f - p.x, float(y) + 0.5f - p.y});
        float& e = dist[size_t(y) * W + x];
        e = std::min(e, d);
      }
  }
  // Band sums per side: [side][band] mean luminance and variance of the mean.
  double sum[2][2] = {}, vsum[2][2] = {};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float d = dist[size_t(y) * W + x];
      if (!(d < reach)) continue;
      const int id = ids[size_t(y) * W + x];
      const int side = id == int(seam.a) ? 0 : id == int(seam.b) ? 1 : -1;
      if (side < 0) continue;
      const int b = d < band ? 0 : d >= 2 * band ? 1 : -1;
      if (b < 0) continue;
      const double y1 = luma(first.pixel(x, y)), y2 = luma(second.pixel(x, y));
      sum[side][b] += 0.5 * (y1 + y2);
      vsum[side][b] += 0.25 * (y1 - y2) * (y1 - y2);
      ++c.pixels[side][b];
    }
  c.measurable = true;
  for (auto& s : c.pixels)
    for (int n : s) c.measurable = c.measurable && n >= SeamContrast::kMinPixels;
  if (!c.measurable) return c;
  double mean[2][2], v[2][2];
  for (int s = 0; s < 2; ++s)
    for (int b = 0; b < 2; ++b) {
      const double n = c.pixels[s][b];
      mean[s][b] = sum[s][b] / n;
      v[s][b] = vsum[s][b] / (n * n);
    }
  c.contrast = 0.5 * ((mean[0][0] - mean[0][1]) + (mean[1][0] - mean[1][1]));
  c.std_error = 0.5 * std::sqrt(v[0][0] + v[0][1] + v[1][0] + v[1][1]);
  c.reference = 0.5 * (mean[0][1] + mean[1][1]);
  c.relative = c.reference > 0 ? c.contrast / c.reference : 0.0;
  c.z = c.std_error > 0 ? c.contrast / c.std_error : (c.contrast == 0 ? 0.0 : std::copysign(1e30, c.contrast));
  return c;
}

void paint_points(Image& image, const std::vector<Vec2>& points, Rgb colour, float radius) {
  const int a = image.channel_index("A");
  for (Vec2 p : points) {
    const int x0 = std::max(0, int(std::floor(p.x - radius))), x1 = std::min(image.width - 1, int(p.x + radius));
    const int y0 = std::max(0, int(std::floor(p.y - radius))), y1 = std::min(image.height - 1, int(p.y + radius));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        if (plen(Vec2{float(x) + 0.5f - p.x, float(y) + 0.5f - p.y}) > radius + 0.5f) continue;
        float* px = image.pixel(x, y);
        px[0] = colour.r, px[1] = colour.g, px[2] = colour.b;
        if (a >= 0) px[a] = 1;
      }
  }
}

}  // namespace dermis

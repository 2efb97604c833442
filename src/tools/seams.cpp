#include "src/tools/seams.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "src/core/transform.h"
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

double profile_cut_reach(const Material& m, double fraction) {
  if (!m.is_subsurface()) return 0;
  // why: a textured albedo or scale reports its documented constant; the profile's width
  // depends on the albedo only through Burley's fit, weakly.
  Rgb albedo = m.albedo.value;
  for (int k = 0; k < 3; ++k)
    if (!(albedo[k] > 0)) albedo[k] = 0.5f;
  const float scale = m.subsurface.scale.value > 0 ? m.subsurface.scale.value : 1.0f;
  const RgbProfile prof = m.subsurface.profile.build(albedo, scale);
  const double lw[3] = {0.2126, 0.7152, 0.0722};
  double wsum = 0;
  for (int k = 0; k < 3; ++k)
    if (prof.active(k)) wsum += lw[k];
  const double rmax = prof.rmax();
  if (!(wsum > 0) || !(rmax > 0)) return 0;
  // The mass of the luminance-weighted profile beyond a line at distance x: of the ring at
  // radius r > x the fraction acos(x / r) / pi lies across it.
  auto across = [&](double x) {
    constexpr int kSteps = 2000;
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      if (!prof.active(k)) continue;
      for (const WeightedLobe& wl : prof.channels[size_t(k)].lobes) {
        const double hi = wl.lobe.rmax();
        if (!(hi > x)) continue;
        double prev = wl.lobe.cdf(x), mass = 0;
        for (int i = 1; i <= kSteps; ++i) {
          const double r1 = x + (hi - x) * double(i) / kSteps, rm = x + (hi - x) * (double(i) - 0.5) / kSteps;
          const double c1 = wl.lobe.cdf(r1);
          mass += (c1 - prev) * std::acos(std::min(1.0, x / rm)) / 3.14159265358979323846;
          prev = c1;
        }
        sum += lw[k] / wsum * double(wl.weight) * mass;
      }
    }
    return sum;
  };
  double lo = 0, hi = rmax;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (across(mid) > fraction ? lo : hi) = mid;
  }
  return hi;
}

float seam_profile_pixels(const RenderScene& scene, const Seam& seam, double reach_a, double reach_b, int width,
                          int height) {
  const double reach = std::max(reach_a, reach_b);
  if (!(reach > 0)) return 0;
  const Camera& cam = *scene.camera;
  const Transform c2w = cam.camera_to_world(0.5f);
  const Vec3 eye = c2w.point({0, 0, 0});
  std::vector<float> px;
  for (size_t i = 0; i + 1 < seam.segments.size(); i += 2) {
    const Vec3 p = seam.segments[i], q = seam.segments[i + 1], x = (p + q) * 0.5f;
    Vec2 rx, ry;
    if (!cam.project(x, 0.5f, rx) || !(rx.x >= 0 && rx.y >= 0 && rx.x < float(width) && rx.y < float(height)))
      continue;
    // A displacement of `reach` across the view ray (no foreshortening: the widest the
    // profile can look at this depth).
    const Vec3 view = normalize(x - eye);
    Vec3 side = cross(view, q - p);
    if (!(length(side) > 0)) side = cross(view, Vec3{0, 1, 0});
    if (!(length(side) > 0)) continue;
    side = normalize(side);
    if (!cam.project(x + side * float(reach), 0.5f, ry)) continue;
    px.push_back(plen(ry - rx));
  }
  if (px.empty()) return 0;
  std::nth_element(px.begin(), px.begin() + px.size() / 2, px.end());
  return px[px.size() / 2];
}

namespace {

/// The pixels around a seam with what the fit needs of each.
struct BandPixel {
  int chunk;   ///< index of the stretch of seam its nearest seam point lies in
  int side;    ///< 0: object a, 1: object b
  bool seam;   ///< within the seam band (else in the fitted bands)
  double s;    ///< signed distance to the seam / the fit's outer edge, in (-1, 1): negative on a's side
  double lum;  ///< mean luminance of the two renders
  double var;  ///< unbiased variance of `lum`: (Y1 - Y2)^2 / 4
};

/// Terms of the joint fit of one stretch: an intercept per side (a step between the
/// objects' colours), one slope and one curvature shared across the cut.
constexpr int kTerms = 4;

void basis(int side, double s, double x[kTerms]) {
  x[0] = side == 0 ? 1.0 : 0.0;
  x[1] = side == 1 ? 1.0 : 0.0;
  x[2] = s;
  x[3] = s * s;
}

/// Least-squares sums of one stretch: the joint fit to the fitted bands of both sides, and
/// the seam band's pixels to compare with it.
struct StretchFit {
  double m[kTerms][kTerms] = {};  ///< sum of x x^T over fitted pixels
  double xl[kTerms] = {};         ///< sum of x * lum over fitted pixels
  double xs[kTerms] = {};         ///< sum of x over seam pixels
  double seam_sum = 0;            ///< sum of lum over seam pixels
  int fit_n[2] = {}, seam_n[2] = {};
  double inv[kTerms][kTerms] = {};  ///< m^-1 (when `ok`)
  bool ok = false;
  double beta[kTerms] = {};  ///< the fit's coefficients
  double predicted = 0;      ///< sum over seam pixels of the fit
  double u[kTerms] = {};     ///< m^-1 xs: the seam prediction's weights on the fitted pixels
};

/// Inverts the symmetric positive definite `a` (invert4, the transforms' Gauss-Jordan
/// elimination); false when it is singular or badly conditioned (the fitted pixels do not
/// span enough distances on both sides to pin the fit).
bool invert(const double a[kTerms][kTerms], double out[kTerms][kTerms]) {
  static_assert(kTerms == 4, "invert4 inverts 4x4 matrices");
  double diag = 1;
  for (int i = 0; i < kTerms; ++i) diag *= a[i][i];
  if (!(diag > 0)) return false;
  double det = 0;
  if (!invert4(a, out, 0.0, &det)) return false;
  // why: relative to the product of the diagonal (Hadamard's bound), so that the test does
  // not depend on the pixel count; 1e-9 is far below any usable spread of distances.
  return std::abs(det) > 1e-9 * diag;
}

}  // namespace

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
  // The seam band covers the reach of the subsurface profile (where a split set darkens
  // both sides); the fitted bands lie beyond it, as wide again (at least reach - 1 bands).
  const float inner = std::max(band, options.profile_px);
  const float outer = inner + std::max((std::max(options.reach, 3.0f) - 1) * band, options.fit_scale * inner);
  const float chunk = std::max(std::max(options.chunk, 2.0f) * band, outer);
  c.band_px = inner;
  c.outer_px = outer;
  // Distance of each pixel centre near the seam to the nearest visible seam point, and
  // which point that is.
  std::vector<float> dist(size_t(W) * H, std::numeric_limits<float>::infinity());
  std::vector<int> nearest(size_t(W) * H, -1);
  const int r = int(std::ceil(outer)) + 1;
  for (size_t k = 0; k < points.size(); ++k) {
    const Vec2 p = points[k];
    const int x0 = std::max(0, int(p.x) - r), x1 = std::min(W - 1, int(p.x) + r);
    const int y0 = std::max(0, int(p.y) - r), y1 = std::min(H - 1, int(p.y) + r);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const float d = plen(Vec2{float(x) + 0.5f - p.x, float(y) + 0.5f - p.y});
        const size_t i = size_t(y) * W + x;
        if (d < dist[i]) dist[i] = d, nearest[i] = int(k);
      }
  }
  // Stretches of seam: the square tile of `chunk` pixels its nearest seam point lies in, so
  // that every fit sees one short, nearly straight piece of the seam from both sides.
  std::map<std::pair<int, int>, int> chunk_of_tile;
  std::vector<BandPixel> px;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const float d = dist[i];
      if (!(d < outer)) continue;
      const int side = ids[i] == int(seam.a) ? 0 : ids[i] == int(seam.b) ? 1 : -1;
      if (side < 0) continue;
      const Vec2 p = points[size_t(nearest[i])];
      const auto tile = std::make_pair(int(std::floor(p.x / chunk)), int(std::floor(p.y / chunk)));
      const int ck = chunk_of_tile.emplace(tile, int(chunk_of_tile.size())).first->second;
      const double y1 = luma(first.pixel(x, y)), y2 = luma(second.pixel(x, y));
      const double s = (side == 0 ? -1.0 : 1.0) * double(d) / outer;
      px.push_back({ck, side, d < inner, s, 0.5 * (y1 + y2), 0.25 * (y1 - y2) * (y1 - y2)});
    }
  // The least-squares sums per stretch.
  std::vector<StretchFit> fits(chunk_of_tile.size());
  for (const BandPixel& q : px) {
    StretchFit& f = fits[size_t(q.chunk)];
    double x[kTerms];
    basis(q.side, q.s, x);
    if (q.seam) {
      for (int k = 0; k < kTerms; ++k) f.xs[k] += x[k];
      f.seam_sum += q.lum;
      ++f.seam_n[q.side];
    } else {
      for (int k = 0; k < kTerms; ++k) {
        f.xl[k] += x[k] * q.lum;
        for (int l = 0; l < kTerms; ++l) f.m[k][l] += x[k] * x[l];
      }
      ++f.fit_n[q.side];
    }
  }
  // A stretch counts when both sides have fitted pixels enough and seam pixels to compare.
  for (StretchFit& f : fits) {
    f.ok = f.seam_n[0] + f.seam_n[1] >= 1 && std::min(f.fit_n[0], f.fit_n[1]) >= SeamContrast::kMinFitPixels &&
           invert(f.m, f.inv);
    if (!f.ok) continue;
    for (int k = 0; k < kTerms; ++k)
      for (int l = 0; l < kTerms; ++l) {
        f.beta[k] += f.inv[k][l] * f.xl[l];
        f.u[k] += f.inv[k][l] * f.xs[l];
      }
    for (int k = 0; k < kTerms; ++k) f.predicted += f.beta[k] * f.xs[k];
    ++c.chunks;
    for (int s = 0; s < 2; ++s) {
      c.pixels[s][0] += f.seam_n[s];
      c.pixels[s][1] += f.fit_n[s];
    }
  }
  c.measurable = c.chunks > 0;
  for (auto& s : c.pixels)
    for (int k : s) c.measurable = c.measurable && k >= SeamContrast::kMinPixels;
  if (!c.measurable) return c;
  // Per stretch k, the residual of its seam band over its fit, r_k = (sum lum - sum
  // predicted) / n_k over the seam pixels of both sides: linear in the pixels, so its noise
  // variance is the sum of the squared weights times each pixel's variance (seam pixels
  // 1 / n_k, fitted pixels -x^T u / n_k).
  const size_t nk = fits.size();
  std::vector<double> noise(nk, 0.0);
  // The fit's own misfit per stretch, binned by signed distance (half a band per bin) over
  // the fitted bands: n, sum of residuals, sum of variances.
  const float bin_w = 0.5f * band;
  const int half_bins = int(std::ceil(outer / bin_w));
  std::vector<std::array<double, 3>> bins(nk * size_t(2 * half_bins));
  for (const BandPixel& q : px) {
    const StretchFit& f = fits[size_t(q.chunk)];
    if (!f.ok) continue;
    double x[kTerms];
    basis(q.side, q.s, x);
    double w = 1.0;
    if (!q.seam) {
      w = 0;
      for (int k = 0; k < kTerms; ++k) w -= x[k] * f.u[k];
    }
    noise[size_t(q.chunk)] += w * w * q.var;
    if (q.seam) continue;
    double fit = 0;
    for (int k = 0; k < kTerms; ++k) fit += f.beta[k] * x[k];
    const int k = std::clamp(int(std::floor(q.s * outer / bin_w)) + half_bins, 0, 2 * half_bins - 1);
    auto& bin = bins[size_t(q.chunk) * size_t(2 * half_bins) + size_t(k)];
    bin[0] += 1;
    bin[1] += q.lum - fit;
    bin[2] += q.var;
  }
  // Lack of fit: how far a stretch's bins' mean residuals scatter beyond their noise, per
  // bin, after the fit's coefficients. A surface that does not follow the fit beside the cut
  // (an ear's fold a few pixels off it) may be as far off over the seam band, so this
  // variance is added to the stretch's: z then says "stands out from the noise AND from how
  // well the surface next to it follows a smooth curve". The stretches are combined by
  // their precision, so that one where the surface is not smooth counts for less.
  double sum_w = 0, resid = 0, pred = 0, lof_sum = 0;
  int lof_n = 0;
  for (size_t ck = 0; ck < nk; ++ck) {
    const StretchFit& f = fits[ck];
    if (!f.ok) continue;
    const double n = double(f.seam_n[0] + f.seam_n[1]);
    double excess = 0;
    int used = 0;
    for (int k = 0; k < 2 * half_bins; ++k) {
      const auto& bin = bins[ck * size_t(2 * half_bins) + size_t(k)];
      if (bin[0] < 1) continue;
      const double m = bin[1] / bin[0];
      excess += m * m - bin[2] / (bin[0] * bin[0]);
      ++used;
    }
    const double lof = used > kTerms ? std::max(0.0, excess / (used - kTerms)) : 0.0;
    const double v = noise[ck] / (n * n) + lof;
    if (!(v > 0)) continue;
    const double w = 1 / v;
    sum_w += w;
    resid += w * (f.seam_sum - f.predicted) / n;
    pred += w * f.predicted / n;
    lof_sum += lof;
    ++lof_n;
  }
  if (!(sum_w > 0)) {
    c.measurable = false;
    return c;
  }
  c.contrast = resid / sum_w;
  c.reference = pred / sum_w;
  c.std_error = std::sqrt(1 / sum_w);
  c.relative = c.reference > 0 ? c.contrast / c.reference : 0.0;
  c.z = c.std_error > 0 ? c.contrast / c.std_error : (c.contrast == 0 ? 0.0 : std::copysign(1e30, c.contrast));
  c.misfit = lof_n ? std::sqrt(lof_sum / lof_n) : 0.0;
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

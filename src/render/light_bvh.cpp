// Light BVH (Conty Estevez and Kulla, HPG 2018): orientation-bounded clusters, importance
// per shading point, built by the surface area orientation heuristic.
#include "src/render/light_bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/frame.h"

namespace dermis {

namespace {

/// cos(max(0, a - b)) and sin(max(0, a - b)) for angles a, b in [0, pi] given by their
/// sines and cosines.
float cos_sub_clamped(float sin_a, float cos_a, float sin_b, float cos_b) {
  return cos_a > cos_b ? 1.0f : cos_a * cos_b + sin_a * sin_b;
}
float sin_sub_clamped(float sin_a, float cos_a, float sin_b, float cos_b) {
  return cos_a > cos_b ? 0.0f : sin_a * cos_b - cos_a * sin_b;
}

/// Rotation of unit v about unit axis k by angle a (Rodrigues).
Vec3 rotate(Vec3 v, Vec3 k, float a) {
  float c = std::cos(a), s = std::sin(a);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

/// The smallest cone containing cones (a, theta_a) and (b, theta_b).
void union_cone(Vec3 a, float cos_a, Vec3 b, float cos_b, Vec3& axis, float& cos_o) {
  if (cos_a <= -1 || cos_b <= -1) {
    axis = a;
    cos_o = -1;
    return;
  }
  float ta = std::acos(std::clamp(cos_a, -1.0f, 1.0f)), tb = std::acos(std::clamp(cos_b, -1.0f, 1.0f));
  float td = std::acos(std::clamp(dot(a, b), -1.0f, 1.0f));
  if (std::min(td + tb, kPi) <= ta) {
    axis = a;
    cos_o = cos_a;
    return;
  }
  if (std::min(td + ta, kPi) <= tb) {
    axis = b;
    cos_o = cos_b;
    return;
  }
  float to = (ta + td + tb) / 2;
  if (to >= kPi) {
    axis = a;
    cos_o = -1;
    return;
  }
  // Rotate a towards b until the cone reaches both.
  Vec3 k = cross(a, b);
  if (length_squared(k) < 1e-12f) {
    Vec3 s, t;
    orthonormal_basis(a, s, t);
    k = s;  // opposite axes: any perpendicular rotation axis
  }
  axis = normalize(rotate(a, normalize(k), to - ta));
  cos_o = std::cos(to);
}

float surface_area(const LightBounds& b) {
  Vec3 d = b.hi - b.lo;
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

}  // namespace

float light_importance(const LightBounds& b, Vec3 p, Vec3 n) {
  if (!(b.phi > 0)) return 0;
  Vec3 pc = (b.lo + b.hi) * 0.5f;
  float r2 = length_squared(b.hi - b.lo) * 0.25f;  // bounding sphere radius^2
  Vec3 wi = p - pc;                                // from the cluster to the point
  float d2 = length_squared(wi);
  float d = std::sqrt(d2);
  wi = d > 0 ? wi / d : Vec3{0, 0, 1};
  // Half-angle of the bounding sphere seen from p (every direction from inside it).
  float cos_b = -1, sin_b = 0;
  if (d2 > r2) {
    float sin2 = r2 / d2;
    sin_b = std::sqrt(sin2);
    cos_b = safe_sqrt(1 - sin2);
  }
  // Emitter side: the normal closest to the direction towards p.
  float cos_w = dot(b.axis, wi);
  if (b.two_sided) cos_w = std::abs(cos_w);
  float sin_w = safe_sqrt(1 - cos_w * cos_w);
  float sin_o = safe_sqrt(1 - b.cos_o * b.cos_o);
  float cos_x = cos_sub_clamped(sin_w, cos_w, sin_o, b.cos_o);
  float sin_x = sin_sub_clamped(sin_w, cos_w, sin_o, b.cos_o);
  float cos_p = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
  if (cos_p <= b.cos_e) return 0;
  // why: inside or near the box, the distance to its centre means nothing; its radius
  // bounds the estimate.
  float imp = b.phi * cos_p / std::max(d2, r2);
  if (length_squared(n) > 0) {
    // Receiver side: the direction towards the cluster closest to n.
    float cos_i = -dot(n, wi);
    float sin_i = safe_sqrt(1 - cos_i * cos_i);
    imp *= std::max(cos_sub_clamped(sin_i, cos_i, sin_b, cos_b), 0.0f);
  }
  return imp;
}

LightBounds union_bounds(const LightBounds& a, const LightBounds& b) {
  if (!(a.phi > 0)) return b;
  if (!(b.phi > 0)) return a;
  LightBounds u;
  u.lo = vmin(a.lo, b.lo);
  u.hi = vmax(a.hi, b.hi);
  u.phi = a.phi + b.phi;
  union_cone(a.axis, a.cos_o, b.axis, b.cos_o, u.axis, u.cos_o);
  u.cos_e = std::min(a.cos_e, b.cos_e);
  u.two_sided = a.two_sided || b.two_sided;
  return u;
}

float orientation_measure(float cos_o, float cos_e) {
  float to = std::acos(std::clamp(cos_o, -1.0f, 1.0f)), te = std::acos(std::clamp(cos_e, -1.0f, 1.0f));
  float tw = std::min(to + te, kPi);
  float sin_o = std::sin(to);
  return 2 * kPi * (1 - cos_o) + kPi / 2 * (2 * tw * sin_o - std::cos(to - 2 * tw) - 2 * to * sin_o + cos_o);
}

LightBvh::LightBvh(const std::vector<LightBounds>& bounds, const std::vector<int>& ids) {
  std::vector<Item> items;
  int max_id = -1;
  for (size_t i = 0; i < ids.size(); ++i) {
    max_id = std::max(max_id, ids[i]);
    // A light that emits nothing is never chosen (the BSDF strategy alone finds it).
    if (!(bounds[i].phi > 0)) continue;
    items.push_back({bounds[i], ids[i], (bounds[i].lo + bounds[i].hi) * 0.5f});
  }
  leaf_of_.assign(size_t(max_id + 1), -1);
  if (items.empty()) return;
  nodes_.reserve(2 * items.size() - 1);
  build(items, 0, items.size(), -1, 0);
  // The cut: nodes at depth kCutDepth, and the leaves above it.
  std::vector<std::pair<int, int>> stack = {{0, 0}};
  while (!stack.empty()) {
    auto [k, d] = stack.back();
    stack.pop_back();
    if (nodes_[size_t(k)].child < 0 || d == kCutDepth) {
      cut_.push_back(k);
      continue;
    }
    stack.push_back({nodes_[size_t(k)].child, d + 1});
    stack.push_back({k + 1, d + 1});
  }
}

float LightBvh::tree_importance(Vec3 p, Vec3 n) const {
  float sum = 0;
  for (int k : cut_) sum += light_importance(nodes_[size_t(k)].b, p, n);
  return sum;
}

int LightBvh::build(std::vector<Item>& items, size_t begin, size_t end, int parent, int depth) {
  int index = int(nodes_.size());
  nodes_.push_back({});
  nodes_[size_t(index)].parent = parent;
  if (end - begin == 1) {
    nodes_[size_t(index)].b = items[begin].b;
    nodes_[size_t(index)].light = items[begin].id;
    leaf_of_[size_t(items[begin].id)] = index;
    return index;
  }
  LightBounds all;
  Vec3 clo = items[begin].centroid, chi = clo;
  for (size_t i = begin; i < end; ++i) {
    all = union_bounds(all, items[i].b);
    clo = vmin(clo, items[i].centroid);
    chi = vmax(chi, items[i].centroid);
  }
  // Surface area orientation heuristic over 12 buckets of centroids per axis: the cost of
  // a child is phi * M_Omega * area, times Kr = (largest extent / extent along the axis)
  // against splitting thin boxes across their thin side.
  constexpr int kBuckets = 12;
  Vec3 ext = all.hi - all.lo;
  float max_ext = std::max({ext.x, ext.y, ext.z});
  float best_cost = std::numeric_limits<float>::infinity();
  int best_axis = -1, best_split = -1;
  auto bucket_of = [&](const Item& it, int axis) {
    float f = (it.centroid[axis] - clo[axis]) / (chi[axis] - clo[axis]);
    return std::clamp(int(f * kBuckets), 0, kBuckets - 1);
  };
  auto cost = [](const LightBounds& b) {
    return b.phi > 0 ? b.phi * orientation_measure(b.cos_o, b.cos_e) * surface_area(b) : 0.0f;
  };
  // why: past this depth, halving bounds the tree's depth (pmf() walks paths of at most
  // kMaxDepth nodes) whatever the lights' layout.
  bool heuristic = depth < kMaxDepth - 40;
  for (int axis = 0; axis < 3 && heuristic; ++axis) {
    if (!(chi[axis] > clo[axis])) continue;
    LightBounds bucket[kBuckets];
    for (size_t i = begin; i < end; ++i) {
      int k = bucket_of(items[i], axis);
      bucket[k] = union_bounds(bucket[k], items[i].b);
    }
    float kr = ext[axis] > 0 ? max_ext / ext[axis] : 1.0f;
    for (int s = 1; s < kBuckets; ++s) {
      LightBounds l, r;
      for (int k = 0; k < s; ++k) l = union_bounds(l, bucket[k]);
      for (int k = s; k < kBuckets; ++k) r = union_bounds(r, bucket[k]);
      if (!(l.phi > 0) || !(r.phi > 0)) continue;
      float c = kr * (cost(l) + cost(r));
      if (c < best_cost) {
        best_cost = c;
        best_axis = axis;
        best_split = s;
      }
    }
  }
  size_t mid;
  if (best_axis >= 0) {
    auto it = std::stable_partition(items.begin() + long(begin), items.begin() + long(end),
                                    [&](const Item& x) { return bucket_of(x, best_axis) < best_split; });
    mid = size_t(it - items.begin());
  } else {
    mid = (begin + end) / 2;  // coincident centroids: halve the list as given
  }
  if (mid == begin || mid == end) mid = (begin + end) / 2;
  nodes_[size_t(index)].b = all;
  build(items, begin, mid, index, depth + 1);
  int second = build(items, mid, end, index, depth + 1);
  nodes_[size_t(index)].child = second;
  return index;
}

std::optional<LightPick> LightBvh::sample(Vec3 p, Vec3 n, float u) const {
  if (empty()) return std::nullopt;
  int node = 0;
  float pmf = 1;
  while (nodes_[size_t(node)].child >= 0) {
    int c0 = node + 1, c1 = nodes_[size_t(node)].child;
    float i0 = light_importance(nodes_[size_t(c0)].b, p, n);
    float i1 = light_importance(nodes_[size_t(c1)].b, p, n);
    if (!(i0 + i1 > 0)) return std::nullopt;
    float p0 = i0 / (i0 + i1);
    // The same random number picks every level, rescaled into the chosen interval.
    if (u < p0) {
      node = c0;
      pmf *= p0;
      u = std::min(u / p0, kOneMinusEpsilon);
    } else {
      node = c1;
      pmf *= 1 - p0;
      u = std::min((u - p0) / (1 - p0), kOneMinusEpsilon);
    }
  }
  return LightPick{nodes_[size_t(node)].light, pmf};
}

float LightBvh::pmf(Vec3 p, Vec3 n, int light) const {
  if (light < 0 || size_t(light) >= leaf_of_.size() || leaf_of_[size_t(light)] < 0) return 0;
  // The path from the root, then the same products as sample() in the same order.
  int path[kMaxDepth + 1];
  int len = 0;
  for (int k = leaf_of_[size_t(light)]; k >= 0 && len <= kMaxDepth; k = nodes_[size_t(k)].parent) path[len++] = k;
  float pmf = 1;
  for (int i = len - 1; i > 0; --i) {
    int node = path[i], next = path[i - 1];
    int c0 = node + 1, c1 = nodes_[size_t(node)].child;
    float i0 = light_importance(nodes_[size_t(c0)].b, p, n);
    float i1 = light_importance(nodes_[size_t(c1)].b, p, n);
    if (!(i0 + i1 > 0)) return 0;
    float p0 = i0 / (i0 + i1);
    pmf *= next == c0 ? p0 : 1 - p0;
  }
  return pmf;
}

int LightBvh::depth() const {
  int d = 0;
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].child >= 0) continue;
    int k = int(i), l = 0;
    while (nodes_[size_t(k)].parent >= 0) {
      k = nodes_[size_t(k)].parent;
      ++l;
    }
    d = std::max(d, l);
  }
  return d;
}

}  // namespace dermis

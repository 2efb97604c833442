#pragma once
/// A bounding volume hierarchy over area lights for choosing one light per shading point
/// in proportion to an estimate of its contribution there (Conty Estevez and Kulla,
/// "Importance Sampling of Many Lights with Adaptive Tree Splitting", HPG 2018, sections
/// 4.1-4.3: orientation bounds, the importance measure and the surface area orientation
/// heuristic). pbrt-v4's BVHLightSampler follows the same paper; this tree keeps one light
/// per leaf and traverses with a single random number, without the paper's splitting.
///
/// Importance of a cluster with bounds b at a point p with unit normal n (eq. 3 of the
/// paper): phi * cos(theta') * cos(theta_i') / d^2, where d is the distance from p to the
/// box centre (at least the box's bounding radius, so that the estimate stays finite near
/// and inside the box), theta' = max(0, theta - theta_o - theta_b) is the smallest angle
/// between the direction from the cluster to p and a normal the cone allows (theta_b: the
/// half-angle the box's bounding sphere subtends at p), zero importance when theta' exceeds
/// theta_e, and theta_i' = max(0, theta_i - theta_b) the receiving angle to n (the factor is
/// 1 when n = 0). The probability of a light is the product, along its path from the root,
/// of each node's importance over the sum of it and its sibling's, so that it depends on p
/// and n; pmf() recomputes exactly the products sample() takes.

#include <optional>
#include <vector>

#include "src/render/lights.h"

namespace dermis {

/// Importance of a light cluster with bounds `b` at point p with unit normal n (n = 0: a
/// point that receives from every direction). 0 when nothing in the cluster can reach p
/// (or reach it from above n's horizon).
float light_importance(const LightBounds& b, Vec3 p, Vec3 n);
/// Bounds of the union of two clusters.
LightBounds union_bounds(const LightBounds& a, const LightBounds& b);
/// The orientation measure M_Omega of the surface area orientation heuristic: the
/// integral over the directions a cluster emits into, weighted by the cosine beyond the
/// normal cone (eq. 1 of the paper); pi for a one-sided planar emitter.
float orientation_measure(float cos_o, float cos_e);

struct LightPick {
  int light = -1;  ///< index into the scene's light list
  float pmf = 0;   ///< probability of choosing it
};

class LightBvh {
 public:
  LightBvh() = default;
  /// A tree over the lights `ids` (scene light indices) with their bounds; deterministic
  /// for a given input order.
  LightBvh(const std::vector<LightBounds>& bounds, const std::vector<int>& ids);
  bool empty() const { return nodes_.empty(); }
  /// Importance of the whole tree at (p, n): the sum over the nodes kCutDepth levels down
  /// (or the shallower leaves), a far better estimate of the tree's irradiance near or
  /// inside its bounds than the root's bound alone (whose distance is clamped to the
  /// whole scene's radius). Used to choose between the tree and the lights at infinity.
  float tree_importance(Vec3 p, Vec3 n) const;
  /// A light of the tree chosen by importance at (p, n) with u in [0,1), and the
  /// probability of that choice given that the tree is sampled; nullopt when every light
  /// has zero importance.
  std::optional<LightPick> sample(Vec3 p, Vec3 n, float u) const;
  /// The probability that sample(p, n, .) returns scene light `light` (0 if not in the tree).
  float pmf(Vec3 p, Vec3 n, int light) const;
  /// Number of nodes and depth of the deepest leaf (for tests and statistics).
  size_t node_count() const { return nodes_.size(); }
  int depth() const;

 private:
  struct Node {
    LightBounds b;
    int child = -1;   // second child (the first is the next node); -1 for a leaf
    int light = -1;   // scene light index of a leaf
    int parent = -1;  // -1 for the root
  };
  struct Item {
    LightBounds b;
    int id;
    Vec3 centroid;
  };
  static constexpr int kMaxDepth = 96;
  static constexpr int kCutDepth = 4;  // at most 16 nodes in the cut
  int build(std::vector<Item>& items, size_t begin, size_t end, int parent, int depth);

  std::vector<Node> nodes_;
  std::vector<int> leaf_of_;  // scene light index -> leaf node (-1)
  std::vector<int> cut_;      // the nodes whose importances sum to tree_importance()
};

}  // namespace dermis

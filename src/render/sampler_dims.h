#pragma once
/// Which sampler dimension pair each random decision of a path uses. A path's camera
/// sample takes the first kCameraDims pairs; bounce k then owns kDimsPerBounce pairs from
/// kCameraDims + k * kDimsPerBounce, so that a decision at bounce k uses the same
/// low-discrepancy dimensions whatever the earlier bounces drew. Decisions beyond one per
/// pair (the k-th probe hit's light sample, the tangent probes of split axes) use digitally
/// shifted copies of the same named pair, stratified over the pixel's samples as the pair is.
/// Decisions whose values multiply use joint pairs instead (Sampler::joint_2d).

#include <cstdint>

#include "src/core/sampler.h"

namespace dermis {

/// Camera sample pairs: pixel filter, lens, shutter time (reserved: the time is drawn from
/// the first vertex's net, kShutterTimePair).
enum class CameraDim : uint32_t { filter = 0, lens = 1, time = 2, count };
inline constexpr uint32_t kCameraDims = uint32_t(CameraDim::count);

/// Pairs of one bounce.
enum class BounceDim : uint32_t {
  branch = 0,    ///< y: which probe hit the path continues from (x unused: a BSDF lobe is chosen
                 ///< within its direction pair, CoatedDiffuse::sample; a subsurface entry's coat
                 ///< branch within the probe pair, scatter_subsurface)
  light = 1,     ///< the light sample at a BSDF vertex (but the first of a blurred frame: the net's
                 ///< pair 1, below), and the coat's (shifted) at a subsurface entry
  scatter = 2,   ///< the BSDF direction (the same exception); at a subsurface entry's subsurface
                 ///< branch, the coat's direction traced for the emission it reaches
  roulette = 3,  ///< x: Russian roulette
  /// The vertex's net (BounceSampler::joint: one 8D Owen-scrambled Sobol' point):
  /// - pair 0: a subsurface entry's coat branch (x below p_coat, then the coat's direction)
  ///   or probe: x axis/channel/lobe/radius, y angle (split axes: shifted copies 1, 2);
  /// - pair 1: the light sample at a subsurface exit (probe hit k: copy k), and at the first
  ///   BSDF vertex of a blurred frame;
  /// - pair 2: the exit's continuation direction, and that vertex's BSDF direction;
  /// - pair 3: x, at bounce 0 only, the camera's shutter time (kShutterTimePair); y, the
  ///   choice of light at a subsurface exit (hit k: copy k) and at the first BSDF vertex of a
  ///   blurred frame (kLightPickPair).
  /// Decisions that multiply are one net, so their interaction is stratified, not only each
  /// factor: the probe's hit weight and what its exit receives; and, on moving objects, the
  /// shutter time (which moves the first hit) and what the first vertex samples there.
  probe = 4,
  pick = 5,      ///< x: which light (NEE; not at a subsurface exit: kLightPickPair); y: the probe hit
                 ///< kept by `probe_hits: one`
  count
};
inline constexpr uint32_t kDimsPerBounce = 6;
static_assert(uint32_t(BounceDim::count) <= kDimsPerBounce, "a bounce uses more pairs than it owns");

/// The shutter time is pair 3 of bounce 0's net (BounceDim::probe), x: joint with the
/// probe, the light sample and the direction at the first vertex, which the time moves on a
/// moving object (with the time padded, or joint with the pixel filter only, that product
/// converges at the Monte Carlo rate: bench/cycles/RESULTS.md step 10).
inline constexpr uint32_t kShutterTimePair = 3;
inline float shutter_time_sample(const Sampler& s) {
  return s.joint_2d(kCameraDims + uint32_t(BounceDim::probe), kShutterTimePair, 0).x;
}

/// The light's choice at a subsurface exit is y of the net's pair 3 (Sobol' dimension 7),
/// joint with the probe and the light sample it picks for: a padded number there left the
/// product of the hit weight and which light lit the exit at the Monte Carlo rate.
inline constexpr uint32_t kLightPickPair = 3;

/// The dimensions of one bounce of one path sample.
class BounceSampler {
 public:
  BounceSampler(Sampler& s, int depth) : s_(s), base_(kCameraDims + uint32_t(depth) * kDimsPerBounce) {}
  /// The low-discrepancy pair of dimension `d`.
  Vec2 get(BounceDim d) {
    s_.set_dimension(base_ + uint32_t(d));
    return s_.next_2d();
  }
  /// The k-th extra (hashed) pair of dimension `d`, k >= 1 (k = 0 would be get(d)'s role).
  Vec2 extra(BounceDim d, uint32_t k) const { return s_.extra_2d(base_ + uint32_t(d), k); }
  /// The k-th digitally shifted copy of the pair of dimension `d` (Sampler::shifted_2d):
  /// low-discrepancy over the pixel's samples like get(d); k = 0 is get(d)'s pair.
  Vec2 shifted(BounceDim d, uint32_t k) const { return s_.shifted_2d(base_ + uint32_t(d), k); }
  /// Pair j (0 to 3) of the 8D net point whose first pair is shifted(d, k) (Sampler::joint_2d).
  Vec2 joint(BounceDim d, uint32_t j, uint32_t k) const { return s_.joint_2d(base_ + uint32_t(d), j, k); }

 private:
  Sampler& s_;
  uint32_t base_;
};

/// The light's choice at a subsurface exit of probe hit stream k (and, k = 0, at the first
/// BSDF vertex of a blurred frame): y of the net's pair kLightPickPair.
inline float exit_light_pick(const BounceSampler& bs, uint32_t k) {
  return bs.joint(BounceDim::probe, kLightPickPair, k).y;
}

}  // namespace dermis

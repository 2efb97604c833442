#pragma once
// Shapes where curvature and thinness matter at the subsurface profile's scale, as small
// render scenes for comparing the probe estimator with the area-sampling reference (the
// render tests and bench/sss_reference_bench.cpp share them): spheres of 1, 3 and 10 mean
// free paths, a thin ear-like fin lit from behind, a concave corner, and a subdivided head
// with ears; each still, as a rigid instance or as a deforming mesh under an open shutter.
#include <memory>
#include <vector>

#include "src/render/render_scene.h"
#include "tests/support/stats.h"

namespace dermis::test {

enum class SssShape { sphere_1mfp, sphere_3mfp, sphere_10mfp, fin, corner, head, count };
enum class SssMotion { still, rigid, deforming, count };

const char* shape_name(SssShape s);
const char* motion_name(SssMotion m);
/// The spheres and the head: surfaces that curve within the profile's radius.
bool is_curved(SssShape s);

/// The estimator and its options for one render.
struct SssVariant {
  SubsurfaceEstimator estimator = SubsurfaceEstimator::probe;
  ProbeAxes axes = ProbeAxes::mis;
  ProbeHits hits = ProbeHits::all;
  ProbeChannels channels = ProbeChannels::mis;
  bool adaptive_normal_probability = false;
  ChannelWeights channel_weights = ChannelWeights::spread;
  int reference_samples = 32;
  bool radial_disk_weight = false;   ///< the negative control (Cycles' radial weights)
  bool reference_area_only = false;  ///< reference triangles by area alone
};

/// The probe estimator's options compared with the reference: every axis strategy with all
/// hits shaded and with one chosen, a probe per channel (`each`) with each axis strategy and
/// with one hit chosen, p_n from the curvature (`auto`), and channels chosen uniformly (the
/// seed's) besides by spread (the material default, every other case) (the render tests and
/// the bench run the same list).
struct ProbeOptionCase {
  const char* name;
  ProbeAxes axes;
  ProbeHits hits;
  ProbeChannels channels = ProbeChannels::mis;
  bool adaptive_normal_probability = false;  ///< probe_normal_probability "auto"
  ChannelWeights channel_weights = ChannelWeights::spread;  ///< the material default
};
inline constexpr ProbeOptionCase kProbeOptionCases[] = {
    {"mis/all", ProbeAxes::mis, ProbeHits::all},
    {"mis/one", ProbeAxes::mis, ProbeHits::one},
    {"normal/all", ProbeAxes::normal, ProbeHits::all},
    {"normal/one", ProbeAxes::normal, ProbeHits::one},
    {"split/all", ProbeAxes::split, ProbeHits::all},
    {"split/one", ProbeAxes::split, ProbeHits::one},
    {"mis/all/each", ProbeAxes::mis, ProbeHits::all, ProbeChannels::each},
    {"mis/one/each", ProbeAxes::mis, ProbeHits::one, ProbeChannels::each},
    {"split/all/each", ProbeAxes::split, ProbeHits::all, ProbeChannels::each},
    {"mis/all/auto", ProbeAxes::mis, ProbeHits::all, ProbeChannels::mis, true},
    {"mis/all/uniform", ProbeAxes::mis, ProbeHits::all, ProbeChannels::mis, false, ChannelWeights::uniform}};

struct SssRender {
  int width = 20, height = 20, spp = 16;
  uint64_t seed = 1;
};

/// The scene of `shape` moving by `motion`, its one subsurface material rendered by
/// `variant`: a Burley profile with mean free paths (1, 0.5, 0.25) x the shape's scale,
/// Lambert boundaries, one distant light (delta), max_depth 1 (light at the exits only).
std::unique_ptr<RenderScene> sss_shape_scene(SssShape shape, SssMotion motion, const SssVariant& variant,
                                             const SssRender& render);

/// Per region of the image (bands across the shape's interesting direction) and channel:
/// the pixel differences a - b and the values of b, over pixels that either image covers.
struct RegionStats {
  MeanVar diff[3];
  MeanVar b[3];
};
inline constexpr int kSssRegions = 4;
std::vector<RegionStats> region_stats(const Image& a, const Image& b, SssShape shape);
/// The same over the whole image (one region).
RegionStats image_stats(const Image& a, const Image& b);

}  // namespace dermis::test

#pragma once
/// Light selection for next-event estimation: which light a shading point samples, and
/// the probability of that choice, which the integrator also needs when a BSDF-sampled ray
/// hits a light (the MIS weight of Veach 1997, ch. 9, with the selection probability in
/// the light strategy's density).
///
/// Three samplers: uniform, by emitted power, and a light BVH (Conty Estevez and Kulla
/// 2018) whose probabilities depend on the point and its normal. All of them use the same
/// rule for which lights next-event estimation samples at all (nee_light):
///
///   Every light is sampled, except a constant environment (no map) when the scene has any
///   other light.
///
/// Why this is unbiased: a light that next-event estimation never chooses has selection
/// probability 0, so the light strategy's density for it is 0 and a BSDF-sampled ray that
/// reaches it gets MIS weight 1 (strategy_weight in direct_light.h gives weight 1 whatever
/// the direct strategy). The estimate of that light is then BSDF sampling alone, which is
/// unbiased because every BSDF samples every direction where it is non-zero. Why it is a
/// good choice for a constant environment: its radiance is the same from every direction,
/// so a cosine-sampled diffuse ray reaches it with a density exactly proportional to the
/// integrand (zero variance for its share), whereas light-sampling it uniformly over the
/// sphere wastes half its samples below the horizon and takes light samples away from the
/// lights that need them (Cycles 3.4 likewise never light-samples a constant world). Alone,
/// it is still light-sampled (it then costs no other light anything). Delta lights are
/// always sampled: no BSDF ray can find them.
///
/// The BVH sampler chooses among the lights at infinity it samples (by irradiance_bound at
/// n) and the tree of area lights (by LightBvh::tree_importance), then descends the tree.
/// Power is the light's luminance power, with lights at infinity counted over the scene's
/// bounding sphere (Light::power). A light whose power or bound is 0 is never chosen.

#include <memory>
#include <optional>
#include <vector>

#include "src/render/light_bvh.h"
#include "src/render/lights.h"
#include "src/scene/shot.h"

namespace dermis {

/// Whether next-event estimation samples lights[i] (the rule above; with
/// `constant_environment` set, a constant environment is sampled like any light, for
/// comparisons in benchmarks).
bool nee_light(const std::vector<Light>& lights, size_t i, bool constant_environment = false);

class LightSampler {
 public:
  virtual ~LightSampler() = default;
  /// A light for a shading point p with unit normal n (n = 0 for a point that receives
  /// from every direction), from u in [0,1); nullopt when no light can be chosen there.
  virtual std::optional<LightPick> sample(Vec3 p, Vec3 n, float u) const = 0;
  /// The probability that sample(p, n, .) chooses light `light` (an index into the
  /// scene's lights); 0 for a light it never chooses there.
  virtual float pmf(Vec3 p, Vec3 n, int light) const = 0;
  virtual LightSampling type() const = 0;
};

/// A sampler of the given type over `lights`; `scene_radius` bounds the scene (for the
/// power of lights at infinity); `constant_environment` as in nee_light.
std::unique_ptr<LightSampler> make_light_sampler(LightSampling type, const std::vector<Light>& lights,
                                                 float scene_radius, bool constant_environment = false);

/// The shot-file name of a sampler type ("uniform", "power", "bvh").
const char* light_sampling_name(LightSampling type);

}  // namespace dermis

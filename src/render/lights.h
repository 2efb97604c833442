#pragma once
/// Lights: quad and sphere area lights (geometry in the Embree scene, so that camera and
/// BSDF rays find them and they occlude shadow rays on their emitting side), distant lights
/// with an angular size, and environments (constant or lat-long map, importance-sampled by
/// luminance).
///
/// Sampling, per light, as a solid-angle density at the shading point:
/// - rectangular quads: uniform in the solid angle they subtend (Ureña, Fajardo, King,
///   "An Area-Preserving Parametrization for Spherical Rectangles", EGSR 2013), with area
///   sampling below SphericalRectangle::kMinSolidAngle (where the two densities agree to
///   a fraction of a percent and the parametrization loses precision); quads whose edges
///   are not perpendicular (parallelograms) are area-sampled everywhere;
/// - spheres: uniform in the cone of directions they subtend, with 1 - cos(theta_max)
///   computed as sin^2/(1 + cos) so that tiny or distant spheres keep a finite density;
/// - distant lights: uniform in their cone (delta when the angle is 0);
/// - environments: by the map's luminance times sin(theta), uniform over the sphere
///   without a map.

#include <optional>
#include <vector>

#include "src/core/image.h"
#include "src/core/ray.h"
#include "src/core/rgb.h"
#include "src/core/sampling.h"
#include "src/render/spherical_rectangle.h"
#include "src/scene/shot.h"

namespace dermis {

struct LightSample {
  Vec3 wi;     ///< unit direction from the shading point to the light
  float dist;  ///< distance to the sampled point (infinity for distant/environment)
  Rgb Li;      ///< radiance arriving along -wi
  float pdf;   ///< solid-angle density (1 for a delta light)
  bool delta;
};

/// Where an area light's emission can go, for the light BVH (Conty Estevez and Kulla,
/// "Importance Sampling of Many Lights with Adaptive Tree Splitting", HPG 2018): a box
/// bounding the emitter, a cone bounding its surface normals (axis, cos of the half-angle
/// theta_o) and the spread of emission about each normal (cos theta_e; 0 for a
/// hemisphere), and `phi`, the luminance of its largest radiant intensity in W/sr (radiance
/// times the largest projected area), so that phi / d^2 is the irradiance it gives a
/// facing point far away.
struct LightBounds {
  Vec3 lo{0}, hi{0};
  float phi = 0;
  Vec3 axis{0, 0, 1};
  float cos_o = 1;
  float cos_e = 0;
  bool two_sided = false;
};

/// The largest irradiance (luminance) a light at infinity gives a surface with unit normal
/// n (n = 0: a surface facing it): E max(0, cos) for a distant light (to the cone's nearest
/// edge for an angular one), pi times the average radiance for an environment.
struct IrradianceBound {
  float E = 0;
  Vec3 dir{0, 0, 1};  ///< towards a distant light
  float cos_half = 1;
  bool directional = false;
  float operator()(Vec3 n) const;
};

class Light {
 public:
  /// `map` is the loaded lat-long image for an environment with a map (else null).
  Light(const LightDesc& desc, const Image* map);

  /// A direction from p towards the light. `n`, when not zero, is the normal of the lobe
  /// the sample is for: a rectangle sampled by solid angle then puts more of its samples
  /// where the cosine to n is larger (a bilinear warp of u by the cosines at its corners,
  /// as pbrt-v4 does), and pdf() must be given the same n.
  std::optional<LightSample> sample(Vec3 p, Vec2 u, Vec3 n = {}) const;
  /// Solid-angle density of sample() producing direction wi from p (with the normal n it
  /// was given), given that a ray from p along wi reaches this light (at distance t for
  /// area lights).
  float pdf(Vec3 p, Vec3 wi, float t, Vec3 n = {}) const;
  /// Ray-light intersection for area lights (a reference for tests: renders find area
  /// lights through Accel); returns the distance and sets `Le`.
  std::optional<float> intersect(const Ray& ray, Rgb& Le) const;
  /// Radiance reaching from direction d for lights at infinity (distant, environment).
  Rgb Le_infinite(Vec3 d) const;
  /// Emitted radiance of an area light (the same everywhere on its emitting side).
  Rgb radiance() const { return L_; }
  bool is_area() const { return type_ == LightType::Quad || type_ == LightType::Sphere; }
  bool is_infinite() const { return !is_area(); }
  bool is_delta() const { return type_ == LightType::Distant && cos_half_ >= 1.0f; }
  /// An environment without a map: radiance the same from every direction.
  bool is_constant_environment() const { return type_ == LightType::Environment && !map_; }
  LightType type() const { return type_; }
  /// Luminance of the emitted power (W). Lights at infinity count the power they send into
  /// a scene bounded by a sphere of `scene_radius`: pi R^2 E for a distant light, 4 pi^2 R^2
  /// times the average radiance for an environment.
  float power(float scene_radius) const;
  /// The irradiance bound of a light at infinity (E = 0 for area lights).
  IrradianceBound irradiance_bound() const;
  float irradiance_bound(Vec3 n) const { return irradiance_bound()(n); }
  /// Bounds of an area light's emission (area lights only).
  LightBounds bounds() const;
  /// Whether a quad's edges are perpendicular (it is then sampled by solid angle).
  bool is_rectangle() const { return rectangle_; }
  /// Sample a rectangle by area everywhere instead of by solid angle (for comparisons in
  /// benchmarks; renders always use solid angle).
  void set_area_sampling_only(bool on) { area_only_ = on; }

  // Shape of an area light, for building its geometry.
  Vec3 corner() const { return corner_; }
  Vec3 edge_u() const { return eu_; }
  Vec3 edge_v() const { return ev_; }
  bool two_sided() const { return two_sided_; }
  Vec3 center() const { return center_; }
  float radius() const { return radius_; }

 private:
  Rgb env_lookup(Vec3 d) const;
  Vec2 dir_to_uv(Vec3 d) const;
  Vec3 uv_to_dir(Vec2 uv) const;

  LightType type_;
  Rgb L_;  // radiance (or irradiance for a delta distant light)
  // quad
  Vec3 corner_, eu_, ev_, n_;
  float area_ = 0;
  bool two_sided_ = false;
  bool rectangle_ = false;
  SphericalRectangle::Edges rect_edges_{};  ///< when rectangle_
  bool area_only_ = false;
  // sphere
  Vec3 center_;
  float radius_ = 0;
  // distant
  Vec3 to_light_;
  float cos_half_ = 1;
  Rgb E_;  // irradiance on a facing surface
  // environment
  const Image* map_ = nullptr;
  float rot_cos_ = 1, rot_sin_ = 0;
  float average_luminance_ = 0;  // over the sphere, per steradian
  Distribution2D dist_;
};

}  // namespace dermis

#pragma once
/// The BSDF the integrator evaluates and samples at a shading point, in the local shading
/// frame (normal = +z, see src/core/frame.h). All BSDFs here are one-sided reflection: a
/// direction with z <= 0 gets zero value and zero pdf, and sample() fails when wo.z <= 0
/// (the integrator flips the frame to face the viewer first).

#include <optional>
#include <variant>

#include "shading/bsdf/bsdf_sample.h"
#include "shading/bsdf/coated_diffuse.h"
#include "shading/bsdf/lambert.h"

namespace dermis {

/// A value type: a tagged set of lobes built from material parameters at each hit, with no
/// heap allocation (the coat's table is shared, built once per process).
class Bsdf {
 public:
  /// Lambertian reflection; `albedo` clamped to [0, 1].
  static Bsdf diffuse(Rgb albedo);
  /// GGX dielectric coat over a Lambert base (model in coated_diffuse.h). `roughness` in
  /// [0, 1] (alpha = roughness^2), `ior` relative to the outside, clamped to [1, 3]; the
  /// coat fades out below 1.05, and an index within 1e-4 of 1 gives plain diffuse.
  static Bsdf coated_diffuse(Rgb albedo, float roughness, float ior);

  /// f(wo, wi), WITHOUT the cosine; zero below the horizon.
  Rgb eval(Vec3 wo, Vec3 wi) const;
  /// Solid-angle pdf of sample() for wi. Integrates to one over the sphere, less the mass
  /// of the samples sample() rejects (coat reflections mirrored below the horizon).
  float pdf(Vec3 wo, Vec3 wi) const;
  /// Importance-sampled incident direction from `u` in [0,1)^2 (a lobe choice is nested in
  /// u.x: CoatedDiffuse::sample). nullopt when no valid sample exists (wo below the
  /// surface, a reflection below the horizon).
  std::optional<BsdfSample> sample(Vec3 wo, Vec2 u) const;
  /// Base albedo, for the albedo AOV.
  Rgb albedo() const;

  /// True for the coated variant.
  bool is_coated() const { return std::holds_alternative<CoatedDiffuse>(lobes_); }

 private:
  explicit Bsdf(Lambert l) : lobes_(l) {}
  explicit Bsdf(CoatedDiffuse c) : lobes_(c) {}
  std::variant<Lambert, CoatedDiffuse> lobes_;
};

}  // namespace dermis

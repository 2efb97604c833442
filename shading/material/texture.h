#pragma once
/// Textures as shading sees them: an interface evaluated at a UV coordinate with its pixel
/// footprint, and the material inputs that are either a constant or a texture. The image
/// implementation (OpenImageIO's TextureSystem) lives in src/io and is injected when the
/// shot's materials are built; procedural textures live here.

#include <cmath>
#include <cstdint>
#include <memory>

#include "src/core/rgb.h"
#include "src/core/vec.h"

namespace dermis {

/// How carefully a lookup filters over its footprint.
/// - `fine`: what a pixel shows directly (the camera's first hit): anisotropic MIP
///   filtering (bilinear probes along the footprint's longer axis, two levels blended);
///   bicubic (B-spline) interpolation where texels are large on screen (magnified).
/// - `coarse`: values blurred again before they reach a pixel (a probe hit's entry albedo,
///   which the profile blurs; the shading of later bounces): one bilinear probe within one
///   MIP level, the finest whose texels are at least as wide as the footprint's larger axis
///   (no anisotropy, no blend of two levels). The same footprint, a cheaper kernel.
enum class TextureFilter : uint8_t { fine, coarse };

/// Where a texture is looked up: the UV coordinate (OBJ convention: v up) and the UV
/// footprint of one pixel at the shading point (the change of uv per pixel along the two
/// screen axes), which sets the filter width, and the filter's quality.
struct TextureContext {
  Vec2 uv;
  Vec2 duvdx, duvdy;
  TextureFilter filter = TextureFilter::fine;
};

class Texture;

/// One texture of a joint lookup (Texture::lookup_joint): what is asked of it and where the
/// answer goes.
/// why no default member values: an array of them is built per shading point, and zeroing
/// it first cost more than the rest of its set-up (an aggregate initializer still zeroes
/// the members it leaves out).
struct TextureRequest {
  const Texture* texture;
  int channels;  ///< 3: a colour (rgb), 1: a scalar (the first channel)
  float* out;    ///< `channels` values
  Vec2* grad;    ///< when not null, the scalar's gradient in uv (scalar_gradient)
  Vec2 step;     ///< scalar_gradient's difference step (where the texture needs one)
};

/// A filtered texture in the renderer's working colour space (scene-linear). Thread-safe:
/// evaluated concurrently by every render thread; deterministic for a given context.
class Texture {
 public:
  virtual ~Texture() = default;
  /// Filtered colour at the context (a one-channel texture is replicated to grey).
  virtual Rgb rgb(const TextureContext& ctx) const = 0;
  /// Filtered scalar at the context: the first channel.
  virtual float scalar(const TextureContext& ctx) const = 0;
  /// The filtered scalar and its gradient in uv (d/du, d/dv) at the context, for bump
  /// mapping. This default differences scalar() forward over `step` (du, dv: two more
  /// lookups); an image texture returns its filter's own derivatives from one lookup.
  virtual float scalar_gradient(const TextureContext& ctx, Vec2 step, Vec2& grad) const {
    const float h = scalar(ctx);
    TextureContext cu = ctx, cv = ctx;
    cu.uv.x += step.x;
    cv.uv.y += step.y;
    grad = {(scalar(cu) - h) / step.x, (scalar(cv) - h) / step.y};
    return h;
  }
  /// Whether `other` can be looked up together with this texture (lookup_joint): image
  /// textures of one system whose files are laid out alike share their coordinate work.
  /// This default joins nothing.
  virtual bool joins(const Texture& other) const {
    (void)other;
    return false;
  }
  /// Looks up r[0], r[1], ..., r[n - 1] at one context, r[0].texture being this texture and
  /// every other one joined to it (joins). Each result is exactly what its own rgb, scalar
  /// or scalar_gradient returns (and counts as one lookup). This default looks each up alone.
  virtual void lookup_joint(const TextureContext& ctx, const TextureRequest* r, int n) const {
    for (int k = 0; k < n; ++k) lookup_one(ctx, r[k]);
  }
  /// One request alone, through rgb, scalar or scalar_gradient.
  static void lookup_one(const TextureContext& ctx, const TextureRequest& r) {
    if (r.channels == 3) {
      const Rgb c = r.texture->rgb(ctx);
      r.out[0] = c.r, r.out[1] = c.g, r.out[2] = c.b;
    } else if (r.grad) {
      r.out[0] = r.texture->scalar_gradient(ctx, r.step, *r.grad);
    } else {
      r.out[0] = r.texture->scalar(ctx);
    }
  }
};

/// A colour input of a material: a constant, or a texture.
struct RgbInput {
  Rgb value;  ///< the constant (and what a textured input reports where no UVs exist)
  std::shared_ptr<const Texture> texture;

  bool is_constant() const { return !texture; }
  Rgb eval(const TextureContext& ctx) const { return texture ? texture->rgb(ctx) : value; }
};

/// A scalar input of a material: a constant, or a texture's first channel.
struct FloatInput {
  float value = 0;
  std::shared_ptr<const Texture> texture;

  bool is_constant() const { return !texture; }
  float eval(const TextureContext& ctx) const { return texture ? texture->scalar(ctx) : value; }
  /// The value and its uv gradient (Texture::scalar_gradient; zero for a constant).
  float eval_gradient(const TextureContext& ctx, Vec2 step, Vec2& grad) const {
    if (!texture) {
      grad = {0, 0};
      return value;
    }
    return texture->scalar_gradient(ctx, step, grad);
  }
};

/// A procedural checker in UV space: `scale` squares per UV unit, alternating colours `a`
/// (where floor(u s) + floor(v s) is even) and `b`. Unfiltered (point sampled).
class CheckerTexture final : public Texture {
 public:
  CheckerTexture(float scale, Rgb a, Rgb b) : scale_(scale), a_(a), b_(b) {}
  Rgb rgb(const TextureContext& ctx) const override {
    // why double and fmod: floor(uv * scale) of a large UV need not fit an integer type.
    double i = std::floor(double(ctx.uv.x) * scale_) + std::floor(double(ctx.uv.y) * scale_);
    return std::fmod(i, 2.0) != 0 ? b_ : a_;
  }
  float scalar(const TextureContext& ctx) const override { return rgb(ctx).r; }

 private:
  float scale_;
  Rgb a_, b_;
};

}  // namespace dermis

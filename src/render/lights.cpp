#include "src/render/lights.h"

#include <cmath>
#include <limits>

#include "src/core/frame.h"
#include "src/render/spherical_rectangle.h"

namespace dermis {

static constexpr float kInf = std::numeric_limits<float>::infinity();

Light::Light(const LightDesc& d, const Image* map) : type_(d.type), L_(d.color * d.intensity) {
  switch (d.type) {
    case LightType::Quad: {
      corner_ = d.corner;
      eu_ = d.edge_u;
      ev_ = d.edge_v;
      n_ = cross(eu_, ev_);
      area_ = length(n_);
      n_ = n_ / area_;
      two_sided_ = d.two_sided;
      // why: 1e-5 of the edge lengths (0.0006 degrees) is far below what a user means as a
      // parallelogram and above the rounding of edges typed as perpendicular.
      rectangle_ = std::abs(dot(eu_, ev_)) <= 1e-5f * length(eu_) * length(ev_);
      if (rectangle_) rect_edges_ = SphericalRectangle::edges(corner_, eu_, ev_);
      break;
    }
    case LightType::Sphere:
      center_ = d.center;
      radius_ = d.radius;
      break;
    case LightType::Distant: {
      to_light_ = normalize(-d.direction);
      float half = d.angle_degrees * kPi / 360.0f;
      cos_half_ = std::cos(half);
      E_ = L_;
      // Irradiance E on a facing surface from a uniform disk of angular radius h is
      // L * pi * sin^2(h): the user gives E, we store the radiance.
      if (cos_half_ < 1.0f) L_ = L_ / (kPi * sqr(std::sin(half)));
      break;
    }
    case LightType::Environment: {
      map_ = map;
      float rot = d.rotation_degrees * kPi / 180.0f;
      rot_cos_ = std::cos(rot);
      rot_sin_ = std::sin(rot);
      average_luminance_ = L_.luminance();
      if (map_) {
        // Sample texels by luminance times the sin(theta) of their row (the lat-long
        // map's solid-angle stretch).
        int w = map_->width, h = map_->height;
        std::vector<float> lum(size_t(w) * h);
        double sum = 0, weight = 0;
        for (int y = 0; y < h; ++y) {
          float s = std::sin(kPi * (float(y) + 0.5f) / float(h));
          for (int x = 0; x < w; ++x) {
            float l = std::max(map_->rgb(x, y).luminance(), 0.0f);
            lum[size_t(y) * w + x] = l * s;
            sum += double(l) * s;
            weight += s;
          }
        }
        dist_ = Distribution2D(lum, w, h);
        average_luminance_ = weight > 0 ? float(sum / weight) * L_.luminance() : 0.0f;
      }
      break;
    }
  }
}

// Lat-long convention: u = 0.5 at -z, increasing with atan2(x, -z); v = 0 at +y (top row).
Vec2 Light::dir_to_uv(Vec3 d) const {
  Vec3 r{rot_cos_ * d.x - rot_sin_ * d.z, d.y, rot_sin_ * d.x + rot_cos_ * d.z};
  float u = 0.5f + std::atan2(r.x, -r.z) * kInv2Pi;
  float v = std::acos(std::clamp(r.y, -1.0f, 1.0f)) * kInvPi;
  return {u - std::floor(u), std::clamp(v, 0.0f, kOneMinusEpsilon)};
}

Vec3 Light::uv_to_dir(Vec2 uv) const {
  float phi = (uv.x - 0.5f) * 2 * kPi, theta = uv.y * kPi;
  float st = std::sin(theta);
  Vec3 r{st * std::sin(phi), std::cos(theta), -st * std::cos(phi)};
  return {rot_cos_ * r.x + rot_sin_ * r.z, r.y, -rot_sin_ * r.x + rot_cos_ * r.z};
}

Rgb Light::env_lookup(Vec3 d) const {
  if (!map_) return L_;
  Vec2 uv = dir_to_uv(d);
  int x = std::min(int(uv.x * float(map_->width)), map_->width - 1);
  int y = std::min(int(uv.y * float(map_->height)), map_->height - 1);
  return L_ * map_->rgb(x, y);
}

Rgb Light::Le_infinite(Vec3 d) const {
  if (type_ == LightType::Environment) return env_lookup(d);
  if (type_ == LightType::Distant && cos_half_ < 1.0f && dot(d, to_light_) >= cos_half_) return L_;
  return {};
}

namespace {

/// 1 - cos(theta_max) of the cone a sphere of radius r subtends at distance^2 d2 > r^2,
/// without the cancellation of 1 - sqrt(1 - sin^2) for small spheres.
float sphere_cone_height(float r, float d2) {
  float sin2 = r * r / d2;
  return sin2 / (1 + safe_sqrt(1 - sin2));
}

/// The weights at u's four corners (00, 10, 01, 11) of the cosine warp of a rectangle `sr`
/// (solid angle above kMinSolidAngle) seen by a lobe of normal n: the cosine from n to each
/// corner, at least 0.01 (every part of the light keeps some density). False when n is zero,
/// or when the four differ by less than kWarpSpread: the warp would then change little and
/// cost its inversion at every density evaluation (the choice depends on p, n and the light
/// alone, so sample() and pdf() make the same one).
bool corner_cosines(const SphericalRectangle& sr, Vec3 n, double w[4]) {
  // why 1.25: on examples/04_subsurface (a 5 x 2.2 light close behind the objects) the warp
  // lowers the variance by 7-14 %; on a light a few of its sizes away (examples/01_demo,
  // bench/cycles) by under 2 % for 3 % more time.
  constexpr double kWarpSpread = 1.25;
  if (!(length_squared(n) > 0)) return false;
  sr.corner_cosines(n, w);
  double lo = 1e30, hi = 0;
  for (int k = 0; k < 4; ++k) {
    w[k] = std::max(0.01, w[k]);
    if (!std::isfinite(w[k])) return false;
    lo = std::min(lo, w[k]);
    hi = std::max(hi, w[k]);
  }
  return hi > kWarpSpread * lo;
}

/// A sample of the density on [0, 1] proportional to (1 - x) a + x b (a, b >= 0, not both
/// 0), by inverting its CDF in the form without cancellation.
double sample_linear(double u, double a, double b) {
  if (u <= 0) return 0;
  const double x = u * (a + b) / (a + std::sqrt((1 - u) * a * a + u * b * b));
  return std::min(x, 1.0 - 1e-12);
}

/// The bilinear density on [0, 1]^2 with values proportional to w at the corners.
double bilinear_pdf(double x, double y, const double w[4]) {
  const double v = (1 - x) * (1 - y) * w[0] + x * (1 - y) * w[1] + (1 - x) * y * w[2] + x * y * w[3];
  return 4 * v / (w[0] + w[1] + w[2] + w[3]);
}

/// A sample of bilinear_pdf: y from its marginal, then x given y.
void sample_bilinear(double& x, double& y, const double w[4]) {
  y = sample_linear(y, w[0] + w[1], w[2] + w[3]);
  x = sample_linear(x, (1 - y) * w[0] + y * w[2], (1 - y) * w[1] + y * w[3]);
}

}  // namespace

std::optional<LightSample> Light::sample(Vec3 p, Vec2 u, Vec3 n) const {
  switch (type_) {
    case LightType::Quad: {
      // A one-sided quad lights only the side its normal points to.
      float side = dot(p - corner_, n_);
      if (!two_sided_ && !(side > 0)) return std::nullopt;
      if (rectangle_ && !area_only_) {
        SphericalRectangle sr(p, rect_edges_);
        double S = sr.solid_angle();
        if (S >= SphericalRectangle::kMinSolidAngle) {
          double u1 = u.x, u2 = u.y, warp = 1, cw[4];
          if (corner_cosines(sr, n, cw)) {
            sample_bilinear(u1, u2, cw);
            warp = bilinear_pdf(u1, u2, cw);
          }
          Vec3 w = sr.sample(u1, u2) - p;
          float d = length(w);
          if (!(d > 0) || !(warp > 0)) return std::nullopt;
          return LightSample{w / d, d, L_, float(warp / S), false};
        }
      }
      Vec3 q = corner_ + eu_ * u.x + ev_ * u.y;
      Vec3 w = q - p;
      float d2 = length_squared(w);
      float d = std::sqrt(d2);
      if (!(d > 0)) return std::nullopt;
      w = w / d;
      float cos_l = std::abs(dot(w, n_));
      if (cos_l <= 0) return std::nullopt;
      // Uniform area sampling converted to solid angle.
      return LightSample{w, d, L_, d2 / (cos_l * area_), false};
    }
    case LightType::Sphere: {
      Vec3 to_c = center_ - p;
      float d2 = length_squared(to_c);
      if (d2 <= radius_ * radius_) return std::nullopt;  // inside: not lit from this light
      float d = std::sqrt(d2);
      float height = sphere_cone_height(radius_, d2);
      // Uniform in the cone: 1 - cos(theta) uniform in [0, height].
      float h = u.x * height;
      float cos_t = 1 - h, sin2_t = h * (2 - h), sin_t = safe_sqrt(sin2_t);
      float phi = 2 * kPi * u.y;
      Frame f = Frame::from_normal(to_c / d);
      Vec3 w = normalize(f.to_world({sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t}));
      // Near root of the ray-sphere intersection; r^2 - d^2 sin^2 has no cancellation
      // since sin^2(theta) <= r^2 / d^2 by construction.
      float t = d * cos_t - safe_sqrt(radius_ * radius_ - d2 * sin2_t);
      return LightSample{w, std::max(t, 0.0f), L_, 1.0f / (2 * kPi * height), false};
    }
    case LightType::Distant: {
      if (cos_half_ >= 1.0f) return LightSample{to_light_, kInf, L_, 1.0f, true};
      Frame f = Frame::from_normal(to_light_);
      Vec3 w = f.to_world(square_to_uniform_cone(u, cos_half_));
      return LightSample{w, kInf, L_, 1.0f / (2 * kPi * (1 - cos_half_)), false};
    }
    case LightType::Environment: {
      if (!map_) {
        Vec3 w = square_to_uniform_sphere(u);
        return LightSample{w, kInf, L_, kInv4Pi, false};
      }
      float pdf_uv;
      Vec2 uv = dist_.sample(u, pdf_uv);
      float st = std::sin(uv.y * kPi);
      if (!(pdf_uv > 0) || !(st > 0)) return std::nullopt;
      Vec3 w = uv_to_dir(uv);
      return LightSample{w, kInf, env_lookup(w), pdf_uv / (2 * kPi * kPi * st), false};
    }
  }
  return std::nullopt;
}

float Light::pdf(Vec3 p, Vec3 wi, float t, Vec3 n) const {
  switch (type_) {
    case LightType::Quad: {
      if (!two_sided_ && !(dot(p - corner_, n_) > 0)) return 0.0f;
      if (rectangle_ && !area_only_) {
        SphericalRectangle sr(p, rect_edges_);
        double S = sr.solid_angle();
        if (S >= SphericalRectangle::kMinSolidAngle) {
          double cw[4], u1, u2;
          if (corner_cosines(sr, n, cw) && sr.invert(wi, u1, u2))
            return float(bilinear_pdf(u1, u2, cw) / S);
          return float(1 / S);
        }
      }
      float cos_l = std::abs(dot(wi, n_));
      return cos_l > 0 ? t * t / (cos_l * area_) : 0.0f;
    }
    case LightType::Sphere: {
      float d2 = length_squared(center_ - p);
      if (d2 <= radius_ * radius_) return 0.0f;
      return 1.0f / (2 * kPi * sphere_cone_height(radius_, d2));
    }
    case LightType::Distant:
      if (cos_half_ >= 1.0f || dot(wi, to_light_) < cos_half_) return 0.0f;
      return 1.0f / (2 * kPi * (1 - cos_half_));
    case LightType::Environment: {
      if (!map_) return kInv4Pi;
      Vec2 uv = dir_to_uv(wi);
      float st = std::sin(uv.y * kPi);
      return st > 0 ? dist_.density(uv) / (2 * kPi * kPi * st) : 0.0f;
    }
  }
  return 0.0f;
}

float Light::power(float R) const {
  switch (type_) {
    case LightType::Quad:
      return kPi * area_ * L_.luminance() * (two_sided_ ? 2.0f : 1.0f);
    case LightType::Sphere:
      return 4 * kPi * kPi * radius_ * radius_ * L_.luminance();
    case LightType::Distant:
      return kPi * R * R * E_.luminance();
    case LightType::Environment:
      return 4 * kPi * kPi * R * R * average_luminance_;
  }
  return 0;
}

float IrradianceBound::operator()(Vec3 n) const {
  if (!directional || length_squared(n) == 0) return E;
  float c = dot(n, dir);
  if (cos_half < 1.0f) {
    // The cone's direction closest to n: cos(max(0, theta - theta_half)).
    float theta = std::acos(std::clamp(c, -1.0f, 1.0f)) - std::acos(cos_half);
    c = theta <= 0 ? 1.0f : std::cos(theta);
  }
  return E * std::max(c, 0.0f);
}

IrradianceBound Light::irradiance_bound() const {
  IrradianceBound b;
  if (type_ == LightType::Environment) {
    b.E = kPi * average_luminance_;
  } else if (type_ == LightType::Distant) {
    b.E = E_.luminance();
    b.dir = to_light_;
    b.cos_half = cos_half_;
    b.directional = true;
  }
  return b;
}

LightBounds Light::bounds() const {
  LightBounds b;
  if (type_ == LightType::Quad) {
    Vec3 c[4] = {corner_, corner_ + eu_, corner_ + ev_, corner_ + eu_ + ev_};
    b.lo = b.hi = c[0];
    for (const Vec3& q : c) {
      b.lo = vmin(b.lo, q);
      b.hi = vmax(b.hi, q);
    }
    b.phi = L_.luminance() * area_;
    b.axis = n_;
    b.cos_o = 1;
    b.two_sided = two_sided_;
  } else if (type_ == LightType::Sphere) {
    b.lo = center_ - Vec3(radius_);
    b.hi = center_ + Vec3(radius_);
    b.phi = L_.luminance() * kPi * radius_ * radius_;
    b.cos_o = -1;  // normals in every direction
  }
  b.cos_e = 0;  // each surface element emits into its hemisphere
  return b;
}

std::optional<float> Light::intersect(const Ray& r, Rgb& Le) const {
  if (type_ == LightType::Quad) {
    float denom = dot(r.d, n_);
    if (denom == 0 || (!two_sided_ && denom > 0)) return std::nullopt;
    float t = dot(corner_ - r.o, n_) / denom;
    if (!(t > r.tmin && t < r.tmax)) return std::nullopt;
    Vec3 q = r.o + r.d * t - corner_;
    // Coordinates along the (not necessarily orthogonal) edges.
    float uu = dot(eu_, eu_), uv = dot(eu_, ev_), vv = dot(ev_, ev_);
    float qu = dot(q, eu_), qv = dot(q, ev_);
    float det = uu * vv - uv * uv;
    float a = (qu * vv - qv * uv) / det, b = (qv * uu - qu * uv) / det;
    if (a < 0 || a > 1 || b < 0 || b > 1) return std::nullopt;
    Le = L_;
    return t;
  }
  if (type_ == LightType::Sphere) {
    Vec3 oc = r.o - center_;
    float b = dot(oc, r.d);
    float c = dot(oc, oc) - radius_ * radius_;
    float disc = b * b - c;
    if (disc < 0) return std::nullopt;
    float s = std::sqrt(disc);
    float t = -b - s;
    if (!(t > r.tmin)) t = -b + s;
    if (!(t > r.tmin && t < r.tmax)) return std::nullopt;
    if (c < 0) return std::nullopt;  // origin inside the sphere: it emits outward only
    Le = L_;
    return t;
  }
  return std::nullopt;
}

}  // namespace dermis

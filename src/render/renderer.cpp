#include "src/render/renderer.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "src/core/hash.h"
#include "src/core/sampler.h"
#include "src/render/film.h"
#include "src/render/integrator.h"
#include "src/render/sampler_dims.h"

namespace dermis {

std::vector<std::string> frame_channels(const std::vector<std::string>& aovs) {
  std::vector<std::string> ch{"R", "G", "B", "A"};
  for (const auto& a : aovs) {
    if (a == "albedo")
      ch.insert(ch.end(), {"albedo.R", "albedo.G", "albedo.B"});
    else if (a == "N")
      ch.insert(ch.end(), {"N.X", "N.Y", "N.Z"});
    else if (a == "Z")
      ch.push_back("Z");
    else if (a == "motion")
      ch.insert(ch.end(), {"motion.X", "motion.Y"});
    else if (a == "sss")
      ch.insert(ch.end(), {"sss.R", "sss.G", "sss.B"});
    else if (a == "samples")
      ch.push_back("samples");
  }
  return ch;
}

namespace {

struct AovSlots {
  int albedo = -1, N = -1, Z = -1, motion = -1, sss = -1, samples = -1;
};

/// One pixel's running sums over its samples (in sample order, so that the result does not
/// depend on how the samples were split into passes).
struct PixelSums {
  Rgb L, albedo, sss;
  Vec3 N;
  Vec2 motion;
  float alpha = 0, Z = std::numeric_limits<float>::infinity();
  double lum = 0, lum2 = 0;  ///< luminance sums, for the adaptive error estimate
  uint32_t n = 0;            ///< samples taken
  bool active = true;
};

/// Adds samples [p.n, until) of pixel (x, y).
void sample_pixel(const RenderScene& s, const FilterSampler& filter, const PixelKeys& keys, int x, int y,
                  uint32_t until, PixelSums& p, uint64_t& rays) {
  for (uint32_t i = p.n; i < until; ++i) {
    Sampler sampler(keys, i);
    Vec2 off = filter.sample(sampler.next_2d());  // CameraDim::filter
    // The lens pair is drawn only when used (its dimension stays reserved either way).
    sampler.set_dimension(uint32_t(CameraDim::lens));
    Vec2 u_lens = s.camera->has_lens() ? sampler.next_2d() : Vec2{0.5f, 0.5f};
    // The shutter time: from the first vertex's net (shutter_time_sample), whose other pairs
    // the first hit samples at the point the time moved it to.
    float u_time = s.camera->blurs() ? shutter_time_sample(sampler) : 0.5f;
    Ray ray = s.camera->generate_ray({float(x) + 0.5f + off.x, float(y) + 0.5f + off.y}, u_lens, u_time);
    PathResult r = trace_path(s, ray, sampler);
    // A non-finite sample is a bug upstream; drop it rather than poison the pixel.
    if (r.L.is_finite()) {
      p.L += r.L;
      p.sss += r.sss;
      double l = r.L.luminance();
      p.lum += l;
      p.lum2 += l * l;
    }
    p.alpha += r.alpha;
    p.albedo += r.albedo;
    p.N += r.N;
    p.motion = p.motion + r.motion;
    p.Z = std::min(p.Z, r.Z);
    rays += r.rays;
  }
  p.n = std::max(p.n, until);
}

void write_pixel(const PixelSums& p, const AovSlots& slots, float* out) {
  float inv = p.n > 0 ? 1.0f / float(p.n) : 0.0f;
  out[0] = p.L.r * inv;
  out[1] = p.L.g * inv;
  out[2] = p.L.b * inv;
  out[3] = p.alpha * inv;
  if (slots.albedo >= 0) {
    out[slots.albedo] = p.albedo.r * inv;
    out[slots.albedo + 1] = p.albedo.g * inv;
    out[slots.albedo + 2] = p.albedo.b * inv;
  }
  if (slots.N >= 0) {
    Vec3 n = length_squared(p.N) > 0 ? normalize(p.N) : Vec3{};
    out[slots.N] = n.x;
    out[slots.N + 1] = n.y;
    out[slots.N + 2] = n.z;
  }
  if (slots.Z >= 0) out[slots.Z] = p.Z;
  if (slots.sss >= 0) {
    out[slots.sss] = p.sss.r * inv;
    out[slots.sss + 1] = p.sss.g * inv;
    out[slots.sss + 2] = p.sss.b * inv;
  }
  if (slots.motion >= 0) {
    out[slots.motion] = p.motion.x * inv;
    out[slots.motion + 1] = p.motion.y * inv;
  }
  if (slots.samples >= 0) out[slots.samples] = float(p.n);
}

/// Relative standard error of the pixel's mean luminance (0 with fewer than 2 samples or no
/// spread). The denominator has a floor so that black pixels need no more samples than
/// pixels of luminance 1e-3.
float relative_error(const PixelSums& p) {
  if (p.n < 2) return std::numeric_limits<float>::infinity();
  double n = p.n, mean = p.lum / n;
  double var = std::max(0.0, (p.lum2 - n * mean * mean) / (n - 1));
  return float(std::sqrt(var / n) / std::max(std::abs(mean), 1e-3));
}

}  // namespace

Image render_frame(const RenderScene& s, const FrameOptions& opts, FrameStats* stats) {
  auto t0 = std::chrono::steady_clock::now();
  const RenderSettings& set = s.settings;
  const int W = set.width, H = set.height;
  Image img(W, H, frame_channels(set.aovs));
  AovSlots slots{img.channel_index("albedo.R"), img.channel_index("N.X"),   img.channel_index("Z"),
                 img.channel_index("motion.X"), img.channel_index("sss.R"), img.channel_index("samples")};
  FilterSampler filter(set.filter, set.filter_width);
  // Each frame gets its own sequence: the same seed on two frames must not repeat noise.
  uint64_t seed = hash_values(set.seed, uint64_t(int64_t(opts.frame)));
  const int ts = std::max(opts.tile_size, 1);
  const int tx = (W + ts - 1) / ts, ty = (H + ts - 1) / ts, ntiles = tx * ty;
  const uint32_t spp = uint32_t(std::max(set.spp, 1));
  // Passes: all samples at once, or (adaptive) min_spp then doubling, each followed by the
  // per-pixel stopping decision. Every decision depends only on pixels' own samples, and
  // passes are separated by a barrier, so the image is the same at any thread count.
  std::vector<uint32_t> checkpoints;
  if (set.noise_threshold > 0) {
    uint32_t first = set.min_spp > 0 ? uint32_t(set.min_spp) : std::max(16u, spp / 16);
    for (uint32_t n = std::min(first, spp); n < spp; n *= 2) checkpoints.push_back(n);
  }
  checkpoints.push_back(spp);
  std::vector<PixelSums> pixels(size_t(W) * H);
  std::vector<float> error(pixels.size());
  std::atomic<int> done{0};
  std::atomic<uint64_t> rays{0};
  const int total_work = ntiles * int(checkpoints.size());
  int threads = opts.threads > 0 ? opts.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  for (size_t pass = 0; pass < checkpoints.size(); ++pass) {
    uint32_t until = checkpoints[pass];
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, ntiles, 1), [&](const tbb::blocked_range<int>& r) {
        for (int t = r.begin(); t != r.end(); ++t) {
          int x0 = (t % tx) * ts, y0 = (t / tx) * ts;
          uint64_t local_rays = 0;
          for (int y = y0; y < std::min(y0 + ts, H); ++y)
            for (int x = x0; x < std::min(x0 + ts, W); ++x) {
              PixelSums& p = pixels[size_t(y) * W + x];
              if (!p.active) continue;
              // why: the scrambling keys depend on the pixel, not the sample: computed once here.
              const PixelKeys keys(seed, x, y);
              sample_pixel(s, filter, keys, x, y, until, p, local_rays);
            }
          rays += local_rays;
          int d = ++done;
          if (opts.on_tile) opts.on_tile(d, total_work);
        }
      });
    });
    if (pass + 1 == checkpoints.size()) break;
    // Stop the pixels whose whole 3 x 3 neighbourhood is below the threshold (an isolated
    // converged-looking pixel next to noisy ones keeps sampling, as in Cycles).
    for (size_t i = 0; i < pixels.size(); ++i) error[i] = pixels[i].active ? relative_error(pixels[i]) : 0.0f;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        PixelSums& p = pixels[size_t(y) * W + x];
        if (!p.active) continue;
        float e = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            int u = std::clamp(x + dx, 0, W - 1), v = std::clamp(y + dy, 0, H - 1);
            e = std::max(e, error[size_t(v) * W + u]);
          }
        if (e < set.noise_threshold) p.active = false;
      }
  }
  uint64_t samples = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const PixelSums& p = pixels[size_t(y) * W + x];
      write_pixel(p, slots, img.pixel(x, y));
      samples += p.n;
    }
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->rays = rays;
    stats->camera_rays = samples;
  }
  return img;
}

}  // namespace dermis

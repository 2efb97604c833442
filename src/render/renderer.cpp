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
  }
  return ch;
}

namespace {

struct AovSlots {
  int albedo = -1, N = -1, Z = -1, motion = -1, sss = -1;
};

void render_pixel(const RenderScene& s, const FilterSampler& filter, const AovSlots& slots, uint64_t seed, int x, int y,
                  float* out, uint64_t& rays) {
  const int spp = s.settings.spp;
  Rgb L, albedo, sss;
  Vec3 N;
  Vec2 motion;
  float alpha = 0, Z = std::numeric_limits<float>::infinity();
  // why: the scrambling keys depend on the pixel, not the sample: computed once here.
  const PixelKeys keys(seed, x, y);
  for (int i = 0; i < spp; ++i) {
    Sampler sampler(keys, uint32_t(i));
    Vec2 off = filter.sample(sampler.next_2d());  // CameraDim::filter
    // The lens and shutter pairs are drawn only when used (their dimensions stay reserved).
    sampler.set_dimension(uint32_t(CameraDim::lens));
    Vec2 u_lens = s.camera->has_lens() ? sampler.next_2d() : Vec2{0.5f, 0.5f};
    sampler.set_dimension(uint32_t(CameraDim::time));
    float u_time = s.camera->blurs() ? sampler.next_2d().x : 0.5f;
    Ray ray = s.camera->generate_ray({float(x) + 0.5f + off.x, float(y) + 0.5f + off.y}, u_lens, u_time);
    PathResult r = trace_path(s, ray, sampler);
    // A non-finite sample is a bug upstream; drop it rather than poison the pixel.
    if (r.L.is_finite()) {
      L += r.L;
      sss += r.sss;
    }
    alpha += r.alpha;
    albedo += r.albedo;
    N += r.N;
    motion = motion + r.motion;
    Z = std::min(Z, r.Z);
    rays += r.rays;
  }
  float inv = 1.0f / float(spp);
  out[0] = L.r * inv;
  out[1] = L.g * inv;
  out[2] = L.b * inv;
  out[3] = alpha * inv;
  if (slots.albedo >= 0) {
    out[slots.albedo] = albedo.r * inv;
    out[slots.albedo + 1] = albedo.g * inv;
    out[slots.albedo + 2] = albedo.b * inv;
  }
  if (slots.N >= 0) {
    Vec3 n = length_squared(N) > 0 ? normalize(N) : Vec3{};
    out[slots.N] = n.x;
    out[slots.N + 1] = n.y;
    out[slots.N + 2] = n.z;
  }
  if (slots.Z >= 0) out[slots.Z] = Z;
  if (slots.sss >= 0) {
    out[slots.sss] = sss.r * inv;
    out[slots.sss + 1] = sss.g * inv;
    out[slots.sss + 2] = sss.b * inv;
  }
  if (slots.motion >= 0) {
    out[slots.motion] = motion.x * inv;
    out[slots.motion + 1] = motion.y * inv;
  }
}

}  // namespace

Image render_frame(const RenderScene& s, const FrameOptions& opts, FrameStats* stats) {
  auto t0 = std::chrono::steady_clock::now();
  const RenderSettings& set = s.settings;
  Image img(set.width, set.height, frame_channels(set.aovs));
  AovSlots slots{img.channel_index("albedo.R"), img.channel_index("N.X"), img.channel_index("Z"),
                 img.channel_index("motion.X"), img.channel_index("sss.R")};
  FilterSampler filter(set.filter, set.filter_width);
  // Each frame gets its own sequence: the same seed on two frames must not repeat noise.
  uint64_t seed = hash_values(set.seed, uint64_t(int64_t(opts.frame)));
  const int ts = std::max(opts.tile_size, 1);
  const int tx = (set.width + ts - 1) / ts, ty = (set.height + ts - 1) / ts, ntiles = tx * ty;
  std::atomic<int> done{0};
  std::atomic<uint64_t> rays{0};
  int threads = opts.threads > 0 ? opts.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, ntiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) {
        int x0 = (t % tx) * ts, y0 = (t / tx) * ts;
        uint64_t local_rays = 0;
        for (int y = y0; y < std::min(y0 + ts, set.height); ++y)
          for (int x = x0; x < std::min(x0 + ts, set.width); ++x)
            render_pixel(s, filter, slots, seed, x, y, img.pixel(x, y), local_rays);
        rays += local_rays;
        int d = ++done;
        if (opts.on_tile) opts.on_tile(d, ntiles);
      }
    });
  });
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->rays = rays;
    stats->camera_rays = uint64_t(set.width) * set.height * set.spp;
  }
  return img;
}

}  // namespace dermis

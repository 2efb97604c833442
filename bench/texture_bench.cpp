// Cost of image textures, measured as ratios in one run:
//  1. conversion: a 2048 x 2048 8-bit PNG converted into the .tx cache (sRGB -> linear,
//     half, MIP-mapped) and the same file found in the cache by a second system;
//  2. the painted head of examples/06_painted_head rendered as shipped (UDIM albedo, bump and
//     coat roughness textures), with the albedo and bump textures only, with the albedo
//     texture only, and with constant inputs (the paint's mean albedo, the skin's roughness):
//     render time ratios (fastest of --repeats interleaved renders) and texture lookups per
//     second of render; the shot again with render.texture_cache_mb 16;
//  3. the tile cache bound: random point lookups over the 2048^2 texture (every MIP-0 tile
//     in turn) with a 16 MiB and a 1024 MiB cache: lookups per second, OIIO's peak cache
//     memory against the bound, and the bytes read from disk.
//
//   bench_texture [--res WxH] [--spp N] [--repeats N] [--threads N] [--cache DIR] [--head-only]
//
// --head-only: part 2 alone (the render ratios), for quick comparisons.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_util.h"
#include "src/core/version.h"
#include "src/io/color.h"
#include "src/io/image_input.h"
#include "src/io/texture_system.h"
#include "src/render/renderer.h"
#include "src/scene/shot.h"

using namespace dermis;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// A 2048^2 painting with detail at every scale (so that compression and MIP levels are
/// realistic), written as an 8-bit PNG.
void write_big_png(const std::string& path, int n) {
  std::vector<uint8_t> px(size_t(n) * n * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      uint8_t* p = &px[(size_t(y) * n + x) * 3];
      const float u = float(x) / n, v = float(y) / n;
      p[0] = uint8_t(127 + 100 * std::sin(40 * u + 3 * std::sin(9 * v)));
      p[1] = uint8_t(((x * 13) ^ (y * 7)) & 255);
      p[2] = uint8_t(255 * v);
    }
  auto out = OIIO::ImageOutput::create(path);
  out->open(path, OIIO::ImageSpec(n, n, 3, OIIO::TypeDesc::UINT8));
  out->write_image(OIIO::TypeDesc::UINT8, px.data());
  out->close();
}

TextureDesc image_desc(const std::string& path) {
  TextureDesc d;
  d.kind = TextureDesc::Kind::Image;
  d.path = path;
  d.location = "/bench";
  return d;
}

struct RenderFigures {
  double seconds = 0;
  double cpu_seconds = 0;  ///< CPU time of the render (all threads): steadier than wall time on a shared machine
  uint64_t lookups = 0;
  TextureStats stats;
};

RenderFigures render(const Shot& shot, const std::string& config, const std::string& cache, int threads) {
  TextureSystemOptions o = texture_system_options(shot, config);
  o.cache_dir = cache;
  TextureSystem ts(o);
  ts.open_all(shot.materials);
  auto scene = build_render_scene(
      shot, 1, [](const std::string& p) { return read_image(p); }, make_materials(shot.materials, ts.loader()));
  FrameOptions fo;
  fo.threads = threads;
  FrameStats st;
  const uint64_t before = ts.lookups();
  const double cpu0 = bench::process_cpu_seconds();
  render_frame(*scene, fo, &st);
  const double cpu = bench::process_cpu_seconds() - cpu0;
  return {st.seconds, cpu, ts.lookups() - before, ts.stats()};
}

/// Which of the head's painted inputs a variant keeps.
struct Painted {
  bool albedo = false, bump = false, coat_roughness = false;
};

/// The skin's coat roughness where it is not the lips' (the paint's value on 96 % of its
/// texels), for the variants that do not keep the roughness texture.
constexpr float kSkinCoatRoughness = 0.38f;

/// The shot with the painted inputs `keep` does not keep replaced by constants (albedo:
/// `mean`; coat roughness: kSkinCoatRoughness; no bump).
Shot with_painted(Shot s, Rgb mean, Painted keep) {
  for (MaterialDesc& m : s.materials) {
    if (!keep.albedo && m.albedo.texture && m.albedo.texture->kind == TextureDesc::Kind::Image) {
      m.albedo.texture.reset();
      m.albedo.value = mean;
    }
    if (!keep.bump) {
      m.bump.reset();
      m.bump_scale = 0;
    }
    if (!keep.coat_roughness && m.subsurface.coat_roughness.texture) {
      m.subsurface.coat_roughness.texture.reset();
      m.subsurface.coat_roughness.value = kSkinCoatRoughness;
    }
  }
  return s;
}

/// Mean linear albedo of the paint (its sRGB texels decoded), for the constant render.
Rgb mean_albedo(const std::string& config, const std::string& cache, const std::string& pattern) {
  TextureSystemOptions o;
  o.ocio_config = config;
  o.cache_dir = cache;
  TextureSystem ts(o);
  auto tex = ts.open(image_desc(pattern));
  Rgb sum;
  const int n = 64;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) sum += tex->rgb({{(x + 0.5f) / n, (y + 0.5f) / n}, {0.01f, 0}, {0, 0.01f}});
  return sum * (1.0f / (n * n));
}

/// Random point lookups (zero footprint: MIP level 0) over the whole texture.
void lookups_bench(const std::string& config, const std::string& cache, const std::string& png, int cache_mb,
                   int threads, int per_thread) {
  TextureSystemOptions o;
  o.ocio_config = config;
  o.cache_dir = cache;
  o.cache_mb = cache_mb;
  TextureSystem ts(o);
  auto tex = ts.open(image_desc(png));
  auto t0 = Clock::now();
  std::vector<std::thread> pool;
  std::vector<float> sink(size_t(threads), 0.0f);
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      std::mt19937 rng(uint32_t(1234 + t));
      std::uniform_real_distribution<float> u01(0.0f, 1.0f);
      float acc = 0;
      for (int i = 0; i < per_thread; ++i) acc += tex->rgb({{u01(rng), u01(rng)}, {0, 0}, {0, 0}}).g;
      sink[size_t(t)] = acc;
    });
  for (auto& p : pool) p.join();
  const double s = since(t0);
  TextureStats st = ts.stats();
  std::printf("  cache %5d MiB: %6.2f M point lookups/s (%d threads), peak cache memory %7.1f MiB (bound %d), "
              "%7.1f MiB read from disk\n",
              cache_mb, double(st.lookups) / s * 1e-6, threads, double(st.cache_memory_peak_bytes) / (1 << 20),
              st.cache_mb, double(st.bytes_read) / (1 << 20));
}

}  // namespace

int main(int argc, char** argv) {
  int w = 240, h = 240, spp = 16, repeats = 3, threads = int(std::thread::hardware_concurrency());
  std::string cache = (fs::temp_directory_path() / ("dermis-bench-textures-" + std::to_string(::getpid()))).string();
  bool keep_cache = false, head_only = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--res" && i + 1 < argc)
      std::sscanf(argv[++i], "%dx%d", &w, &h);
    else if (a == "--spp" && i + 1 < argc)
      spp = std::atoi(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--cache" && i + 1 < argc)
      cache = argv[++i], keep_cache = true;
    else if (a == "--head-only")
      head_only = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_texture [--res WxH] [--spp N] [--repeats N] [--threads N] [--cache DIR] "
                   "[--head-only]\n");
      return 2;
    }
  }
  const std::string config = bundled_ocio_config();
  fs::create_directories(cache);
  const std::string png = (fs::path(cache) / "big_paint.png").string();
  std::printf("Dermis %s texture benchmark, %d threads, cache folder %s\n", kVersion, threads, cache.c_str());

  // 1. Conversion.
  if (!head_only) {
    write_big_png(png, 2048);
    TextureSystemOptions o;
    o.ocio_config = config;
    o.cache_dir = cache;
    TextureSystem first(o);
    auto t0 = Clock::now();
    first.open(image_desc(png));
    const double convert = since(t0);
    TextureSystem second(o);
    t0 = Clock::now();
    second.open(image_desc(png));
    const double hit = since(t0);
    TextureStats a = first.stats(), b = second.stats();
    std::printf("conversion of a 2048^2 8-bit PNG (sRGB -> lin_rec709, half, MIP-mapped): %.3f s "
                "(%d converted); found in the cache by a second system: %.3f s (%d converted, %d cache hit, "
                "hashing %.3f s)\n",
                convert, a.converted, hit, b.converted, b.cache_hits, b.hash_seconds);
  }

  // 2. The painted head: textured vs constant.
  Shot shot = load_shot(std::string(kSourceDir) + "/examples/06_painted_head/shot.json");
  shot.render.width = w;
  shot.render.height = h;
  shot.render.spp = spp;
  const Rgb mean =
      mean_albedo(config, cache, std::string(kSourceDir) + "/examples/06_painted_head/tex/albedo.<UDIM>.png");
  const Shot constant = with_painted(shot, mean, {});
  const Shot albedo_only = with_painted(shot, mean, {true, false, false});
  const Shot albedo_bump = with_painted(shot, mean, {true, true, false});
  render(constant, config, cache, threads);  // warm-up: meshes, conversions, caches
  render(shot, config, cache, threads);
  // why: the machine may be shared: each variant is rendered `repeats` times, interleaved,
  // and its fastest render counts.
  RenderFigures c, a, b, t;
  for (int r = 0; r < repeats; ++r) {
    auto keep_min = [](RenderFigures& best, RenderFigures f) {
      const double cpu = best.cpu_seconds == 0 ? f.cpu_seconds : std::min(best.cpu_seconds, f.cpu_seconds);
      if (best.seconds == 0 || f.seconds < best.seconds) best = f;
      best.cpu_seconds = cpu;
    };
    keep_min(c, render(constant, config, cache, threads));
    keep_min(a, render(albedo_only, config, cache, threads));
    keep_min(b, render(albedo_bump, config, cache, threads));
    keep_min(t, render(shot, config, cache, threads));
  }
  const double samples = double(w) * h * spp;
  std::printf("painted head %dx%d at %d spp (fastest of %d renders each):\n", w, h, spp, repeats);
  std::printf("  constant inputs:          %7.3f s  1.000x  (CPU %7.3f s  1.000x)\n", c.seconds, c.cpu_seconds);
  auto line = [&](const char* name, const RenderFigures& f, bool peak) {
    std::printf("  %-24s %7.3f s  %.3fx  (CPU %7.3f s  %.3fx)  %6.2f M lookups/s (%.2f per sample)", name, f.seconds,
                f.seconds / c.seconds, f.cpu_seconds, f.cpu_seconds / c.cpu_seconds,
                double(f.lookups) / f.seconds * 1e-6, double(f.lookups) / samples);
    if (peak) std::printf(", peak cache %.1f MiB", double(f.stats.cache_memory_peak_bytes) / (1 << 20));
    std::printf("\n");
  };
  line("albedo texture:", a, false);
  line("albedo + bump textures:", b, false);
  line("+ coat roughness (shot):", t, true);
  if (!head_only) {
    Shot small = shot;
    small.render.texture_cache_mb = 16;  // the smallest bound a shot accepts
    RenderFigures f = render(small, config, cache, threads);
    std::printf("  the shot, render.texture_cache_mb 16: %7.3f s, peak cache memory %.1f MiB (bound %d MiB), "
                "%.1f MiB read from disk\n",
                f.seconds, double(f.stats.cache_memory_peak_bytes) / (1 << 20), f.stats.cache_mb,
                double(f.stats.bytes_read) / (1 << 20));
  }

  // 3. The cache bound.
  if (head_only) {
    if (!keep_cache) fs::remove_all(cache);
    return 0;
  }
  std::printf("random point lookups over the 2048^2 texture (%.0f MiB of half texels with its MIP levels):\n",
              2048.0 * 2048 * 3 * 2 * 4 / 3 / (1 << 20));
  // why: with 16 MiB for 24 MiB of MIP-0 tiles, random lookups miss almost always (each a
  // tile read from disk): fewer of them show the bound as well.
  lookups_bench(config, cache, png, 16, threads, 200'000);
  lookups_bench(config, cache, png, 1024, threads, 2'000'000);
  if (!keep_cache) fs::remove_all(cache);
  return 0;
}

// The probe estimator against the area-sampling reference (shading/bssrdf/reference.h) on
// shapes where curvature and thinness matter at the profile's scale (tests/render/sss_shapes.h):
//  - the probe/reference ratio of the image means per channel, with its standard error
//    (ratio estimator over pixels: SE of p_i - ratio r_i, divided by the mean of r);
//  - the efficiency of the probe estimator relative to the reference, 1 / (variance x time),
//    the variance per pixel from two renders with different seeds, E[(a - b)^2] / 2;
//  - the negative control: the probe estimator with Cycles' radial weights (the r_disk / r
//    factor dropped), as a z-score of its mean difference from the reference.
//
//   bench_sss_reference [--res N] [--spp N] [--ref-spp N] [--ref-samples N] [--threads N]
//                       [--motion still|rigid|deforming] [--shape NAME] [--area-only] [--ppm DIR]
// --area-only adds the reference with triangles chosen by area alone (its efficiency relative
// to the default reference in the efficiency column); --ppm DIR writes previews of the
// reference, mis/all and negative-control images (first seed) per shape.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "src/render/renderer.h"
#include "tests/render/sss_shapes.h"

using namespace dermis;
using namespace dermis::test;

namespace {

struct Args {
  int res = 32, spp = 64, ref_spp = 16, ref_samples = 64, threads = 0;
  bool area_only = false;  ///< also the reference by area alone
  std::string ppm;         ///< folder for PPM previews (empty: none)
  SssMotion motion = SssMotion::still;
  std::string shape;
};

struct Run {
  Image a, b;  ///< two seeds
  double seconds = 0;
};

Run run(SssShape shape, const SssVariant& v, const Args& args, int spp) {
  SssRender r;
  r.width = r.height = args.res;
  r.spp = spp;
  FrameOptions fo;
  fo.threads = args.threads;
  Run out;
  FrameStats st;
  r.seed = 1;
  out.a = render_frame(*sss_shape_scene(shape, args.motion, v, r), fo, &st);
  out.seconds += st.seconds;
  r.seed = 2;
  out.b = render_frame(*sss_shape_scene(shape, args.motion, v, r), fo, &st);
  out.seconds += st.seconds;
  out.seconds /= 2;
  return out;
}

/// An 8-bit preview (sRGB curve, clamped) of an image's R, G, B, for looking at the shapes.
void write_ppm(const std::string& path, const Image& img) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  std::fprintf(f, "P6\n%d %d\n255\n", img.width, img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float v = std::clamp(img.pixel(x, y)[c], 0.0f, 1.0f);
        v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
        std::fputc(int(v * 255 + 0.5f), f);
      }
  std::fclose(f);
}

/// Mean over covered pixels and channels of the per-pixel variance, E[(a - b)^2] / 2.
double pixel_variance(const Run& r) {
  double sum = 0;
  long n = 0;
  for (int y = 0; y < r.a.height; ++y)
    for (int x = 0; x < r.a.width; ++x) {
      if (r.a.pixel(x, y)[3] == 0 && r.b.pixel(x, y)[3] == 0) continue;
      for (int c = 0; c < 3; ++c) {
        double d = double(r.a.pixel(x, y)[c]) - double(r.b.pixel(x, y)[c]);
        sum += d * d / 2;
        ++n;
      }
    }
  return n ? sum / double(n) : 0;
}

struct Ratio {
  double ratio = 0, se = 0;
};

/// mean(p) / mean(r) over the pixels either image covers, both seeds pooled, with the SE of
/// a ratio estimator.
Ratio mean_ratio(const Run& p, const Run& r, int c) {
  double sp = 0, sr = 0;
  long n = 0;
  const Image* ps[2] = {&p.a, &p.b};
  const Image* rs[2] = {&r.a, &r.b};
  for (int k = 0; k < 2; ++k)
    for (int y = 0; y < ps[k]->height; ++y)
      for (int x = 0; x < ps[k]->width; ++x) {
        if (ps[k]->pixel(x, y)[3] == 0 && rs[k]->pixel(x, y)[3] == 0) continue;
        sp += ps[k]->pixel(x, y)[c];
        sr += rs[k]->pixel(x, y)[c];
        ++n;
      }
  if (n < 2 || !(sr > 0)) return {};
  Ratio out;
  out.ratio = sp / sr;
  MeanVar resid;
  for (int k = 0; k < 2; ++k)
    for (int y = 0; y < ps[k]->height; ++y)
      for (int x = 0; x < ps[k]->width; ++x) {
        if (ps[k]->pixel(x, y)[3] == 0 && rs[k]->pixel(x, y)[3] == 0) continue;
        resid.add(double(ps[k]->pixel(x, y)[c]) - out.ratio * double(rs[k]->pixel(x, y)[c]));
      }
  out.se = resid.std_error() / (sr / double(n));
  return out;
}

/// z of the mean pixel difference p - r (both seeds pooled).
double z_score(const Run& p, const Run& r, int c) {
  MeanVar d;
  const Image* ps[2] = {&p.a, &p.b};
  const Image* rs[2] = {&r.a, &r.b};
  for (int k = 0; k < 2; ++k) {
    for (int y = 0; y < ps[k]->height; ++y)
      for (int x = 0; x < ps[k]->width; ++x) {
        if (ps[k]->pixel(x, y)[3] == 0 && rs[k]->pixel(x, y)[3] == 0) continue;
        d.add(double(ps[k]->pixel(x, y)[c]) - double(rs[k]->pixel(x, y)[c]));
      }
  }
  return d.std_error() > 0 ? d.mean / d.std_error() : 0;
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (k == "--area-only") {
      a.area_only = true;
      continue;
    }
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = next();
    if (!v) return false;
    if (k == "--res")
      a.res = std::atoi(v);
    else if (k == "--spp")
      a.spp = std::atoi(v);
    else if (k == "--ref-spp")
      a.ref_spp = std::atoi(v);
    else if (k == "--ref-samples")
      a.ref_samples = std::atoi(v);
    else if (k == "--threads")
      a.threads = std::atoi(v);
    else if (k == "--shape")
      a.shape = v;
    else if (k == "--ppm")
      a.ppm = v;
    else if (k == "--motion") {
      std::string m = v;
      if (m == "still")
        a.motion = SssMotion::still;
      else if (m == "rigid")
        a.motion = SssMotion::rigid;
      else if (m == "deforming")
        a.motion = SssMotion::deforming;
      else
        return false;
    } else {
      return false;
    }
  }
  return a.res > 0 && a.spp > 0 && a.ref_spp > 0 && a.ref_samples > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) {
    std::fprintf(stderr,
                 "usage: bench_sss_reference [--res N] [--spp N] [--ref-spp N] [--ref-samples N] [--threads N]\n"
                 "                           [--motion still|rigid|deforming] [--shape NAME] [--area-only]\n"
                 "                           [--ppm DIR]\n");
    return 2;
  }
  std::printf("%dx%d pixels, probe %d spp, reference %d spp x %d samples (probe_hits all), motion %s\n", args.res,
              args.res, args.spp, args.ref_spp, args.ref_samples, motion_name(args.motion));
  std::printf("%-13s %-12s %-20s %-20s %-20s %10s %9s\n", "shape", "option", "ratio R +- se", "ratio G +- se",
              "ratio B +- se", "efficiency", "seconds");
  for (int si = 0; si < int(SssShape::count); ++si) {
    SssShape shape = SssShape(si);
    if (!args.shape.empty() && args.shape != shape_name(shape)) continue;
    SssVariant ref;
    ref.estimator = SubsurfaceEstimator::reference;
    ref.hits = ProbeHits::all;
    ref.reference_samples = args.ref_samples;
    Run r = run(shape, ref, args, args.ref_spp);
    double ref_cost = pixel_variance(r) * r.seconds;
    if (!args.ppm.empty()) write_ppm(args.ppm + "/" + shape_name(shape) + "_reference.ppm", r.a);
    std::printf("%-13s %-12s %-20s %-20s %-20s %10s %9.3f\n", shape_name(shape), "reference", "", "", "", "1",
                r.seconds);
    if (args.area_only) {
      // The same reference with triangles chosen by area alone (g = 1).
      SssVariant area = ref;
      area.reference_area_only = true;
      Run a = run(shape, area, args, args.ref_spp);
      char cols[3][32];
      for (int c = 0; c < 3; ++c) {
        Ratio q = mean_ratio(a, r, c);
        std::snprintf(cols[c], sizeof cols[c], "%.4f +- %.4f", q.ratio, q.se);
      }
      std::printf("%-13s %-12s %-20s %-20s %-20s %10.4f %9.3f\n", shape_name(shape), "ref(area)", cols[0], cols[1],
                  cols[2], ref_cost / (pixel_variance(a) * a.seconds), a.seconds);
    }
    for (const ProbeOptionCase& o : kProbeOptionCases) {
      SssVariant v;
      v.axes = o.axes;
      v.hits = o.hits;
      v.channels = o.channels;
      v.adaptive_normal_probability = o.adaptive_normal_probability;
      v.channel_weights = o.channel_weights;
      Run p = run(shape, v, args, args.spp);
      char cols[3][32];
      for (int c = 0; c < 3; ++c) {
        Ratio q = mean_ratio(p, r, c);
        std::snprintf(cols[c], sizeof cols[c], "%.4f +- %.4f", q.ratio, q.se);
      }
      double eff = ref_cost / (pixel_variance(p) * p.seconds);
      if (!args.ppm.empty() && o.axes == ProbeAxes::mis && o.hits == ProbeHits::all &&
          o.channels == ProbeChannels::mis)
        write_ppm(args.ppm + "/" + shape_name(shape) + "_probe.ppm", p.a);
      std::printf("%-13s %-12s %-20s %-20s %-20s %10.1f %9.3f\n", shape_name(shape), o.name, cols[0], cols[1], cols[2],
                  eff, p.seconds);
    }
    SssVariant neg;
    neg.radial_disk_weight = true;
    Run n = run(shape, neg, args, args.spp);
    if (!args.ppm.empty()) write_ppm(args.ppm + "/" + shape_name(shape) + "_radial.ppm", n.a);
    char cols[3][32];
    for (int c = 0; c < 3; ++c) {
      Ratio q = mean_ratio(n, r, c);
      std::snprintf(cols[c], sizeof cols[c], "%.4f +- %.4f", q.ratio, q.se);
    }
    std::printf("%-13s %-12s %-20s %-20s %-20s   z = %+.1f %+.1f %+.1f\n", shape_name(shape), "radial(neg)", cols[0],
                cols[1], cols[2], z_score(n, r, 0), z_score(n, r, 1), z_score(n, r, 2));
    std::fflush(stdout);
  }
  return 0;
}

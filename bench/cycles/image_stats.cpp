// Image statistics for the Cycles comparison (bench/cycles/run.py): per-channel mean squared
// error of images against a reference and per-channel means, over pixel regions chosen from a
// mask image's channel (e.g. the first-hit albedo AOV of a high-spp Dermis render: a pixel whose
// every sample hit the head has exactly the head's albedo), plus the renderers' own timing
// attributes from the EXR headers. Prints one JSON document on stdout.
//
//   bench_image_stats --ref REF.exr [--ref2 REF_HALF2.exr] [--mask MASK.exr --mask-channel albedo.R
//                     --region NAME=VALUE ... --erode N] IMAGE.exr ...
//
// With --ref2 the reference is the mean of two independent halves and its own noise per region,
// E|A - B|^2 / 4, is printed too (ref.noise), so that it can be subtracted from the MSEs.
//
// Exit status: 0, or 2 with a message naming the file and the problem (unreadable file, size
// or channel mismatch, unknown option).
#include <OpenImageIO/imageio.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Loaded {
  int width = 0, height = 0, nchannels = 0;
  std::vector<std::string> names;
  std::vector<float> pixels;
  std::map<std::string, std::string> attrs;  ///< cycles.* and dermis:* header attributes
  int channel(const std::string& n) const {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return int(i);
    return -1;
  }
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * nchannels + c]; }
};

[[noreturn]] void fail(const std::string& msg) { throw std::runtime_error(msg); }

Loaded load(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) fail(path + ": cannot open: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Loaded img;
  img.width = spec.width;
  img.height = spec.height;
  img.nchannels = spec.nchannels;
  img.names = spec.channelnames;
  img.pixels.resize(size_t(img.width) * img.height * img.nchannels);
  if (!in->read_image(0, 0, 0, img.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    fail(path + ": cannot read pixels: " + in->geterror());
  for (const auto& p : spec.extra_attribs) {
    std::string name = p.name().string();
    if (name.rfind("cycles.", 0) != 0 && name.rfind("dermis:", 0) != 0) continue;
    img.attrs[name] = p.type() == OIIO::TypeString ? p.get_string() : spec.metadata_val(p, false);
  }
  return img;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

std::string json_array(const double* v, int n) {
  std::string s = "[";
  char buf[64];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.9g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + "]";
}

struct Region {
  std::string name;
  std::vector<char> in;  ///< per pixel
  size_t count = 0;
};

/// Pixels whose mask value is within `tol` of `value`, shrunk by `erode` pixels (a pixel stays
/// only if its whole (2 erode + 1)^2 neighbourhood matches).
Region make_region(const std::string& name, const Loaded& mask, int ch, float value, int erode) {
  const float tol = 1e-4f;
  Region r;
  r.name = name;
  std::vector<char> match(size_t(mask.width) * mask.height);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      match[size_t(y) * mask.width + x] = std::fabs(mask.at(x, y, ch) - value) <= tol;
  r.in.assign(match.size(), 0);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      bool ok = true;
      for (int dy = -erode; dy <= erode && ok; ++dy)
        for (int dx = -erode; dx <= erode && ok; ++dx) {
          int xx = x + dx, yy = y + dy;
          ok = xx >= 0 && yy >= 0 && xx < mask.width && yy < mask.height && match[size_t(yy) * mask.width + xx];
        }
      if (ok) {
        r.in[size_t(y) * mask.width + x] = 1;
        ++r.count;
      }
    }
  return r;
}

int run(int argc, char** argv) {
  std::string ref_path, ref2_path, mask_path, mask_channel = "albedo.R";
  std::vector<std::pair<std::string, float>> region_specs;
  std::vector<std::string> images;
  int erode = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](const char* opt) -> std::string {
      if (i + 1 >= argc) fail(std::string("option ") + opt + ": missing value");
      return argv[++i];
    };
    if (a == "--ref") {
      ref_path = value("--ref");
    } else if (a == "--ref2") {
      ref2_path = value("--ref2");
    } else if (a == "--mask") {
      mask_path = value("--mask");
    } else if (a == "--mask-channel") {
      mask_channel = value("--mask-channel");
    } else if (a == "--erode") {
      erode = std::atoi(value("--erode").c_str());
    } else if (a == "--region") {
      std::string s = value("--region");
      auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0) fail("option --region: expected NAME=VALUE, got \"" + s + "\"");
      region_specs.emplace_back(s.substr(0, eq), std::strtof(s.c_str() + eq + 1, nullptr));
    } else if (a.rfind("--", 0) == 0) {
      fail("unknown option " + a);
    } else {
      images.push_back(a);
    }
  }
  if (ref_path.empty()) fail("option --ref is required");
  Loaded ref = load(ref_path);
  int rc[3] = {ref.channel("R"), ref.channel("G"), ref.channel("B")};
  if (rc[0] < 0 || rc[1] < 0 || rc[2] < 0) fail(ref_path + ": no R, G, B channels");
  std::vector<Region> regions;
  {
    Region frame;
    frame.name = "frame";
    frame.in.assign(size_t(ref.width) * ref.height, 1);
    frame.count = frame.in.size();
    regions.push_back(frame);
  }
  if (!mask_path.empty()) {
    Loaded mask = load(mask_path);
    if (mask.width != ref.width || mask.height != ref.height)
      fail(mask_path + ": size " + std::to_string(mask.width) + "x" + std::to_string(mask.height) +
           " differs from the reference's");
    int ch = mask.channel(mask_channel);
    if (ch < 0) fail(mask_path + ": no channel \"" + mask_channel + "\"");
    for (const auto& [name, v] : region_specs) regions.push_back(make_region(name, mask, ch, v, erode));
  }
  // Two independent halves of the reference: the reference is their mean, and its own noise
  // (the variance of that mean) is E|A - B|^2 / 4 per pixel, measured rather than modelled.
  std::vector<std::array<double, 3>> ref_noise(regions.size(), {0, 0, 0});
  if (!ref2_path.empty()) {
    Loaded b = load(ref2_path);
    int bc[3] = {b.channel("R"), b.channel("G"), b.channel("B")};
    if (b.width != ref.width || b.height != ref.height || bc[0] < 0 || bc[1] < 0 || bc[2] < 0)
      fail(ref2_path + ": not the size or channels of " + ref_path);
    for (int y = 0; y < ref.height; ++y)
      for (int x = 0; x < ref.width; ++x)
        for (int k = 0; k < 3; ++k) {
          float& a = ref.pixels[(size_t(y) * ref.width + x) * ref.nchannels + rc[k]];
          double d = double(a) - double(b.at(x, y, bc[k]));
          for (size_t i = 0; i < regions.size(); ++i)
            if (regions[i].in[size_t(y) * ref.width + x]) ref_noise[i][k] += d * d / 4 / double(regions[i].count);
          a = float(0.5 * (double(a) + double(b.at(x, y, bc[k]))));
        }
  }
  auto means = [&](const Loaded& img, const int* c, const Region& r, double out[3]) {
    double s[3] = {0, 0, 0};
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (r.in[size_t(y) * img.width + x])
          for (int k = 0; k < 3; ++k) s[k] += img.at(x, y, c[k]);
    for (int k = 0; k < 3; ++k) out[k] = r.count ? s[k] / double(r.count) : 0;
  };
  std::string out = "{\n  \"regions\": {";
  for (size_t i = 0; i < regions.size(); ++i)
    out += (i ? ", " : "") + json_string(regions[i].name) + ": " + std::to_string(regions[i].count);
  out += "},\n  \"ref\": {\"path\": " + json_string(ref_path) + ", \"mean\": {";
  for (size_t i = 0; i < regions.size(); ++i) {
    double m[3];
    means(ref, rc, regions[i], m);
    out += (i ? ", " : "") + json_string(regions[i].name) + ": " + json_array(m, 3);
  }
  out += "}, \"noise\": {";
  for (size_t i = 0; i < regions.size(); ++i)
    out += (i ? ", " : "") + json_string(regions[i].name) + ": " + json_array(ref_noise[i].data(), 3);
  out += "}},\n  \"images\": [";
  for (size_t n = 0; n < images.size(); ++n) {
    Loaded img = load(images[n]);
    if (img.width != ref.width || img.height != ref.height)
      fail(images[n] + ": size " + std::to_string(img.width) + "x" + std::to_string(img.height) +
           " differs from the reference's " + std::to_string(ref.width) + "x" + std::to_string(ref.height));
    int ic[3] = {img.channel("R"), img.channel("G"), img.channel("B")};
    if (ic[0] < 0 || ic[1] < 0 || ic[2] < 0) fail(images[n] + ": no R, G, B channels");
    out += std::string(n ? "," : "") + "\n    {\"path\": " + json_string(images[n]) + ", \"mse\": {";
    for (size_t i = 0; i < regions.size(); ++i) {
      double s[3] = {0, 0, 0};
      const Region& r = regions[i];
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
          if (r.in[size_t(y) * img.width + x])
            for (int k = 0; k < 3; ++k) {
              double d = double(img.at(x, y, ic[k])) - double(ref.at(x, y, rc[k]));
              s[k] += d * d;
            }
      for (double& v : s) v = r.count ? v / double(r.count) : 0;
      out += (i ? ", " : "") + json_string(r.name) + ": " + json_array(s, 3);
    }
    out += "}, \"mean\": {";
    for (size_t i = 0; i < regions.size(); ++i) {
      double m[3];
      means(img, ic, regions[i], m);
      out += (i ? ", " : "") + json_string(regions[i].name) + ": " + json_array(m, 3);
    }
    out += "}, \"attrs\": {";
    bool first = true;
    for (const auto& [k, v] : img.attrs) {
      out += (first ? "" : ", ") + json_string(k) + ": " + json_string(v);
      first = false;
    }
    out += "}}";
  }
  out += "\n  ]\n}\n";
  std::fputs(out.c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_image_stats: %s\n", e.what());
    return 2;
  }
}

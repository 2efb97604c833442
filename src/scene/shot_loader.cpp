/// Shot file v1 loader (docs/scene-format.md, docs/shot.schema.json). One pass over the
/// parsed JSON checks every key against the format, as Mitsuba's parser treats unused
/// parameters: an unknown key is an error, never silently ignored. Every problem goes to
/// one ErrorList so that a single run reports all of them.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "src/scene/json_reader.h"
#include "src/scene/limits.h"
#include "src/scene/shot.h"

namespace dermis {

namespace {

using scene_detail::Json;
using scene_detail::Range;
using scene_detail::Reader;

const std::vector<std::string> kTopKeys = {"$schema", "version",   "render",  "camera",
                                           "lights",  "materials", "objects", "color"};
const std::vector<std::string> kRenderKeys = {
    "resolution", "spp", "max_depth",     "rr_depth",        "seed",    "filter",           "output",       "aovs",
    "frames",     "fps", "max_triangles", "noise_threshold", "min_spp", "texture_cache_mb", "light_sampler"};
const std::vector<std::string> kLightSamplers = {"uniform", "power", "bvh"};  // LightSampling order
const std::vector<std::string> kFilterTypes = {"blackman-harris", "gaussian", "box"};
const std::vector<std::string> kAovs = {"albedo", "N", "Z", "motion", "sss", "samples"};
const std::vector<std::string> kCameraKeys = {"type",           "fov",     "look_at",       "matrix",   "aperture",
                                              "focus_distance", "shutter", "shutter_curve", "animation"};
const std::vector<std::string> kLightTypes = {"quad", "sphere", "distant", "environment"};
const std::vector<std::string> kLightCommonKeys = {"type", "name", "color", "intensity", "exposure"};
const std::vector<std::vector<std::string>> kLightTypeKeys = {
    {"corner", "edge_u", "edge_v", "two_sided"}, {"center", "radius"}, {"direction", "angle"}, {"map", "rotation"}};
const std::vector<std::string> kMaterialTypes = {"diffuse", "coated_diffuse", "subsurface"};
const std::vector<std::string> kSubsurfaceKeys = {
    "type",       "albedo",     "radius",        "scale",     "profile",           "ior",
    "coat",       "boundary",   "probe_axes",    "probe_hits", "lobe_sampling",    "mis",
    "diffuse_depth", "sss_set", "albedo_blur",   "bump",      "bump_scale",        "probe_normal_probability",
    "estimator",  "reference_samples", "probe_channels", "probe_channel_weights"};
const std::vector<std::string> kTextureKeys = {"texture", "colorspace", "wrap"};
const std::vector<std::string> kWrapModes = {"periodic", "clamp", "black", "mirror"};
const std::vector<std::string> kObjectKeys = {"name",      "mesh",           "material", "transform",
                                              "animation", "motion_samples", "subdiv"};
const std::vector<std::string> kSubdivKeys = {"scheme",   "level",        "max_edge_pixels", "max_level",
                                              "boundary", "face_varying", "crease_method",   "smooth_triangles"};
const std::vector<std::string> kTransformKeys = {"translate", "rotate", "euler", "quaternion", "scale", "matrix"};
const std::vector<std::string> kColorKeys = {"config", "working_space", "display", "view"};

/// Whether `v`, computed from single-precision values, is within [lo, hi] up to their
/// rounding (float(1e-12) is 9.99999998e-13: a value written as the limit is inside it).
bool within(double v, double lo, double hi) { return v >= lo * (1 - 1e-6) && v <= hi * (1 + 1e-6); }

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

bool ends_with_nocase(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

/// Rotation angles in degrees, limits::kMaxDegrees.
Range degrees_range() {
  return Range::closed(-limits::kMaxDegrees, limits::kMaxDegrees)
      .because("larger angles are not resolved to 0.01 degree in single precision");
}

/// Frame numbers (render frames and key frames), limits::kMaxFrame.
Range frame_range() {
  return Range::closed(-limits::kMaxFrame, limits::kMaxFrame)
      .because("frame times are single-precision: 1/128-frame shutter resolution");
}

class ShotParser {
 public:
  ShotParser(Reader& r, Shot& shot, const std::vector<int>& frames) : r_(r), shot_(shot), frames_(frames) {}
  void parse(const Json& root);

 private:
  /// Calls f(value, pointer) when `key` is present in `obj`.
  template <class F>
  void opt(const Json& obj, const std::string& ptr, const std::string& key, F&& f) {
    std::string child;
    if (const Json* v = r_.member(obj, ptr, key, child)) f(*v, child);
  }

  void parse_render(const Json& j, const std::string& p);
  void parse_filter(const Json& j, const std::string& p);
  void parse_aovs(const Json& j, const std::string& p);
  void parse_frames(const Json& j, const std::string& p);
  void parse_camera(const Json& j, const std::string& p);
  void parse_look_at(const Json& j, const std::string& p, bool has_focus);
  void parse_camera_matrix(const Json& j, const std::string& p);
  void parse_lights(const Json& j, const std::string& p);
  void parse_light(const Json& j, const std::string& p, LightDesc& l);
  void parse_light_shape(const Json& j, const std::string& p, LightDesc& l);
  void parse_quad_edges(const Json& j, const std::string& p, LightDesc& l);
  void parse_materials(const Json& j, const std::string& p);
  void parse_material(const Json& j, const std::string& p, MaterialDesc& m);
  void parse_subsurface(const Json& j, const std::string& p, MaterialDesc& m);
  void parse_checker(const Json& j, const std::string& p, TextureDesc& t);
  /// {"texture": path, "colorspace": name, "wrap": mode} or {"checker": {...}} (`checker_ok`).
  bool parse_texture(const Json& j, const std::string& p, TextureDesc& t, bool checker_ok);
  /// A colour or a texture object.
  void read_color_param(const Json& v, const std::string& k, Param<Rgb>& out, bool checker_ok);
  /// A number in `r` or a texture object.
  void read_float_param(const Json& v, const std::string& k, Param<float>& out, Range r);
  /// "bump" (a texture object) and "bump_scale" of any material.
  void parse_bump(const Json& j, const std::string& p, MaterialDesc& m);
  /// An image path (after resolving) must exist, or name an existing UDIM tile.
  void check_texture_path(const std::string& path, const std::string& p);
  void parse_profile_lobes(const Json& j, const std::string& p, SubsurfaceDesc& ss);
  void check_scatter_distances(const Json& j, const std::string& p, const MaterialDesc& m);
  void parse_objects(const Json& j, const std::string& p);
  void parse_object(const Json& j, const std::string& p, ObjectDesc& o);
  void parse_subdiv(const Json& j, const std::string& p, SubdivSettings& s);
  /// One of the `count` spellings of E that geometry/subdiv's to_string gives.
  template <class E>
  bool read_subdiv_enum(const Json& v, const std::string& p, int count, const std::string& what, E& out) {
    std::vector<std::string> names;
    for (int i = 0; i < count; ++i) names.push_back(to_string(E(i)));
    int k = 0;
    if (!r_.read_enum(v, p, names, k, what)) return false;
    out = E(k);
    return true;
  }
  bool parse_transform(const Json& j, const std::string& p, Transform& out);
  bool parse_rotations(const Json& j, const std::string& p, Transform& out);
  /// "animation": {"interpolation": ..., "keys": [{"frame": f, <transform keys>}, ...]};
  /// camera keys may use "look_at" instead.
  void parse_animation(const Json& j, const std::string& p, std::vector<TransformKey>& keys, Interpolation& interp,
                       bool camera);
  bool parse_key(const Json& j, const std::string& p, TransformKey& key, bool camera);
  void check_sequence(const std::string& pattern, const std::string& p);
  void parse_color(const Json& j, const std::string& p);

  Reader& r_;
  Shot& shot_;
  const std::vector<int>& frames_;  // command-line frames (ascending), replacing the shot's range
  std::map<std::string, int> material_index_;
  std::vector<std::string> material_names_;  // file order, for messages
  bool output_set_ = false;
};

void ShotParser::parse(const Json& root) {
  if (!root.is_object()) {
    r_.error("", "a shot file must be a JSON object, got " + scene_detail::describe_value(root));
    return;
  }
  r_.check_keys(root, "", kTopKeys);
  std::string p;
  if (const Json* v = r_.required(root, "", "version", p)) {
    int version = 0;
    if (r_.read_int(*v, p, version) && version != 1) {
      // why: the rest of a newer file would only produce noise errors.
      r_.error(p, "unsupported version " + std::to_string(version) + " (this Dermis reads version 1)");
      return;
    }
  }
  opt(root, "", "$schema", [&](const Json& v, const std::string& q) {
    std::string s;
    r_.read_string(v, q, s, true);
  });
  opt(root, "", "render", [&](const Json& v, const std::string& q) { parse_render(v, q); });
  // why: before the checks that depend on the range (mesh sequences' files).
  if (!frames_.empty()) shot_.render.frame_start = frames_.front(), shot_.render.frame_end = frames_.back();
  opt(root, "", "camera", [&](const Json& v, const std::string& q) { parse_camera(v, q); });
  opt(root, "", "lights", [&](const Json& v, const std::string& q) { parse_lights(v, q); });
  opt(root, "", "materials", [&](const Json& v, const std::string& q) { parse_materials(v, q); });
  opt(root, "", "objects", [&](const Json& v, const std::string& q) { parse_objects(v, q); });
  opt(root, "", "color", [&](const Json& v, const std::string& q) { parse_color(v, q); });
  // why: the default output, like any other path, is relative to the shot file.
  if (!output_set_) shot_.render.output = r_.resolve(shot_.render.output);
}

// ---- render -------------------------------------------------------------------------

void ShotParser::parse_render(const Json& j, const std::string& p) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, kRenderKeys);
  RenderSettings& rs = shot_.render;
  opt(j, p, "resolution", [&](const Json& v, const std::string& q) {
    if (!v.is_array() || v.size() != 2) {
      r_.error(q, "expected [width, height], got " + scene_detail::describe_value(v));
      return;
    }
    // why: 65536 catches typos long before the film allocation would fail.
    int w = rs.width, h = rs.height;
    bool ok = r_.read_int(v[0], q + "/0", w, Range::closed(1, 65536));
    ok = r_.read_int(v[1], q + "/1", h, Range::closed(1, 65536)) && ok;
    if (ok) rs.width = w, rs.height = h;
  });
  opt(j, p, "spp", [&](const Json& v, const std::string& q) { r_.read_int(v, q, rs.spp, Range::at_least(1)); });
  opt(j, p, "max_depth", [&](const Json& v, const std::string& q) {
    r_.read_int(v, q, rs.max_depth, Range::closed(1, limits::kMaxDepth));
  });
  opt(j, p, "rr_depth", [&](const Json& v, const std::string& q) {
    r_.read_int(v, q, rs.rr_depth, Range::closed(0, limits::kMaxDepth));
  });
  opt(j, p, "seed", [&](const Json& v, const std::string& q) { r_.read_uint64(v, q, rs.seed); });
  opt(j, p, "filter", [&](const Json& v, const std::string& q) { parse_filter(v, q); });
  opt(j, p, "output", [&](const Json& v, const std::string& q) {
    std::string s;
    if (!r_.read_string(v, q, s)) return;
    if (!ends_with_nocase(s, ".exr")) {
      r_.error(q, "output must be an OpenEXR path ending in \".exr\", got \"" + s + "\"");
      return;
    }
    rs.output = r_.resolve(s);
    output_set_ = true;
  });
  opt(j, p, "aovs", [&](const Json& v, const std::string& q) { parse_aovs(v, q); });
  opt(j, p, "frames", [&](const Json& v, const std::string& q) { parse_frames(v, q); });
  opt(j, p, "fps", [&](const Json& v, const std::string& q) { r_.read_float(v, q, rs.fps, Range::above(0)); });
  opt(j, p, "max_triangles", [&](const Json& v, const std::string& q) {
    int64_t n = 0;
    if (r_.read_int64(v, q, n, Range::at_least(1))) rs.max_triangles = uint64_t(n);
  });
  opt(j, p, "noise_threshold",
      [&](const Json& v, const std::string& q) { r_.read_float(v, q, rs.noise_threshold, Range::closed(0, 1)); });
  opt(j, p, "min_spp", [&](const Json& v, const std::string& q) { r_.read_int(v, q, rs.min_spp, Range::at_least(1)); });
  opt(j, p, "texture_cache_mb", [&](const Json& v, const std::string& q) {
    // why: below a few tiles per texture the cache thrashes; 1 TiB is beyond any machine.
    r_.read_int(v, q, rs.texture_cache_mb, Range::closed(16, 1 << 20));
  });
  opt(j, p, "light_sampler", [&](const Json& v, const std::string& q) {
    int t;
    if (r_.read_enum(v, q, kLightSamplers, t, "light sampler")) rs.light_sampler = LightSampling(t);
  });
}

void ShotParser::parse_filter(const Json& j, const std::string& p) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, {"type", "width"});
  RenderSettings& rs = shot_.render;
  opt(j, p, "type", [&](const Json& v, const std::string& q) {
    int t;
    if (r_.read_enum(v, q, kFilterTypes, t, "filter type")) rs.filter = PixelFilter(t);
  });
  // why: a box wider than a pixel blurs; the smooth filters need ~3 px of support.
  rs.filter_width = rs.filter == PixelFilter::Box ? 1.0f : 3.0f;
  opt(j, p, "width", [&](const Json& v, const std::string& q) {
    r_.read_float(v, q, rs.filter_width, Range{0, 16, true, false});
  });
}

void ShotParser::parse_aovs(const Json& j, const std::string& p) {
  if (!r_.expect_array(j, p)) return;
  std::vector<std::string> aovs;
  for (size_t i = 0; i < j.size(); ++i) {
    std::string q = p + "/" + std::to_string(i);
    int a;
    if (!r_.read_enum(j[i], q, kAovs, a, "AOV")) continue;
    if (std::find(aovs.begin(), aovs.end(), kAovs[a]) != aovs.end())
      r_.error(q, "AOV \"" + kAovs[a] + "\" is listed twice");
    else
      aovs.push_back(kAovs[a]);
  }
  shot_.render.aovs = aovs;
}

void ShotParser::parse_frames(const Json& j, const std::string& p) {
  RenderSettings& rs = shot_.render;
  if (j.is_number()) {
    int f;
    if (r_.read_int(j, p, f, frame_range())) rs.frame_start = rs.frame_end = f;
    return;
  }
  if (!j.is_array() || j.size() != 2) {
    r_.error(p, "expected a frame number or [start, end], got " + scene_detail::describe_value(j));
    return;
  }
  int a = 0, b = 0;
  bool ok = r_.read_int(j[0], p + "/0", a, frame_range());
  ok = r_.read_int(j[1], p + "/1", b, frame_range()) && ok;
  if (!ok) return;
  if (b < a) {
    r_.error(p, "end frame " + std::to_string(b) + " is before start frame " + std::to_string(a));
    return;
  }
  rs.frame_start = a, rs.frame_end = b;
}

// ---- camera -------------------------------------------------------------------------

void ShotParser::parse_camera(const Json& j, const std::string& p) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, kCameraKeys);
  CameraDesc& c = shot_.camera;
  opt(j, p, "type", [&](const Json& v, const std::string& q) {
    int t;
    r_.read_enum(v, q, {"perspective"}, t, "camera type");
  });
  opt(j, p, "fov", [&](const Json& v, const std::string& q) {
    Range r = v.is_number() && v.get<double>() > 0 && v.get<double>() < limits::kMinFovDegrees
                  ? Range{limits::kMinFovDegrees, 180, false, true, "narrower views lose their pixel directions"}
                  : Range::open(0, 180);
    r_.read_float(v, q, c.fov_degrees, r);
  });
  if (j.contains("look_at") && j.contains("matrix")) r_.error(p, "give either \"look_at\" or \"matrix\", not both");
  bool has_focus = j.contains("focus_distance");
  opt(j, p, "look_at", [&](const Json& v, const std::string& q) { parse_look_at(v, q, has_focus); });
  opt(j, p, "matrix", [&](const Json& v, const std::string& q) { parse_camera_matrix(v, q); });
  opt(j, p, "aperture", [&](const Json& v, const std::string& q) {
    Range r = v.is_number() && v.get<double>() < 0
                  ? Range::at_least(0)
                  : Range::closed(0, limits::kMaxCoordinate).because("the lengths Dermis represents");
    r_.read_float(v, q, c.aperture_radius, r);
  });
  opt(j, p, "focus_distance", [&](const Json& v, const std::string& q) {
    Range r = v.is_number() && v.get<double>() <= 0 ? Range::above(0) : Range::length();
    r_.read_float(v, q, c.focus_distance, r);
  });
  opt(j, p, "shutter", [&](const Json& v, const std::string& q) {
    std::vector<double> s;
    if (!r_.read_numbers(v, q, 2, s, Range::closed(-1, 1))) return;
    if (s[1] < s[0]) {
      r_.error(q, "shutter closes before it opens");
      return;
    }
    c.shutter_open = float(s[0]), c.shutter_close = float(s[1]);
  });
  opt(j, p, "shutter_curve", [&](const Json& v, const std::string& q) {
    int t;
    if (r_.read_enum(v, q, {"box", "triangle"}, t, "shutter curve")) c.shutter_curve = CameraDesc::Curve(t);
  });
  opt(j, p, "animation", [&](const Json& v, const std::string& q) {
    if (j.contains("look_at") || j.contains("matrix")) {
      r_.error(q, "give either \"animation\" or a static \"look_at\"/\"matrix\", not both");
      return;
    }
    parse_animation(v, q, c.keys, c.interpolation, true);
    if (!c.keys.empty()) c.camera_to_world = c.keys.front().value.transform();
  });
}

void ShotParser::parse_look_at(const Json& j, const std::string& p, bool has_focus) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, {"eye", "target", "up"});
  Vec3 eye, target, up{0, 1, 0};
  std::string q;
  bool ok = true;
  if (const Json* v = r_.required(j, p, "eye", q))
    ok = r_.read_position(*v, q, eye) && ok;
  else
    ok = false;
  if (const Json* v = r_.required(j, p, "target", q))
    ok = r_.read_position(*v, q, target) && ok;
  else
    ok = false;
  if (const Json* v = r_.member(j, p, "up", q)) ok = r_.read_direction(*v, q, up, "up") && ok;
  if (!ok) return;
  // why double: with coordinates up to 1e12 the float square of the distance could
  // overflow, and a tiny distance would underflow into a wrong "same point".
  double dx = double(target.x) - eye.x, dy = double(target.y) - eye.y, dz = double(target.z) - eye.z;
  double dist = std::hypot(dx, dy, dz);
  if (!(dist >= limits::kMinLength)) {
    r_.error(p, dist > 0 ? "eye and target are " + scene_detail::format_number(dist) +
                               " apart, closer than the smallest length Dermis represents (" +
                               scene_detail::format_number(limits::kMinLength) + ")"
                         : std::string("eye and target are the same point"));
    return;
  }
  double cx = double(up.y) * dz - double(up.z) * dy, cy = double(up.z) * dx - double(up.x) * dz,
         cz = double(up.x) * dy - double(up.y) * dx;
  if (std::hypot(cx, cy, cz) < 1e-6 * dist) {
    r_.error(p + "/up", "up is parallel to the view direction");
    return;
  }
  shot_.camera.camera_to_world = Transform::look_at(eye, target, up);
  if (!has_focus) shot_.camera.focus_distance = dist;
}

void ShotParser::parse_camera_matrix(const Json& j, const std::string& p) {
  Transform t;
  if (!r_.read_matrix(j, p, t)) return;
  // why: the camera's ray directions, depth AOV and lens assume a rigid camera-to-world.
  Vec3 x{t.m(0, 0), t.m(1, 0), t.m(2, 0)}, y{t.m(0, 1), t.m(1, 1), t.m(2, 1)}, z{t.m(0, 2), t.m(1, 2), t.m(2, 2)};
  const float tol = 1e-3f;  // why: matrices exported from DCCs carry float noise
  bool rigid = std::abs(length(x) - 1) < tol && std::abs(length(y) - 1) < tol && std::abs(length(z) - 1) < tol &&
               std::abs(dot(x, y)) < tol && std::abs(dot(y, z)) < tol && std::abs(dot(x, z)) < tol &&
               dot(cross(x, y), z) > 0;
  if (!rigid) {
    r_.error(p, "the camera matrix must be a rotation plus a translation (no scale, shear or mirroring)");
    return;
  }
  shot_.camera.camera_to_world = t;
}

// ---- lights -------------------------------------------------------------------------

void ShotParser::parse_lights(const Json& j, const std::string& p) {
  if (!r_.expect_array(j, p)) return;
  std::map<std::string, std::string> names;  // name -> pointer
  std::string environment;                   // pointer of the first environment
  for (size_t i = 0; i < j.size(); ++i) {
    std::string q = p + "/" + std::to_string(i);
    LightDesc l;
    l.name = "light" + std::to_string(i);
    l.location = q;
    size_t before = r_.error_count();
    parse_light(j[i], q, l);
    if (r_.error_count() != before) continue;
    if (auto [it, fresh] = names.emplace(l.name, q); !fresh) {
      r_.error(q + "/name", "duplicate light name \"" + l.name + "\" (also " + it->second + ")");
      continue;
    }
    if (l.type == LightType::Environment) {
      if (!environment.empty()) {
        r_.error(q, "only one environment light is allowed (another is " + environment + ")");
        continue;
      }
      environment = q;
    }
    shot_.lights.push_back(l);
  }
}

void ShotParser::parse_light(const Json& j, const std::string& p, LightDesc& l) {
  if (!r_.expect_object(j, p)) return;
  std::string q;
  int type = -1;
  if (const Json* v = r_.required(j, p, "type", q)) r_.read_enum(*v, q, kLightTypes, type, "light type");
  if (type < 0) {
    std::vector<std::string> all = kLightCommonKeys;
    for (const auto& keys : kLightTypeKeys) all = concat(all, keys);
    r_.check_keys(j, p, all);
    return;
  }
  l.type = LightType(type);
  std::vector<std::string> elsewhere;
  for (size_t t = 0; t < kLightTypeKeys.size(); ++t)
    if (int(t) != type) elsewhere = concat(elsewhere, kLightTypeKeys[t]);
  const std::string& tn = kLightTypes[type];
  r_.check_keys(j, p, concat(kLightCommonKeys, kLightTypeKeys[type]), "a " + tn + " light", elsewhere,
                "a " + tn + " light takes " + join(kLightTypeKeys[type]));
  opt(j, p, "name", [&](const Json& v, const std::string& k) { r_.read_string(v, k, l.name); });
  opt(j, p, "color", [&](const Json& v, const std::string& k) { r_.read_rgb(v, k, l.color, Range::at_least(0)); });
  opt(j, p, "intensity",
      [&](const Json& v, const std::string& k) { r_.read_float(v, k, l.intensity, Range::at_least(0)); });
  double exposure = 0;
  opt(j, p, "exposure",
      [&](const Json& v, const std::string& k) { r_.read_number(v, k, exposure, Range::closed(-64, 64)); });
  // why double: colour, intensity and 2^exposure are each in range, their product may not be.
  double peak = std::max({l.color.r, l.color.g, l.color.b}) * double(l.intensity) * std::exp2(exposure);
  l.intensity = float(std::min(double(l.intensity) * std::exp2(exposure), double(FLT_MAX)));
  std::string what = l.type == LightType::Distant ? "irradiance" : "radiance";
  if (!within(peak, 0, limits::kMaxRadiance) &&
      (j.contains("intensity") || j.contains("color") || j.contains("exposure")))
    r_.error(p + (j.contains("intensity")  ? "/intensity"
                  : j.contains("exposure") ? "/exposure"
                                           : "/color"),
             "the light's " + what + " (color x intensity x 2^exposure) peaks at " + scene_detail::format_number(peak) +
                 ", above " + scene_detail::format_number(limits::kMaxRadiance) +
                 " (path weights multiply it and must stay finite in single precision)");
  parse_light_shape(j, p, l);
}

void ShotParser::parse_light_shape(const Json& j, const std::string& p, LightDesc& l) {
  switch (l.type) {
    case LightType::Quad:
      opt(j, p, "corner", [&](const Json& v, const std::string& k) { r_.read_position(v, k, l.corner); });
      parse_quad_edges(j, p, l);
      opt(j, p, "two_sided", [&](const Json& v, const std::string& k) { r_.read_bool(v, k, l.two_sided); });
      break;
    case LightType::Sphere:
      opt(j, p, "center", [&](const Json& v, const std::string& k) { r_.read_position(v, k, l.center); });
      opt(j, p, "radius", [&](const Json& v, const std::string& k) {
        r_.read_float(v, k, l.radius, v.is_number() && v.get<double>() <= 0 ? Range::above(0) : Range::length());
      });
      break;
    case LightType::Distant:
      opt(j, p, "direction",
          [&](const Json& v, const std::string& k) { r_.read_direction(v, k, l.direction, "direction"); });
      l.direction = normalize(l.direction);
      opt(j, p, "angle", [&](const Json& v, const std::string& k) {
        r_.read_float(v, k, l.angle_degrees, Range{0, 180, false, true});
      });
      break;
    case LightType::Environment:
      opt(j, p, "map",
          [&](const Json& v, const std::string& k) { r_.read_existing_file(v, k, l.map, "environment map"); });
      opt(j, p, "rotation",
          [&](const Json& v, const std::string& k) { r_.read_float(v, k, l.rotation_degrees, degrees_range()); });
      break;
  }
}

void ShotParser::parse_quad_edges(const Json& j, const std::string& p, LightDesc& l) {
  // The edges in double precision: a float cross product of long edges overflows and one
  // of short edges underflows, and either would read as "parallel".
  double e[2][3] = {{l.edge_u.x, l.edge_u.y, l.edge_u.z}, {l.edge_v.x, l.edge_v.y, l.edge_v.z}};
  bool ok = true;
  for (int i = 0; i < 2; ++i) {
    const char* key = i == 0 ? "edge_u" : "edge_v";
    opt(j, p, key, [&](const Json& v, const std::string& k) {
      std::vector<double> d;
      if (!r_.read_numbers(v, k, 3, d)) {
        ok = false;
        return;
      }
      double len = std::hypot(d[0], d[1], d[2]);
      if (len == 0) {
        r_.error(k, std::string(key) + " has zero length");
        ok = false;
      } else if (!Range::length().contains(len)) {
        r_.error(k, std::string(key) + " has length " + scene_detail::format_number(len) + ", which must be " +
                        Range::length().describe() + " (" + Range::length().why + ")");
        ok = false;
      } else {
        std::copy(d.begin(), d.end(), e[i]);
      }
    });
  }
  if (!ok) return;
  double n[3] = {e[0][1] * e[1][2] - e[0][2] * e[1][1], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                 e[0][0] * e[1][1] - e[0][1] * e[1][0]};
  double area = std::hypot(n[0], n[1], n[2]);
  double lu = std::hypot(e[0][0], e[0][1], e[0][2]), lv = std::hypot(e[1][0], e[1][1], e[1][2]);
  if (area <= 1e-6 * lu * lv) {
    r_.error(p, "edge_u and edge_v are parallel: the quad has no area");
    return;
  }
  if (area < limits::kMinLength * limits::kMinLength) {
    r_.error(p, "the quad's area " + scene_detail::format_number(area) + " is below " +
                    scene_detail::format_number(limits::kMinLength * limits::kMinLength) +
                    ", the smallest Dermis can sample in single precision");
    return;
  }
  l.edge_u = Vec3(float(e[0][0]), float(e[0][1]), float(e[0][2]));
  l.edge_v = Vec3(float(e[1][0]), float(e[1][1]), float(e[1][2]));
}

// ---- materials ----------------------------------------------------------------------

void ShotParser::parse_materials(const Json& j, const std::string& p) {
  if (!j.is_object()) {
    r_.error(p, "expected an object mapping material names to materials, got " + scene_detail::describe_value(j));
    return;
  }
  for (const auto& [name, value] : j.items()) {
    std::string q = p + "/" + scene_detail::pointer_token(name);
    material_names_.push_back(name);
    if (name.empty()) {
      r_.error(q, "a material name must not be empty");
      continue;
    }
    MaterialDesc m;
    m.name = name;
    m.location = q;
    size_t before = r_.error_count();
    parse_material(value, q, m);
    // why: a broken material is still a known name, so objects using it get no second error.
    material_index_[name] = int(shot_.materials.size());
    if (r_.error_count() == before) shot_.materials.push_back(m);
  }
}

void ShotParser::parse_material(const Json& j, const std::string& p, MaterialDesc& m) {
  if (!r_.expect_object(j, p)) return;
  int type = 0;
  bool known = true;
  opt(j, p, "type",
      [&](const Json& v, const std::string& k) { known = r_.read_enum(v, k, kMaterialTypes, type, "material type"); });
  if (!known) {
    r_.check_keys(j, p, {"type", "albedo", "roughness", "ior", "bump", "bump_scale"});
    return;
  }
  m.type = MaterialType(type);
  if (m.type == MaterialType::Subsurface) {
    r_.check_keys(j, p, kSubsurfaceKeys, "a subsurface material");
    parse_subsurface(j, p, m);
    parse_bump(j, p, m);
    return;
  }
  if (m.type == MaterialType::Diffuse)
    r_.check_keys(j, p, {"type", "albedo", "bump", "bump_scale"}, "a diffuse material", {"roughness", "ior"},
                  "only a coated_diffuse material has a coat");
  else
    r_.check_keys(j, p, {"type", "albedo", "roughness", "ior", "bump", "bump_scale"}, "a coated_diffuse material");
  opt(j, p, "albedo", [&](const Json& v, const std::string& k) { read_color_param(v, k, m.albedo, true); });
  parse_bump(j, p, m);
  if (m.type != MaterialType::CoatedDiffuse) return;
  opt(j, p, "roughness",
      [&](const Json& v, const std::string& k) { read_float_param(v, k, m.roughness, Range::closed(0, 1)); });
  opt(j, p, "ior", [&](const Json& v, const std::string& k) { r_.read_float(v, k, m.ior, Range::above(1)); });
}

void ShotParser::parse_bump(const Json& j, const std::string& p, MaterialDesc& m) {
  opt(j, p, "bump", [&](const Json& v, const std::string& k) {
    TextureDesc t;
    if (!v.is_object()) {
      r_.error(k, "expected a texture object {\"texture\": \"height.tx\"}, got " + scene_detail::describe_value(v));
      return;
    }
    t.data = true;
    if (parse_texture(v, k, t, false)) m.bump = t;
  });
  opt(j, p, "bump_scale", [&](const Json& v, const std::string& k) {
    // why: a bump taller than a scene unit per unit of height is a displacement, not a bump.
    r_.read_float(v, k, m.bump_scale, Range::closed(-1, 1));
  });
  if (j.is_object() && j.contains("bump_scale") && !j.contains("bump"))
    r_.error(p + "/bump_scale", "bump_scale needs a \"bump\" height texture");
}

bool ShotParser::parse_texture(const Json& j, const std::string& p, TextureDesc& t, bool checker_ok) {
  if (!r_.expect_object(j, p)) return false;
  size_t before = r_.error_count();
  t.location = p;
  if (j.contains("checker") && checker_ok) {
    r_.check_keys(j, p, {"checker"}, "a checker texture");
    parse_checker(j, p, t);
    return r_.error_count() == before;
  }
  r_.check_keys(j, p, kTextureKeys, "a texture",
                checker_ok ? std::vector<std::string>{"checker"} : std::vector<std::string>{},
                "a checker is a texture of its own: {\"checker\": {...}}");
  std::string q;
  if (const Json* v = r_.required(j, p, "texture", q)) {
    std::string path;
    if (r_.read_string(*v, q, path)) {
      t.kind = TextureDesc::Kind::Image;
      t.path = r_.resolve(path);
      check_texture_path(t.path, q);
    }
  }
  opt(j, p, "colorspace", [&](const Json& v, const std::string& k) { r_.read_string(v, k, t.colorspace); });
  opt(j, p, "wrap", [&](const Json& v, const std::string& k) {
    int w = 0;
    if (r_.read_enum(v, k, kWrapModes, w, "wrap mode")) t.wrap = TextureWrap(w);
  });
  return r_.error_count() == before;
}

void ShotParser::read_color_param(const Json& v, const std::string& k, Param<Rgb>& out, bool checker_ok) {
  if (v.is_object()) {
    TextureDesc t;
    if (!parse_texture(v, k, t, checker_ok)) return;
    out.texture = t;
    // why: what the albedo means where no texture applies (the checker's mean colour).
    if (t.kind == TextureDesc::Kind::Checker) out.value = (t.checker.a + t.checker.b) * 0.5f;
    return;
  }
  r_.read_rgb(v, k, out.value, Range::closed(0, 1));
}

void ShotParser::read_float_param(const Json& v, const std::string& k, Param<float>& out, Range r) {
  if (v.is_object()) {
    TextureDesc t;
    t.data = true;
    if (parse_texture(v, k, t, false)) out.texture = t;
    return;
  }
  r_.read_float(v, k, out.value, r);
}

void ShotParser::check_texture_path(const std::string& path, const std::string& p) {
  namespace fs = std::filesystem;
  size_t udim = path.find("<UDIM>");
  // A misspelt or unterminated tile token would silently look up a file of that name.
  for (const char* token : {"<udim>", "<Udim>", "<UDIM", "UDIM>", "<uvtile>", "<UVTILE>"}) {
    size_t at = path.find(token);
    if (at != std::string::npos && !(std::string(token) == "<UDIM" && at == udim) &&
        !(std::string(token) == "UDIM>" && udim != std::string::npos && at == udim + 1)) {
      r_.error(p, "bad UDIM pattern \"" + path + "\": write the tile number as <UDIM> (1001, 1002, ...)");
      return;
    }
  }
  if (udim != std::string::npos) {
    if (path.find("<UDIM>", udim + 1) != std::string::npos) {
      r_.error(p, "bad UDIM pattern \"" + path + "\": <UDIM> may appear only once");
      return;
    }
    if (path.find('/', udim) != std::string::npos) {
      r_.error(p, "bad UDIM pattern \"" + path + "\": <UDIM> must be in the file name, not a folder");
      return;
    }
    // At least one tile must exist: the name with <UDIM> replaced by a 4-digit tile >= 1001.
    fs::path file(path);
    std::string name = file.filename().string();
    size_t at = name.find("<UDIM>");
    std::string prefix = name.substr(0, at), suffix = name.substr(at + 6);
    std::error_code ec;
    bool any = false;
    // why: a bare file name lives in the working directory ("" is not a directory).
    const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      std::string n = it->path().filename().string();
      if (n.size() != prefix.size() + 4 + suffix.size() || n.compare(0, prefix.size(), prefix) != 0 ||
          n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      std::string tile = n.substr(prefix.size(), 4);
      if (tile.find_first_not_of("0123456789") == std::string::npos && std::stoi(tile) >= 1001 &&
          it->is_regular_file(ec)) {
        any = true;
        break;
      }
    }
    if (!any)
      r_.error(p, "no tile of the UDIM texture \"" + path + "\" exists (looked for " + prefix + "1001" + suffix +
                      " and the other tiles)");
    return;
  }
  std::error_code ec;
  if (!fs::exists(path, ec))
    r_.error(p, "no such texture file \"" + path + "\"");
  else if (!fs::is_regular_file(path, ec))
    r_.error(p, "texture \"" + path + "\" is not a regular file");
}

void ShotParser::parse_checker(const Json& j, const std::string& p, TextureDesc& t) {
  std::string q;
  const Json* c = r_.required(j, p, "checker", q);
  if (!c || !r_.expect_object(*c, q)) return;
  r_.check_keys(*c, q, {"scale", "colors"}, "a checker");
  CheckerDesc& ch = t.checker;
  t.kind = TextureDesc::Kind::Checker;
  opt(*c, q, "scale", [&](const Json& v, const std::string& k) {
    r_.read_float(v, k, ch.scale, Range{0, limits::kMaxCheckerScale, true, false});
  });
  opt(*c, q, "colors", [&](const Json& v, const std::string& k) {
    if (!v.is_array() || v.size() != 2) {
      r_.error(k, "expected two colours, got " + scene_detail::describe_value(v));
      return;
    }
    r_.read_rgb(v[0], k + "/0", ch.a, Range::closed(0, 1));
    r_.read_rgb(v[1], k + "/1", ch.b, Range::closed(0, 1));
  });
}

void ShotParser::parse_subsurface(const Json& j, const std::string& p, MaterialDesc& m) {
  SubsurfaceDesc& ss = m.subsurface;
  m.ior = 1.4f;  // why: skin, wax and marble are near 1.4; the BSDF default 1.5 is glass
  auto choice = [&](const char* key, const std::vector<std::string>& names, const char* what, auto&& set) {
    opt(j, p, key, [&](const Json& v, const std::string& k) {
      int t;
      if (r_.read_enum(v, k, names, t, what)) set(t);
    });
  };
  opt(j, p, "albedo", [&](const Json& v, const std::string& k) { read_color_param(v, k, m.albedo, true); });
  Rgb radius = ss.lobes.front().radius;
  std::string radius_ptr;
  opt(j, p, "radius", [&](const Json& v, const std::string& k) {
    radius_ptr = k;
    r_.read_rgb(v, k, radius, Range::above(0));
  });
  opt(j, p, "scale", [&](const Json& v, const std::string& k) { read_float_param(v, k, ss.scale, Range::above(0)); });
  opt(j, p, "ior", [&](const Json& v, const std::string& k) { r_.read_float(v, k, m.ior, Range::closed(1, 3)); });
  bool listed = false;
  LobeKind kind = LobeKind::burley;
  opt(j, p, "profile", [&](const Json& v, const std::string& k) {
    if (v.is_array()) {
      listed = true;
      parse_profile_lobes(v, k, ss);
      return;
    }
    int t;
    if (r_.read_enum(v, k, {"burley", "cubic", "gaussian"}, t, "profile (or a list of lobes)"))
      kind = t == 0 ? LobeKind::burley : t == 1 ? LobeKind::cubic : LobeKind::gaussian;
  });
  if (listed && !radius_ptr.empty())
    r_.error(radius_ptr, "a profile given as a list of lobes takes each lobe's \"radius\": remove this one");
  if (!listed) ss.set_single(kind, radius);
  opt(j, p, "coat", [&](const Json& v, const std::string& k) {
    if (!r_.expect_object(v, k)) return;
    r_.check_keys(v, k, {"roughness"}, "a coat");
    ss.coat = true;
    opt(v, k, "roughness",
        [&](const Json& w, const std::string& q) { read_float_param(w, q, ss.coat_roughness, Range::closed(0, 1)); });
  });
  choice("boundary", {"fresnel", "lambert"}, "boundary",
         [&](int t) { ss.boundary = t == 0 ? BoundaryKind::fresnel : BoundaryKind::lambert; });
  choice("probe_axes", {"mis", "normal", "split"}, "probe_axes", [&](int t) { ss.options.axes = ProbeAxes(t); });
  choice("probe_hits", {"all", "one"}, "probe_hits", [&](int t) { ss.options.hits = ProbeHits(t); });
  choice("probe_channels", {"mis", "each"}, "probe_channels",
         [&](int t) { ss.options.channels = ProbeChannels(t); });
  choice("probe_channel_weights", {"spread", "uniform"}, "probe_channel_weights",
         [&](int t) { ss.options.channel_weights = t == 0 ? ChannelWeights::spread : ChannelWeights::uniform; });
  opt(j, p, "probe_normal_probability", [&](const Json& v, const std::string& k) {
    if (v.is_string() && v.get<std::string>() == "auto") {
      ss.options.adaptive_normal_probability = true;
      return;
    }
    if (v.is_string()) {
      r_.error(k, "expected a number in (0, 1) or \"auto\", got \"" + v.get<std::string>() + "\"");
      return;
    }
    ss.options.adaptive_normal_probability = false;  // a number fixes p_n
    r_.read_float(v, k, ss.options.normal_probability,
                  Range::open(0, 1).because("the tangent axes need probes where the surface is steep"));
  });
  choice("lobe_sampling", {"mis", "widest"}, "lobe_sampling", [&](int t) { ss.options.lobes = LobeSampling(t); });
  choice("mis", {"balance", "power"}, "MIS heuristic", [&](int t) { ss.options.heuristic = MisHeuristic(t); });
  opt(j, p, "diffuse_depth", [&](const Json& v, const std::string& k) {
    r_.read_int(v, k, ss.diffuse_depth, Range::closed(0, limits::kMaxDepth));
  });
  opt(j, p, "albedo_blur",
      [&](const Json& v, const std::string& k) { r_.read_float(v, k, ss.albedo_blur, Range::closed(0, 1)); });
  opt(j, p, "sss_set", [&](const Json& v, const std::string& k) { r_.read_string(v, k, ss.set); });
  choice("estimator", {"probe", "reference"}, "subsurface estimator",
         [&](int t) { ss.estimator = SubsurfaceEstimator(t); });
  opt(j, p, "reference_samples", [&](const Json& v, const std::string& k) {
    r_.read_int(v, k, ss.reference_samples, Range::closed(1, kMaxReferenceSamples));
  });
  check_scatter_distances(j, p, m);
}

void ShotParser::check_scatter_distances(const Json& j, const std::string& p, const MaterialDesc& m) {
  const SubsurfaceDesc& ss = m.subsurface;
  bool listed = j.contains("profile") && j["profile"].is_array();
  // why: the profile is built from radius x scale in single precision; its densities go
  // as 1 / r^2 and its probes are traced as rays, so the product must be a length. A
  // painted scale is only known per shading point: then the radius alone is checked.
  double scale = ss.scale.texture ? 1.0 : double(ss.scale.value);
  const char* product = ss.scale.texture ? "" : " x scale";
  for (size_t i = 0; i < ss.lobes.size(); ++i) {
    std::string radius_ptr = listed ? p + "/profile/" + std::to_string(i) + "/radius" : p + "/radius";
    for (int c = 0; c < 3; ++c) {
      double d = double(ss.lobes[i].radius[c]) * scale;
      if (within(d, limits::kMinLength, limits::kMaxCoordinate)) continue;
      std::string where = j.contains("scale") && !ss.scale.texture ? p + "/scale" : radius_ptr;
      r_.error(where, std::string(listed ? "the lobe's radius" : "radius") + product + " is " +
                          scene_detail::format_number(d) + " in channel " + "RGB"[c] + ", outside " +
                          Range::length().describe().substr(3) + ", the scatter distances Dermis represents");
      return;
    }
  }
  // why: a channel whose lobes all weigh 0 has no profile and would render black.
  for (int c = 0; c < 3; ++c) {
    double w = 0;
    for (const ProfileLobeDesc& l : ss.lobes) w += l.weight[c];
    if (w <= 0 && (m.albedo.texture || m.albedo.value[c] > 0)) {
      r_.error(p + "/profile", std::string("no lobe has a positive weight in channel ") + "RGB"[c] +
                                   ", whose albedo is not 0 (it would render black)");
      return;
    }
  }
}

void ShotParser::parse_profile_lobes(const Json& j, const std::string& p, SubsurfaceDesc& ss) {
  ss.lobes.clear();
  if (j.empty()) {
    r_.error(p, "a profile given as a list needs at least one lobe");
    return;
  }
  if (j.size() > kMaxProfileLobes) {
    r_.error(p, "a profile may have at most " + std::to_string(kMaxProfileLobes) + " lobes, got " +
                    std::to_string(j.size()));
    return;
  }
  for (size_t i = 0; i < j.size(); ++i) {
    std::string q = p + "/" + std::to_string(i);
    const Json& lj = j[i];
    if (!r_.expect_object(lj, q)) continue;
    r_.check_keys(lj, q, {"type", "weight", "radius"}, "a profile lobe");
    ProfileLobeDesc l;
    std::string k;
    if (const Json* v = r_.required(lj, q, "type", k)) {
      int t;
      if (r_.read_enum(*v, k, {"cubic", "gaussian", "burley"}, t, "lobe type")) l.kind = LobeKind(t);
    }
    opt(lj, q, "weight", [&](const Json& v, const std::string& w) { r_.read_rgb(v, w, l.weight, Range::at_least(0)); });
    if (const Json* v = r_.required(lj, q, "radius", k)) r_.read_rgb(*v, k, l.radius, Range::above(0));
    ss.lobes.push_back(l);
  }
}

// ---- objects ------------------------------------------------------------------------

void ShotParser::parse_objects(const Json& j, const std::string& p) {
  if (!r_.expect_array(j, p)) return;
  std::map<std::string, std::string> names;
  for (size_t i = 0; i < j.size(); ++i) {
    std::string q = p + "/" + std::to_string(i);
    ObjectDesc o;
    o.name = "object" + std::to_string(i);
    o.location = q;
    size_t before = r_.error_count();
    parse_object(j[i], q, o);
    if (r_.error_count() != before) continue;
    if (auto [it, fresh] = names.emplace(o.name, q); !fresh) {
      r_.error(q + "/name", "duplicate object name \"" + o.name + "\" (also " + it->second + ")");
      continue;
    }
    shot_.objects.push_back(o);
  }
}

void ShotParser::parse_object(const Json& j, const std::string& p, ObjectDesc& o) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, kObjectKeys, "an object");
  std::string q;
  opt(j, p, "name", [&](const Json& v, const std::string& k) { r_.read_string(v, k, o.name); });
  if (const Json* v = r_.required(j, p, "mesh", q)) {
    if (v->is_string() && !ends_with_nocase(v->get<std::string>(), ".obj")) {
      r_.error(q, "mesh must be a Wavefront OBJ file ending in \".obj\", got \"" + v->get<std::string>() + "\"");
    } else if (v->is_string() && v->get<std::string>().find('#') != std::string::npos) {
      o.mesh = r_.resolve(v->get<std::string>());
      o.mesh_sequence = true;
      check_sequence(o.mesh, q);
    } else {
      r_.read_existing_file(*v, q, o.mesh, "mesh file");
    }
  }
  if (const Json* v = r_.required(j, p, "material", q)) {
    std::string name;
    if (r_.read_string(*v, q, name, true)) {
      auto it = material_index_.find(name);
      if (it == material_index_.end())
        r_.error(q, "unknown material \"" + name + "\" (" +
                        (material_names_.empty() ? "no materials are defined" : "have: " + join(material_names_)) +
                        ")");
      else
        o.material = it->second;
    }
  }
  opt(j, p, "transform", [&](const Json& v, const std::string& k) { parse_transform(v, k, o.object_to_world); });
  opt(j, p, "animation", [&](const Json& v, const std::string& k) {
    if (j.contains("transform")) {
      r_.error(k, "give either \"animation\" or \"transform\", not both");
      return;
    }
    parse_animation(v, k, o.keys, o.interpolation, false);
    if (!o.keys.empty()) o.object_to_world = o.keys.front().value.transform();
  });
  opt(j, p, "motion_samples", [&](const Json& v, const std::string& k) {
    // why: 64 steps is far beyond what any shutter needs and bounds memory.
    r_.read_int(v, k, o.motion_samples, Range::closed(2, 64));
  });
  opt(j, p, "subdiv", [&](const Json& v, const std::string& k) {
    SubdivSettings s;
    size_t before = r_.error_count();
    parse_subdiv(v, k, s);
    if (r_.error_count() == before) o.subdiv = s;
  });
}

void ShotParser::parse_subdiv(const Json& j, const std::string& p, SubdivSettings& s) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, kSubdivKeys, "subdiv settings");
  opt(j, p, "scheme",
      [&](const Json& v, const std::string& k) { read_subdiv_enum(v, k, 4, "subdivision scheme", s.scheme); });
  opt(j, p, "level", [&](const Json& v, const std::string& k) {
    int l = 0;
    if (r_.read_int(v, k, l, Range::closed(0, kMaxSubdivLevel))) s.level = l;
  });
  opt(j, p, "max_edge_pixels", [&](const Json& v, const std::string& k) {
    if (j.contains("level")) {
      r_.error(k, "give either \"level\" (uniform dicing) or \"max_edge_pixels\" (adaptive dicing), not both");
      return;
    }
    float e = 0;
    if (r_.read_float(v, k, e, Range::above(0))) s.max_edge_pixels = e;
  });
  opt(j, p, "max_level", [&](const Json& v, const std::string& k) {
    // why: uniform dicing would silently ignore it; the level is "level" there.
    if (!j.contains("max_edge_pixels")) {
      r_.error(k, "\"max_level\" caps adaptive dicing and needs \"max_edge_pixels\" (uniform dicing uses \"level\")");
      return;
    }
    r_.read_int(v, k, s.max_level, Range::closed(0, kMaxSubdivLevel));
  });
  opt(j, p, "boundary", [&](const Json& v, const std::string& k) {
    BoundaryInterpolation b{};
    if (read_subdiv_enum(v, k, 3, "boundary interpolation", b)) s.boundary = b;
  });
  opt(j, p, "face_varying", [&](const Json& v, const std::string& k) {
    FaceVaryingInterpolation f{};
    if (read_subdiv_enum(v, k, 6, "face-varying interpolation", f)) s.face_varying = f;
  });
  opt(j, p, "crease_method", [&](const Json& v, const std::string& k) {
    CreaseMethod c{};
    if (read_subdiv_enum(v, k, 2, "crease method", c)) s.crease_method = c;
  });
  opt(j, p, "smooth_triangles", [&](const Json& v, const std::string& k) {
    bool b = false;
    if (r_.read_bool(v, k, b)) s.smooth_triangles = b;
  });
}

void ShotParser::parse_animation(const Json& j, const std::string& p, std::vector<TransformKey>& keys,
                                 Interpolation& interp, bool camera) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, {"interpolation", "keys"});
  opt(j, p, "interpolation", [&](const Json& v, const std::string& q) {
    int t;
    if (r_.read_enum(v, q, {"linear", "smooth"}, t, "interpolation")) interp = Interpolation(t);
  });
  std::string q;
  const Json* kj = r_.required(j, p, "keys", q);
  if (!kj || !r_.expect_array(*kj, q)) return;
  if (kj->empty()) {
    r_.error(q, "an animation needs at least one key");
    return;
  }
  std::vector<TransformKey> out;
  bool ok = true;
  for (size_t i = 0; i < kj->size(); ++i) {
    std::string kq = q + "/" + std::to_string(i);
    TransformKey key;
    if (!parse_key((*kj)[i], kq, key, camera)) {
      ok = false;
      continue;
    }
    if (!out.empty() && !(key.time > out.back().time)) {
      r_.error(kq + "/frame", "keyframes out of order: frame " + std::to_string(key.time) + " does not come after " +
                                  std::to_string(out.back().time));
      ok = false;
      continue;
    }
    out.push_back(key);
  }
  if (ok) keys = std::move(out);
}

bool ShotParser::parse_key(const Json& j, const std::string& p, TransformKey& key, bool camera) {
  if (!r_.expect_object(j, p)) return false;
  size_t before = r_.error_count();
  std::string q;
  if (const Json* v = r_.required(j, p, "frame", q)) r_.read_float(*v, q, key.time, frame_range());
  Transform t;
  if (camera && j.contains("look_at")) {
    r_.check_keys(j, p, {"frame", "look_at"}, "a camera key with look_at");
    Transform saved = shot_.camera.camera_to_world;
    float saved_focus = shot_.camera.focus_distance;
    parse_look_at(j["look_at"], p + "/look_at", true);
    t = shot_.camera.camera_to_world;
    shot_.camera.camera_to_world = saved;
    shot_.camera.focus_distance = saved_focus;
  } else {
    Json rest = j;
    rest.erase("frame");
    std::vector<std::string> allowed = kTransformKeys;
    allowed.push_back("frame");
    if (camera) {
      // why: the camera's rays, its depth AOV and the EXR camera matrices assume a rigid
      // camera-to-world; a scaled camera would disagree with its own metadata.
      allowed.erase(std::find(allowed.begin(), allowed.end(), "scale"));
      allowed.push_back("look_at");
    }
    r_.check_keys(j, p, allowed, camera ? "a camera key" : "a key",
                  camera ? std::vector<std::string>{"scale"} : std::vector<std::string>{},
                  "a camera is rigid: it takes translate, rotate, euler, quaternion, matrix or look_at, never a scale");
    if (r_.error_count() != before) return false;
    parse_transform(rest, p, t);
  }
  if (r_.error_count() != before) return false;
  if (!decompose(t.m, key.value)) {
    r_.error(p,
             "a keyframed transform must be scale, rotation and translation (no shear or mirroring): it is "
             "interpolated as such");
    return false;
  }
  const Vec3& sc = key.value.scale;
  if (camera && (std::abs(sc.x - 1) > 1e-3f || std::abs(sc.y - 1) > 1e-3f || std::abs(sc.z - 1) > 1e-3f)) {
    r_.error(p + (j.contains("matrix") ? "/matrix" : ""),
             "a camera key must be a rotation plus a translation (no scale): its matrix scales by [" +
                 scene_detail::format_number(sc.x) + ", " + scene_detail::format_number(sc.y) + ", " +
                 scene_detail::format_number(sc.z) + "]");
    return false;
  }
  return true;
}

void ShotParser::check_sequence(const std::string& pattern, const std::string& p) {
  // why: the frames a render needs are those its motion interval touches, rounded
  // outwards: the shutter, or frame +-0.5 when a closed shutter writes motion vectors
  // (render/motion.cpp's frame_motion).
  const RenderSettings& rs = shot_.render;
  const CameraDesc& c = shot_.camera;
  // why: without a shutter the motion AOV still differences positions over frame +-0.5.
  float open = c.shutter_open, close = c.shutter_close;
  bool motion_aov = std::find(rs.aovs.begin(), rs.aovs.end(), "motion") != rs.aovs.end();
  if (!c.has_motion() && motion_aov) open = -0.5f, close = 0.5f;
  auto first_of = [&](int f) { return int(std::floor(float(f) + open)); };
  auto last_of = [&](int f) { return int(std::ceil(float(f) + close)); };
  std::set<int> listed;  // the frames of an explicit list; otherwise the range's span
  for (int f : frames_)
    for (int g = first_of(f); g <= last_of(f); ++g) listed.insert(g);
  const int first = frames_.empty() ? first_of(rs.frame_start) : *listed.begin();
  const int last = frames_.empty() ? last_of(rs.frame_end) : *listed.rbegin();
  std::vector<std::string> missing;
  for (int f = first; f <= last; ++f) {
    if (!frames_.empty() && !listed.count(f)) continue;
    std::string path = frame_path(pattern, f);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) missing.push_back(path);
  }
  if (!missing.empty()) {
    // why: name every missing file a user must provide (a few; the count says the rest).
    constexpr size_t kNamed = 8;
    std::string names;
    for (size_t i = 0; i < std::min(missing.size(), kNamed); ++i) names += (i ? ", " : "") + missing[i];
    if (missing.size() > kNamed) names += ", and " + std::to_string(missing.size() - kNamed) + " more";
    r_.error(p, "mesh sequence is missing " + std::to_string(missing.size()) + " of the frames " +
                    std::to_string(first) + "-" + std::to_string(last) + " it needs: " + names);
  }
}

bool ShotParser::parse_transform(const Json& j, const std::string& p, Transform& out) {
  if (!r_.expect_object(j, p)) return false;
  if (j.contains("matrix")) {
    if (j.contains("translate") || j.contains("rotate") || j.contains("scale")) {
      r_.error(p, "give either \"matrix\" or translate/rotate/scale, not both");
      return false;
    }
    r_.check_keys(j, p, {"matrix"});
    return r_.read_matrix(j["matrix"], p + "/matrix", out);
  }
  r_.check_keys(j, p, kTransformKeys);
  if (int(j.contains("rotate")) + int(j.contains("euler")) + int(j.contains("quaternion")) > 1) {
    r_.error(p, "give one of \"rotate\", \"euler\" and \"quaternion\"");
    return false;
  }
  size_t before = r_.error_count();
  Vec3 t{0, 0, 0}, s{1, 1, 1};
  Transform rot;
  opt(j, p, "translate", [&](const Json& v, const std::string& k) { r_.read_position(v, k, t); });
  opt(j, p, "rotate", [&](const Json& v, const std::string& k) { parse_rotations(v, k, rot); });
  opt(j, p, "euler", [&](const Json& v, const std::string& k) {
    Vec3 e;
    if (r_.read_vec3(v, k, e, degrees_range()))
      rot = Transform(quat_to_matrix(quat_from_euler_xyz(e)), transpose(quat_to_matrix(quat_from_euler_xyz(e))));
  });
  opt(j, p, "quaternion", [&](const Json& v, const std::string& k) {
    std::vector<double> q;
    if (!r_.read_numbers(v, k, 4, q)) return;
    // why double: the float norm of large components overflows, of small ones underflows.
    double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(len > 1e-6)) {
      r_.error(k, "quaternion [w, x, y, z] must not be zero (its length is " + scene_detail::format_number(len) + ")");
      return;
    }
    Quat qu{float(q[0] / len), float(q[1] / len), float(q[2] / len), float(q[3] / len)};
    Mat4 m = quat_to_matrix(normalize(qu));
    rot = Transform(m, transpose(m));
  });
  opt(j, p, "scale", [&](const Json& v, const std::string& k) {
    if (v.is_number()) {
      float u = 1;
      if (r_.read_float(v, k, u)) s = Vec3(u);
    } else {
      r_.read_vec3(v, k, s);
    }
    if (s.x == 0 || s.y == 0 || s.z == 0) {
      r_.error(k, "scale must not be zero (the transform would not be invertible)");
      s = Vec3(1);
      return;
    }
    for (int i = 0; i < 3; ++i)
      if (!within(std::abs(s[i]), limits::kMinLength, limits::kMaxScale)) {
        r_.error(v.is_number() ? k : k + "/" + std::to_string(i),
                 "|scale| must be in [" + scene_detail::format_number(limits::kMinLength) + ", " +
                     scene_detail::format_number(limits::kMaxScale) + "] (the scale factors Dermis represents), got " +
                     scene_detail::format_number(s[i]));
        s = Vec3(1);
        return;
      }
  });
  if (r_.error_count() != before) return false;
  out = Transform::translate(t) * rot * Transform::scale(s);  // scale, then rotate, then translate
  return true;
}

bool ShotParser::parse_rotations(const Json& j, const std::string& p, Transform& out) {
  if (!j.is_array()) {
    r_.error(p, "expected [degrees, x, y, z] or a list of them, got " + scene_detail::describe_value(j));
    return false;
  }
  bool single = !j.empty() && j[0].is_number();
  size_t n = single ? 1 : j.size();
  Transform r;
  bool ok = true;
  for (size_t i = 0; i < n; ++i) {
    const Json& rj = single ? j : j[i];
    std::string q = single ? p : p + "/" + std::to_string(i);
    std::vector<double> d;
    if (!r_.read_numbers(rj, q, 4, d)) {
      ok = false;
      continue;
    }
    if (!degrees_range().contains(d[0])) {
      r_.error(q + "/0",
               "angle must be " + degrees_range().describe() + " (" + degrees_range().why + "), got " + rj[0].dump());
      ok = false;
      continue;
    }
    // why double: a tiny axis such as [1e-30, 0, 0] is still an axis.
    double len = std::hypot(d[1], d[2], d[3]);
    if (!(len > 0)) {
      r_.error(q, "rotation axis must not be zero");
      ok = false;
      continue;
    }
    Vec3 axis{float(d[1] / len), float(d[2] / len), float(d[3] / len)};
    r = Transform::rotate(float(d[0]), axis) * r;  // why: listed rotations apply first to last
  }
  if (ok) out = r;
  return ok;
}

// ---- colour -------------------------------------------------------------------------

void ShotParser::parse_color(const Json& j, const std::string& p) {
  if (!r_.expect_object(j, p)) return;
  r_.check_keys(j, p, kColorKeys);
  ColorDesc& c = shot_.color;
  opt(j, p, "config",
      [&](const Json& v, const std::string& k) { r_.read_existing_file(v, k, c.config, "OCIO config"); });
  opt(j, p, "working_space", [&](const Json& v, const std::string& k) { r_.read_string(v, k, c.working_space); });
  opt(j, p, "display", [&](const Json& v, const std::string& k) { r_.read_string(v, k, c.display); });
  opt(j, p, "view", [&](const Json& v, const std::string& k) { r_.read_string(v, k, c.view); });
}

/// Where `ptr` is in the document, as the position of each step among its siblings (a
/// key's index in its object, an array index): comparing these paths lexicographically is
/// comparing file order. The walk stops at the first step that does not exist, so a
/// missing key sorts with its nearest existing ancestor. Key positions are looked up in a
/// per-object index built on first use, so the cost is linear in the errors' pointers, not
/// in the document.
class FileOrder {
 public:
  explicit FileOrder(const Json& root) : root_(root) {}
  std::vector<size_t> path(const std::string& ptr) {
    std::vector<size_t> out;
    const Json* node = &root_;
    size_t at = 0;
    while (at < ptr.size() && ptr[at] == '/') {
      size_t end = ptr.find('/', at + 1);
      std::string token = unescape(ptr.substr(at + 1, (end == std::string::npos ? ptr.size() : end) - at - 1));
      at = end == std::string::npos ? ptr.size() : end;
      if (node->is_object()) {
        const auto& keys = index(*node);
        auto it = keys.find(token);
        if (it == keys.end()) break;
        out.push_back(it->second);
        node = &(*node)[token];
      } else if (node->is_array()) {
        size_t k = 0;
        auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), k);
        if (ec != std::errc() || p != token.data() + token.size() || k >= node->size()) break;
        out.push_back(k);
        node = &(*node)[k];
      } else {
        break;
      }
    }
    return out;
  }

 private:
  static std::string unescape(const std::string& t) {
    std::string s;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] == '~' && i + 1 < t.size() && (t[i + 1] == '0' || t[i + 1] == '1')) {
        s += t[i + 1] == '0' ? '~' : '/';
        ++i;
      } else {
        s += t[i];
      }
    }
    return s;
  }
  const std::map<std::string, size_t>& index(const Json& object) {
    auto [it, fresh] = keys_.try_emplace(&object);
    if (fresh) {
      size_t k = 0;
      for (const auto& item : object.items()) it->second.emplace(item.key(), k++);
    }
    return it->second;
  }
  const Json& root_;
  std::map<const Json*, std::map<std::string, size_t>> keys_;
};

/// The errors sorted by where they are in the file (the loader finds them section by
/// section); a pointer to a missing key sorts at its nearest existing ancestor.
std::vector<ErrorEntry> in_file_order(std::vector<ErrorEntry> entries, const Json& root) {
  FileOrder order(root);
  std::vector<std::pair<std::vector<size_t>, size_t>> keyed;
  for (size_t i = 0; i < entries.size(); ++i) keyed.emplace_back(order.path(entries[i].location), i);
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ErrorEntry> sorted;
  for (const auto& [_, i] : keyed) sorted.push_back(std::move(entries[i]));
  return sorted;
}

std::string too_large(uintmax_t bytes) {
  return "shot file is " + std::to_string(bytes) + " bytes, more than the " +
         std::to_string(limits::kMaxShotBytes >> 20) +
         " MiB a shot file may have (meshes and images are separate files)";
}

/// At most kMaxReported errors, then one line saying how many more there are: a file of a
/// million bad keys must not print a million lines.
std::vector<ErrorEntry> capped(std::vector<ErrorEntry> entries, size_t dropped, const std::string& path) {
  constexpr size_t kMaxReported = 100;
  if (entries.size() <= kMaxReported && dropped == 0) return entries;
  size_t more = entries.size() - std::min(entries.size(), kMaxReported) + dropped;
  entries.resize(std::min(entries.size(), kMaxReported));
  entries.push_back({path, "", "and " + std::to_string(more) + " more errors"});
  return entries;
}

}  // namespace

Shot parse_shot(const std::string& text, const std::string& path, const std::vector<int>& frames) {
  if (text.size() > limits::kMaxShotBytes) throw Error(path, "", too_large(text.size()));
  ErrorList errors;
  Shot shot;
  shot.path = path;
  Reader reader(path, std::filesystem::path(path).parent_path(), errors);
  std::optional<Json> root = scene_detail::parse_json(text, path, errors);
  if (root) {
    ShotParser(reader, shot, frames).parse(*root);
    try {
      errors.throw_if_any();
    } catch (const Error& e) {
      throw Error(capped(in_file_order(e.entries(), *root), reader.dropped(), path));
    }
  }
  errors.throw_if_any();
  return shot;
}

Shot load_shot(const std::string& path, const std::vector<int>& frames) {
  std::error_code ec;
  std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw Error(path, "", "cannot open shot file: no such file");
  if (std::filesystem::is_directory(st)) throw Error(path, "", "cannot open shot file: it is a directory");
  // why: reading a FIFO, socket or terminal blocks until some other process writes to it.
  if (!std::filesystem::is_regular_file(st))
    throw Error(path, "", "cannot open shot file: it is not a regular file (a pipe, socket or device)");
  if (uintmax_t size = std::filesystem::file_size(path, ec); !ec && size > limits::kMaxShotBytes)
    throw Error(path, "", too_large(size));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "", std::string("cannot open shot file: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path, "", "cannot read shot file");
  return parse_shot(ss.str(), path, frames);
}

}  // namespace dermis

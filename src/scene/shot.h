#pragma once
/// The validated description of a shot file (format v1, docs/scene-format.md). The loader
/// (shot_loader.cpp) fills it; render/ and app/ build the renderable scene from it. Paths
/// are already resolved relative to the shot file. Every field has the default the
/// format documents.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/subdiv/subdiv_settings.h"
#include "shading/bssrdf/fresnel_boundary.h"
#include "shading/bssrdf/probe.h"
#include "shading/bssrdf/profile.h"
#include "shading/bssrdf/reference.h"
#include "src/core/animation.h"
#include "src/core/rgb.h"
#include "src/core/transform.h"
#include "src/core/vec.h"

namespace dermis {

enum class PixelFilter { BlackmanHarris, Gaussian, Box };

/// How next-event estimation chooses a light (render.light_sampler): uniformly, in
/// proportion to power, or by a light BVH's importance at the shading point.
enum class LightSampling { Uniform, Power, Bvh };

struct RenderSettings {
  int width = 640, height = 360;
  int spp = 16;
  int max_depth = 8;  ///< path vertices after the camera (1 = direct light only)
  int rr_depth = 3;   ///< Russian roulette starts after this many bounces
  uint64_t seed = 0;
  PixelFilter filter = PixelFilter::BlackmanHarris;
  float filter_width = 3.0f;                  ///< full filter width in pixels (support is +-width/2)
  std::string output = "out/frame.####.exr";  ///< resolved; '####' is the padded frame
  std::vector<std::string> aovs;              ///< subset of "albedo", "N", "Z", "motion" (beauty RGBA always)
  int frame_start = 1, frame_end = 1;
  float fps = 24.0f;
  /// Triangle budget of each subdivided object (its estimate is checked before dicing);
  /// the same default as geometry/subdiv's kDefaultMaxTriangles.
  uint64_t max_triangles = 50'000'000;
  /// Adaptive sampling: a pixel stops once the estimated relative standard error of its
  /// luminance (the largest in its 3 x 3 neighbourhood) is below this; 0 = every pixel takes
  /// `spp` samples.
  float noise_threshold = 0;
  /// Samples every pixel takes before adaptive sampling may stop it; 0 = max(16, spp / 16).
  int min_spp = 0;
  /// Bound of the in-memory texture tile cache in MiB (OpenImageIO's max_memory_MB).
  int texture_cache_mb = 1024;
  LightSampling light_sampler = LightSampling::Bvh;
};

struct CameraDesc {
  float fov_degrees = 40.0f;  ///< vertical field of view
  /// Camera-to-world. Camera looks down -z with +y up.
  Transform camera_to_world = Transform::look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  float aperture_radius = 0.0f;  ///< lens radius in scene units (0 = pinhole)
  float focus_distance = 5.0f;   ///< distance along the view axis that is in focus
  float shutter_open = 0.0f;     ///< in frames relative to the frame (e.g. -0.25)
  float shutter_close = 0.0f;    ///< equal to open: no motion blur
  /// How exposure is weighted across the shutter: box (constant) or triangle (peaks at
  /// mid-shutter, zero at open and close).
  enum class Curve { Box, Triangle } shutter_curve = Curve::Box;
  /// Keyframed camera-to-world (frames as time); empty = camera_to_world. Evaluated at
  /// each ray's exact time, so camera blur needs no time steps.
  std::vector<TransformKey> keys;
  Interpolation interpolation = Interpolation::Linear;
  bool has_motion() const { return shutter_close > shutter_open; }
};

enum class LightType { Quad, Sphere, Distant, Environment };

/// Radiometric units are documented in docs/scene-format.md: quad and sphere lights emit
/// radiance color*intensity (W m^-2 sr^-1); a distant light gives irradiance
/// color*intensity (W m^-2) on a surface facing it; an environment has radiance
/// color*intensity times its map.
struct LightDesc {
  std::string name;
  LightType type = LightType::Quad;
  Rgb color{1, 1, 1};
  float intensity = 1.0f;
  // quad: corner + edge_u + edge_v, emitting on the side of cross(edge_u, edge_v)
  Vec3 corner{-0.5f, 0, -0.5f}, edge_u{1, 0, 0}, edge_v{0, 0, 1};
  bool two_sided = false;
  // sphere
  Vec3 center{0, 0, 0};
  float radius = 1.0f;
  // distant: direction the light travels; angle = apparent diameter in degrees
  Vec3 direction{0, -1, 0};
  float angle_degrees = 0.5f;
  // environment: empty path = constant colour; otherwise a lat-long EXR (resolved path)
  std::string map;
  float rotation_degrees = 0.0f;  ///< about +y
  std::string location;           ///< JSON pointer of this light ("/lights/3"), for later error messages
};

enum class MaterialType { Diffuse, CoatedDiffuse, Subsurface };

/// A procedural checker in UV space: `scale` squares per UV unit, alternating colours.
struct CheckerDesc {
  float scale = 8;
  Rgb a{0.8f, 0.8f, 0.8f}, b{0.1f, 0.1f, 0.1f};
};

/// How an image texture repeats outside [0, 1] (OpenImageIO's wrap modes). A UDIM texture
/// wraps within its tile grid only as OpenImageIO resolves the tiles.
enum class TextureWrap { Periodic, Clamp, Black, Mirror };

/// A texture given where a colour or number is accepted: an image file read through
/// OpenImageIO (`path` resolved, possibly with a `<UDIM>` token), or a procedural checker.
struct TextureDesc {
  enum class Kind { Image, Checker } kind = Kind::Image;
  std::string path;        ///< resolved image path (Kind::Image)
  std::string colorspace;  ///< OCIO colour space of the texels; empty = by file type
  TextureWrap wrap = TextureWrap::Periodic;
  CheckerDesc checker;   ///< Kind::Checker
  std::string location;  ///< JSON pointer of the texture object, for later errors
  /// A scalar input (bump, roughness, scale): numbers, not colours, so an image without a
  /// `colorspace` is read raw rather than by its file type's default.
  bool data = false;
};

/// A material input: a constant `value`, or a texture (then `value` is what the format
/// documents for it where no texture applies, e.g. the checker's mean colour).
template <class T>
struct Param {
  T value{};
  std::optional<TextureDesc> texture;
  Param() = default;
  Param(T v) : value(v) {}  // a constant (implicit, so that `m.albedo = Rgb(...)` reads well)
};

/// One lobe of a subsurface profile (weights per channel).
struct ProfileLobeDesc {
  LobeKind kind = LobeKind::burley;
  Rgb weight{1, 1, 1};
  Rgb radius{1, 1, 1};  ///< cubic: Rmax; gaussian: standard deviation; burley: mean free path
};

/// The subsurface material's parameters (King et al. 2013 probe sampling). The profile is
/// always a list of lobes: a named profile ("burley") with a `radius` is one lobe of weight 1.
struct SubsurfaceDesc {
  std::vector<ProfileLobeDesc> lobes{ProfileLobeDesc{LobeKind::burley, Rgb(1), Rgb(1, 0.5f, 0.25f)}};
  Param<float> scale{1.0f};  ///< multiplies every lobe's radius
  bool coat = false;         ///< GGX dielectric coat on top
  Param<float> coat_roughness{0.3f};
  BoundaryKind boundary = BoundaryKind::fresnel;
  /// probe_axes, probe_hits, probe_channels, probe_channel_weights, lobe_sampling, mis,
  /// probe_normal_probability. The material's defaults differ from the seed's: p_n from the
  /// curvature (3/4 where a number is asked for), channels by spread and the power heuristic
  /// (ProbeOptions::kMaterialNormalProbability, kMaterialHeuristic, ChannelWeights::spread,
  /// adaptive_normal_probability).
  ProbeOptions options{.heuristic = ProbeOptions::kMaterialHeuristic,
                       .channel_weights = ChannelWeights::spread,
                       .normal_probability = ProbeOptions::kMaterialNormalProbability,
                       .adaptive_normal_probability = true};
  int diffuse_depth = 4;     ///< bounces after which the BSSRDF becomes a diffuse lobe
  float albedo_blur = 0.5f;  ///< albedo = A(xo)^(1-b) A(xi)^b, b in [0, 1]
  std::string set;           ///< subsurface set name; empty = the material's name
  /// `estimator`: disk probes, or the area-sampling reference (validation only), with
  /// `reference_samples` entry points per shading point.
  SubsurfaceEstimator estimator = SubsurfaceEstimator::probe;
  int reference_samples = kDefaultReferenceSamples;

  /// A single-lobe profile of `kind` with per-channel `radius` (the named profiles).
  void set_single(LobeKind kind, Rgb radius) { lobes = {ProfileLobeDesc{kind, Rgb(1), radius}}; }
};

struct MaterialDesc {
  std::string name;
  MaterialType type = MaterialType::Diffuse;
  Param<Rgb> albedo{Rgb(0.8f, 0.8f, 0.8f)};
  // coat (CoatedDiffuse only)
  Param<float> roughness{0.2f};  ///< GGX alpha = roughness^2
  float ior = 1.5f;
  /// Bump: a height texture (first channel) and the displacement in scene units per unit
  /// of height; no texture or a scale of 0 is no bump.
  std::optional<TextureDesc> bump;
  float bump_scale = 0.0f;
  SubsurfaceDesc subsurface;  ///< MaterialType::Subsurface only (with albedo and ior above)
  std::string location;       ///< JSON pointer of this material ("/materials/skin")
};

struct ObjectDesc {
  std::string name;
  std::string mesh;  ///< resolved OBJ path
  Transform object_to_world;
  int material = 0;      ///< index into Shot::materials
  std::string location;  ///< JSON pointer of this object, for later error messages
  /// Keyframed object-to-world (frames as time); empty = object_to_world (static).
  std::vector<TransformKey> keys;
  Interpolation interpolation = Interpolation::Linear;
  /// Time steps across the shutter for transform and deformation blur (>= 2).
  int motion_samples = 2;
  /// `mesh` is a pattern with '#' padding: one OBJ per frame, identical topology,
  /// positions interpolated between frames.
  bool mesh_sequence = false;
  /// Set: `mesh` is a subdivision cage (OBJ with OpenSubdiv tags), tessellated to its limit
  /// surface with these settings (which override the cage's tags).
  std::optional<SubdivSettings> subdiv;
};

struct ColorDesc {
  std::string config;  ///< resolved OCIO config path; empty = $OCIO or the bundled one
  std::string working_space = "lin_rec709";
  std::string display = "sRGB";
  std::string view = "Standard";
};

struct Shot {
  std::string path;  ///< the shot file as given
  RenderSettings render;
  CameraDesc camera;
  std::vector<LightDesc> lights;
  std::vector<MaterialDesc> materials;
  std::vector<ObjectDesc> objects;
  ColorDesc color;
};

/// Parse and validate a shot file. Throws dermis::Error listing every problem found, each
/// with the file and the JSON pointer (or line:col for malformed JSON). Referenced files
/// (meshes, environment maps, OCIO config) must exist. A missing or unreadable shot file is
/// one Error with an empty location. Non-empty `frames` (ascending, e.g. from the command
/// line) replace the shot's frame range before the checks that depend on it: a mesh
/// sequence must have the files those frames need.
Shot load_shot(const std::string& path, const std::vector<int>& frames = {});

/// As load_shot, from text already in memory; `path` names the file in messages and its
/// directory is the base of relative paths (it need not exist).
Shot parse_shot(const std::string& text, const std::string& path, const std::vector<int>& frames = {});

/// The output path of `frame`. Every run of '#' is replaced by the frame zero-padded to the
/// run's length (printf "%0*d": frame -3 with "####" gives "-003"). A pattern without '#'
/// gets ".####" inserted before the extension of its file name ("a.exr" -> "a.0007.exr"),
/// or appended when the name has none, so that frames never overwrite each other.
std::string frame_path(const std::string& pattern, int frame);

}  // namespace dermis

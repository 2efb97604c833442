#pragma once
/// Seams between meshes and how visible they are in a render: the acceptance test of an
/// asset split into several meshes (head, ears, lips) whose subsurface light should blur
/// across the cuts ("easy to blur across meshes to avoid seams": King, Kulla, Conty and
/// Fajardo, "BSSRDF Importance Sampling", SIGGRAPH 2013, when the meshes share a
/// subsurface set).
///
/// A seam is the set of boundary edges (edges of exactly one triangle) of one object that
/// lie on the boundary of another: both ends and the midpoint within a tolerance (relative
/// to the scene's size) of the other object's boundary polyline, so that meshes whose
/// boundaries are diced differently still match where the boundary is straight between
/// vertices.
///
/// Its contrast in a rendered frame is the seam band's departure from a smooth fit of the
/// surface on both sides of it. Every pixel within the fit's outer edge of the seam's visible
/// projection belongs to the side whose object its camera ray hits, lies at signed distance
/// s from the seam (negative on a's side) and to the stretch of seam (a square tile) that its
/// nearest seam point lies in. The seam band is |s| < h with h the larger of `band` and the
/// subsurface profile's reach across a cut projected to pixels (`profile_px`: where a point
/// loses more than a fifth of its scattered light when the probes stop at the cut, so where
/// a split set darkens both sides); the fitted bands are h <= |s| < h + max((reach - 1) band,
/// fit_scale h). Per stretch one fit of both sides by least squares: an intercept per side
/// (a step between the objects' colours) with one slope and one curvature in s shared across
/// the cut, interpolated over the seam band; r_k is the seam band's mean luminance minus the
/// fit there. Shading that curves across the cut, a gradient or a colour step is absorbed by
/// the fit; a dip (or a bright line) centred on the seam is not: two sides darkening toward
/// the cut are a V that no one smooth curve across it follows, and the fitted bands lie
/// beyond most of it.
/// The frame is rendered twice with independent seeds (half the samples each); their mean
/// is the image, and (Y1 - Y2)^2 / 4 is an unbiased estimate of the variance of each pixel's
/// mean luminance whatever the sampler's stratification (a per-sample variance s^2 / n would
/// overstate it for stratified samples). Pixels are independent estimates (filter importance
/// sampling) and r_k is linear in them, so its noise variance is the sum of its squared
/// weights times these. To it is added the stretch's lack of fit: the excess of the scatter
/// of its fitted bands' mean residuals (half-band bins of s) over their noise, a surface that
/// does not follow the fit beside the cut (an ear's fold) being as uncertain at the seam.
/// The stretches are combined by inverse variance: C = sum w_k r_k / sum w_k, w_k = 1 / var
/// r_k, and z = C / sqrt(1 / sum w_k).

#include <cstdint>
#include <string>
#include <vector>

#include "src/core/image.h"
#include "src/core/vec.h"

namespace dermis {

struct RenderScene;

/// One object's triangles in world space (what seams are found on).
struct SeamMesh {
  std::vector<Vec3> positions;
  std::vector<uint32_t> indices;  ///< 3 per triangle
};

/// The shared boundary of objects a < b.
struct Seam {
  uint32_t a = 0, b = 0;
  std::vector<Vec3> segments;  ///< 2 per edge: boundary edges of a lying on b's boundary
  std::vector<Vec3> normals;   ///< 1 per edge: the unit normal of a's triangle on that edge
  double length = 0;           ///< scene units
};

/// Boundary edges shared by different objects, one Seam per pair of objects (ordered by
/// a, then b). `tolerance` is absolute (scene units); positions equal to the bit within
/// one mesh are welded first, so that meshes exported with split vertices have no inner
/// boundaries.
std::vector<Seam> find_seams(const std::vector<SeamMesh>& meshes, double tolerance);

/// The diagonal of the bounding box of every mesh's positions.
double scene_diagonal(const std::vector<SeamMesh>& meshes);

/// The objects of a render scene in world space at shutter time `time` (instances placed
/// by their interpolated motion, deforming meshes between their time steps).
std::vector<SeamMesh> seam_meshes(const RenderScene& scene, float time = 0.5f);

struct Material;

/// How far from a straight cut a material's subsurface profile reaches across it: the
/// distance x (scene units) beyond which less than `fraction` of the luminance-weighted
/// profile lies on the other side of a line at x (what a point at x loses when the probes
/// stop at the cut); 0 for a surface material.
double profile_cut_reach(const Material& material, double fraction = 0.2);

/// The larger of two such reaches projected to pixels at the seam (the median over the
/// seam's edges in the frame, across the view ray, without foreshortening); 0 when none.
float seam_profile_pixels(const RenderScene& scene, const Seam& seam, double reach_a, double reach_b, int width,
                          int height);

struct SeamContrastOptions {
  float band = 2.0f;        ///< least seam band half-width in pixels
  float profile_px = 0;     ///< the subsurface profile's reach at the seam in pixels (seam_profile_pixels)
  float reach = 4.0f;       ///< the fitted bands span at least (reach - 1) bands beyond the seam band
  float fit_scale = 1.5f;   ///< ... and at least fit_scale times the seam band's half-width
  float chunk = 8.0f;       ///< least length of the stretches of seam fitted on their own, in bands
};

/// How a seam shows in one frame.
struct SeamContrast {
  int visible_points = 0;   ///< seam sample points (every half pixel or less) in the frame and unoccluded
  double visible_px = 0;    ///< their projected length in pixels
  int pixels[2][2] = {};    ///< [side a/b][seam band / fitted bands] pixel counts (counted stretches)
  int chunks = 0;           ///< stretches of seam with both sides fitted
  double contrast = 0;      ///< C (luminance, scene-linear)
  double std_error = 0;     ///< sqrt(var C)
  double reference = 0;     ///< the fits' mean luminance over the seam band (the surface without the seam)
  double relative = 0;      ///< C / reference
  double z = 0;             ///< C / std_error (0 when not measurable)
  double misfit = 0;        ///< RMS lack of fit of the joint fit beyond noise (luminance)
  float band_px = 0;        ///< the seam band's half-width used (pixels)
  float outer_px = 0;       ///< the fitted bands' outer edge (pixels)
  bool measurable = false;  ///< every band has at least kMinPixels pixels
  static constexpr int kMinPixels = 8;
  static constexpr int kMinFitPixels = 12;  ///< per side of a stretch, for the fit's coefficients
};

/// Which object each pixel's centre sees (a pinhole ray at mid-shutter), -1 for none.
std::vector<int> object_id_map(const RenderScene& scene, int width, int height);

/// The raster points (pixels, y down) sampling the visible part of the seam: inside the
/// frame, unoccluded from the camera (pinhole at mid-shutter), and where the surface at the
/// seam faces the camera by at least `min_cos` (cosine of the angle between the view ray
/// and the normal): near a silhouette the shading changes quickly across a few pixels, so
/// bands there measure the surface's curvature rather than the seam.
std::vector<Vec2> visible_seam_points(const RenderScene& scene, const Seam& seam, int width, int height,
                                      float min_cos = 0.3f);

/// The contrast of a seam from its visible points, the object id map and two independent
/// renders of the frame (R, G, B first).
SeamContrast seam_contrast(const Seam& seam, const std::vector<Vec2>& points, const std::vector<int>& ids,
                           const Image& first, const Image& second, const SeamContrastOptions& options = {});

/// Paints every point of `points` (and the pixels within `radius` of it) in `colour`, in
/// place, on the R, G, B (and A = 1) channels of `image`.
void paint_points(Image& image, const std::vector<Vec2>& points, Rgb colour, float radius = 0.75f);

}  // namespace dermis

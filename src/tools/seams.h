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
/// surface next to it. Every pixel within `reach` bands of the seam's visible projection
/// belongs to the side X whose object its camera ray hits, lies at distance d from the seam
/// and to the stretch of seam (a tile of `chunk` bands) that its nearest seam point lies in.
/// Per stretch and side, a quadratic in d is fitted by least squares to the pixels at
/// band <= d < reach band, and extrapolated over the seam band (d < band): the side's
/// residual r_X is the seam band's mean luminance minus the fit there. A step between the
/// objects' colours, a gradient, shading that curves across the cut or has a kink at it
/// (a crest, a groove, a crease the cut follows) is absorbed by the fits; a line at the seam
/// narrower than the fitted bands (light lost or gained at the cut) is not.
/// The frame is rendered twice with independent seeds (half the samples each); their mean
/// is the image, and (Y1 - Y2)^2 / 4 is an unbiased estimate of the variance of each pixel's
/// mean luminance whatever the sampler's stratification (a per-sample variance s^2 / n would
/// overstate it for stratified samples). Pixels are independent estimates (filter importance
/// sampling) and r_X is linear in them, so its noise variance is the sum of its squared
/// weights times these. To it is added the fit's lack of fit: the excess of the scatter of
/// the fitted bands' mean residuals (half-band bins) over their noise, a surface that does
/// not follow a quadratic beside the cut (an ear's fold) being as uncertain at the seam.
/// The two sides are combined by inverse variance: C = w_a r_a + w_b r_b, and
/// z = C / sqrt(var C).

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

struct SeamContrastOptions {
  float band = 2.0f;   ///< seam band half-width in pixels; the fitted bands lie at 1..`reach` band
  float reach = 6.0f;  ///< outer edge of the fitted bands, in bands (at least 3)
  float chunk = 8.0f;  ///< length of the stretches of seam fitted on their own, in bands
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
  double misfit[2] = {};    ///< per side: RMS lack of fit of the quadratics beyond noise (luminance)
  bool measurable = false;  ///< every band has at least kMinPixels pixels
  static constexpr int kMinPixels = 8;
  static constexpr int kMinFitPixels = 12;  ///< per side of a stretch, for its 3 coefficients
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

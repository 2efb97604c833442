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
/// Its contrast in a rendered frame compares bands of pixels along the seam's visible
/// projection. For each side X (the pixels whose camera ray hits object X) let S0_X be
/// the mean luminance of X's pixels within `band` pixels of the seam and S1_X the mean
/// of X's pixels between 2 band and 4 band: contrast C = ((S0_a - S1_a) + (S0_b - S1_b)) / 2,
/// the excess of the seam band over the bands parallel to it. A smooth image (constant or
/// linear across the seam, or a step between the two objects' colours) gives C = 0 up to
/// its curvature; a seam that darkens or brightens the surface near the cut does not.
/// The frame is rendered twice with independent seeds (half the samples each); their mean
/// is the image, and (Y1 - Y2)^2 / 4 is an unbiased estimate of the variance of each pixel's
/// mean luminance whatever the sampler's stratification (a per-sample variance s^2 / n would
/// overstate it for stratified samples). Pixels are independent estimates (filter importance
/// sampling), so var C is the sum of these over the band sizes squared, and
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
  float band = 2.0f;  ///< seam band half-width in pixels; the reference bands lie at 2..4 band
};

/// How a seam shows in one frame.
struct SeamContrast {
  int visible_points = 0;   ///< seam sample points (every half pixel or less) in the frame and unoccluded
  double visible_px = 0;    ///< their projected length in pixels
  int pixels[2][2] = {};    ///< [side a/b][seam band / reference band] pixel counts
  double contrast = 0;      ///< C (luminance, scene-linear)
  double std_error = 0;     ///< sqrt(var C)
  double reference = 0;     ///< mean luminance of the two reference bands
  double relative = 0;      ///< C / reference
  double z = 0;             ///< C / std_error (0 when not measurable)
  bool measurable = false;  ///< every band has at least kMinPixels pixels
  static constexpr int kMinPixels = 8;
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

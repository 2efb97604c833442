#pragma once
/// Limits of the shot format beyond the ranges each key documents: what the renderer can
/// represent (single-precision geometry traced by Embree, frame times in float) and bounds
/// on the input that keep the loader's time and memory linear in the file's size. Values
/// past a limit are refused with an error at their JSON pointer (docs/scene-format.md,
/// "Limits").

#include <cstddef>

namespace dermis::limits {

/// Largest |coordinate| of a position and largest length or distance, in scene units.
/// Embree asserts on rays whose origin or direction exceeds 1.844e18 (FLT_LARGE), and the
/// squared length of a difference of two positions must stay finite in float (3.4e38):
/// 1e12 leaves a factor of 10^6 for both (lens offsets, probe segments, light samples).
inline constexpr double kMaxCoordinate = 1e12;
/// Smallest positive length (light sizes, lens radius, focus distance, subsurface radii)
/// and smallest |scale| factor: squares of lengths stay normal floats (>= 1.2e-38) and the
/// profile densities (~ 1 / r^2) stay finite.
inline constexpr double kMinLength = 1e-12;
/// Largest scale factor of a transform (a column of its 3x3 part).
inline constexpr double kMaxScale = 1e12;
/// Largest |frame number| (render frames, key frames): frame times are floats, which keep
/// a resolution of 1/128 frame for shutter times only below 131072.
inline constexpr int kMaxFrame = 100000;
/// Largest emitted radiance (or a distant light's irradiance) per channel, colour times
/// intensity times 2^exposure: path weights multiply it and must stay finite in float.
inline constexpr double kMaxRadiance = 1e20;
/// Largest |angle| in degrees of a rotation: beyond it a float angle is no longer
/// resolved to 0.01 degree.
inline constexpr double kMaxDegrees = 1e5;
/// Narrowest vertical field of view in degrees: below it neighbouring pixels get the same
/// single-precision ray direction.
inline constexpr double kMinFovDegrees = 1e-3;
/// Largest path depth (render.max_depth, rr_depth, a subsurface diffuse_depth).
inline constexpr int kMaxDepth = 1024;
/// Largest checker frequency in squares per UV unit.
inline constexpr double kMaxCheckerScale = 1e6;

/// Deepest nesting of JSON arrays and objects (a valid shot nests 7 deep): deeper text is
/// refused before it is parsed, so neither the parser's stack nor the pointer bookkeeping
/// grows with it.
inline constexpr int kMaxJsonDepth = 64;
/// Most members of one JSON object (a materials map, a light's keys): the parser keeps
/// objects in file order and inserts a member in time linear in the object's size, so an
/// object of n members costs n^2 / 2 comparisons.
inline constexpr int kMaxObjectMembers = 1024;
/// Longest JSON string in bytes (names, paths: PATH_MAX is 4096 on Linux).
inline constexpr size_t kMaxStringBytes = 4096;
/// Largest shot file in bytes (meshes and images are separate files).
inline constexpr size_t kMaxShotBytes = size_t(64) << 20;

}  // namespace dermis::limits

#pragma once
/// Checks, while a frame's scene is built, of what only the loaded geometry can tell:
/// that every object stays inside the coordinates Dermis traces (src/scene/limits.h) and
/// that every subsurface profile is long enough for single-precision probes where its
/// objects are. Each failure is a dermis::Error at the shot's JSON pointer naming the
/// object or material, before anything is rendered.

#include <cstdint>

#include "geometry/accel.h"
#include "shading/material/material.h"
#include "src/scene/shot.h"

namespace dermis {

/// Largest distance from the world origin that object `id` of `accel` reaches at any of
/// its time steps (instances through their TRS steps; a bound that also holds between
/// steps, since rotation keeps distances and translation and scale are interpolated).
double object_reach(const Accel& accel, uint32_t id);

/// Throws when the object reaches beyond limits::kMaxCoordinate (or is not finite).
void check_object_reach(const Shot& shot, const ObjectDesc& o, double reach);

/// Throws when the shortest lobe of an active channel of `m`'s profile spans fewer than
/// kMinProbeUlps float steps of the coordinates at distance `reach` from the origin:
/// probes shorter than that land on the entry point's own rounding grid and miss the
/// surface (the render would silently lose the subsurface light). A painted scale is
/// only known per shading point and is not checked here.
void check_probe_resolution(const Shot& shot, const ObjectDesc& o, const MaterialDesc& desc, const Material& m,
                            double reach);

/// Float steps a profile's shortest lobe must span: at 128 steps (scale 1e-5 on a unit
/// sphere) renders match the diffuse limit; at 16 they lose a few per cent of the light.
inline constexpr double kMinProbeUlps = 128;

}  // namespace dermis

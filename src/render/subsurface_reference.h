#pragma once
/// The area-sampling reference estimator of the subsurface integral
/// (shading/bssrdf/reference.h has the estimator and its density), as a second way of
/// producing the probe hits of a shading point: the integrator's shading of the hits
/// (boundary terms, albedo blend, bump, next-event estimation, continuation) is the same
/// code for both estimators, so that the two differ only in how the entry points are
/// found and weighted. A validation tool: `subsurface.estimator: "reference"`.

#include <vector>

#include "shading/bssrdf/probe.h"
#include "src/render/sampler_dims.h"
#include "src/render/subsurface_hits.h"

namespace dermis {

/// Replaces `hits` by N = c.m.subsurface.reference_samples entry points drawn over the
/// triangles of xo's subsurface set that come within Rmax of xo at xo's time (an Embree
/// point query, Accel::set_triangles_near) with the density p of shading/bssrdf/reference.h,
/// each weighted A(xo, xi) R(|xo - xi|) / (N p(xi)); points outside the Rmax sphere are
/// dropped (their integrand is 0). Sample k uses the probe dimension's pair (k = 0) or its
/// k-th extra pair (x the triangle, y the strategy on a triangle touching xo) and its
/// (N + k)-th extra pair for the point on the triangle.
void sample_reference_hits(const ProbeContext& c, BounceSampler& bs, std::vector<ProbeHit>& hits);

/// The negative control's factor r / r_disk for a probe hit at xi found by `seg` (see
/// SubsurfaceParams::TestSwitches::radial_disk_weight); 0 for a probe through xo itself.
float radial_disk_factor(Vec3 xo, Vec3 xi, const ProbeSegment& seg);

}  // namespace dermis

#pragma once
// An Embree instance moving rigidly through TRS steps, for geometry/accel.cpp and the
// ray-rate benchmark's bare Embree scene (the same motion in both).
#include <embree3/rtcore.h>

#include <vector>

#include "src/core/animation.h"

namespace dermis {
/// A committed instance of `child` on `device` moving through the TRS `steps` (one Embree
/// time step each, quaternion motion: Embree interpolates the rotation by slerp, as
/// interpolate_steps does).
RTCGeometry make_embree_instance(RTCDevice device, RTCScene child, const std::vector<Trs>& steps);
}  // namespace dermis

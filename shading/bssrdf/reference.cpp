// Triangle weights of the area-sampling reference estimator (see reference.h).
#include "shading/bssrdf/reference.h"

#include <algorithm>
#include <cmath>

namespace dermis {

float reference_triangle_weight(const RgbProfile& profile, float distance) {
  float g = 0;
  for (int c = 0; c < 3; ++c) {
    if (!profile.active(c)) continue;
    const ChannelProfile& ch = profile.channels[c];
    float smallest = ch.rmax();
    for (const WeightedLobe& l : ch.lobes) smallest = std::min(smallest, l.lobe.rmax());
    g += ch.eval(std::max(distance, kReferenceNearClamp * smallest));
  }
  return std::isfinite(g) ? g : 0.0f;
}

}  // namespace dermis

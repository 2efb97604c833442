// Triangle weights of the area-sampling reference estimator (see reference.h).
#include "shading/bssrdf/reference.h"

#include <algorithm>
#include <cmath>

namespace dermis {

ReferenceTriangleWeight::ReferenceTriangleWeight(const RgbProfile& profile) {
  float clamp[3] = {0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    const ChannelProfile& ch = profile.channels[c];
    float smallest = ch.rmax();
    for (const WeightedLobe& l : ch.lobes) smallest = std::min(smallest, l.lobe.rmax());
    clamp[c] = kReferenceNearClamp * smallest;
  }
  delta_ = profile.rmax() / kBins;
  for (int k = 0; k < kBins; ++k) {
    float g = 0;
    for (int c = 0; c < 3; ++c)
      if (profile.active(c)) g += profile.channels[c].eval(std::max(float(k) * delta_, clamp[c]));
    table_[k] = std::isfinite(g) ? g : 0.0f;
  }
}

float ReferenceTriangleWeight::operator()(float distance) const {
  if (!(delta_ > 0) || !(distance >= 0)) return 0;
  float k = std::floor(distance / delta_);
  // why: a distance of exactly Rmax (a triangle touching the sphere) belongs to the last bin.
  if (k >= kBins) return distance <= delta_ * kBins ? table_[kBins - 1] : 0.0f;
  return table_[int(k)];
}

}  // namespace dermis

// Light selection for next-event estimation: uniform, by power, and by a light BVH
// (Conty Estevez and Kulla 2018).
#include "src/render/light_sampler.h"

#include <algorithm>

#include "src/core/sampling.h"

namespace dermis {

bool nee_light(const std::vector<Light>& lights, size_t i, bool constant_environment) {
  if (!lights[i].is_constant_environment() || constant_environment) return true;
  for (size_t j = 0; j < lights.size(); ++j)
    if (j != i) return false;  // another light exists: the environment is left to BSDF sampling
  return true;
}

const char* light_sampling_name(LightSampling type) {
  switch (type) {
    case LightSampling::Uniform:
      return "uniform";
    case LightSampling::Power:
      return "power";
    case LightSampling::Bvh:
      return "bvh";
  }
  return "?";
}

namespace {

class UniformSampler final : public LightSampler {
 public:
  UniformSampler(const std::vector<Light>& lights, bool env) : nee_(lights.size(), false) {
    for (size_t i = 0; i < lights.size(); ++i)
      if (nee_light(lights, i, env)) {
        ids_.push_back(int(i));
        nee_[i] = true;
      }
  }
  std::optional<LightPick> sample(Vec3, Vec3, float u) const override {
    if (ids_.empty()) return std::nullopt;
    int n = int(ids_.size());
    return LightPick{ids_[size_t(std::min(int(u * float(n)), n - 1))], 1.0f / float(n)};
  }
  float pmf(Vec3, Vec3, int light) const override {
    return light >= 0 && size_t(light) < nee_.size() && nee_[size_t(light)] ? 1.0f / float(ids_.size()) : 0.0f;
  }
  LightSampling type() const override { return LightSampling::Uniform; }

 private:
  std::vector<int> ids_;
  std::vector<bool> nee_;
};

class PowerSampler final : public LightSampler {
 public:
  PowerSampler(const std::vector<Light>& lights, float radius, bool env) : cell_(lights.size(), -1) {
    std::vector<float> w;
    for (size_t i = 0; i < lights.size(); ++i) {
      if (!nee_light(lights, i, env)) continue;
      float p = lights[i].power(radius);
      if (!(p > 0) || !std::isfinite(p)) continue;
      cell_[i] = int(ids_.size());
      ids_.push_back(int(i));
      w.push_back(p);
    }
    if (!w.empty()) dist_ = Distribution1D(std::move(w));
  }
  std::optional<LightPick> sample(Vec3, Vec3, float u) const override {
    if (ids_.empty()) return std::nullopt;
    float pmf_cdf;
    int c = dist_.sample_discrete(u, pmf_cdf);
    // why: the same expression as pmf(), so that both MIS strategies see equal numbers.
    float pmf = dist_.pmf(c);
    if (!(pmf > 0)) return std::nullopt;
    return LightPick{ids_[size_t(c)], pmf};
  }
  float pmf(Vec3, Vec3, int light) const override {
    if (light < 0 || size_t(light) >= cell_.size() || cell_[size_t(light)] < 0) return 0;
    return dist_.pmf(cell_[size_t(light)]);
  }
  LightSampling type() const override { return LightSampling::Power; }

 private:
  std::vector<int> ids_;
  std::vector<int> cell_;  // light -> cell of dist_ (-1: never chosen)
  Distribution1D dist_;
};

class BvhSampler final : public LightSampler {
 public:
  BvhSampler(const std::vector<Light>& lights, bool env) : in_tree_(lights.size(), false) {
    std::vector<LightBounds> bounds;
    std::vector<int> ids;
    for (size_t i = 0; i < lights.size(); ++i) {
      if (!nee_light(lights, i, env)) continue;
      if (lights[i].is_area()) {
        bounds.push_back(lights[i].bounds());
        ids.push_back(int(i));
        in_tree_[i] = true;
      } else {
        infinite_.push_back(lights[i].irradiance_bound());
        infinite_ids_.push_back(int(i));
      }
    }
    tree_ = LightBvh(bounds, ids);
  }

  std::optional<LightPick> sample(Vec3 p, Vec3 n, float u) const override {
    if (infinite_.empty()) return tree_.sample(p, n, u);  // the tree alone: no cut to weigh
    // First among the lights at infinity and the tree, by their estimates at (p, n).
    float w_tree = tree_.tree_importance(p, n);
    float total = w_tree;
    for (const IrradianceBound& b : infinite_) total += b(n);
    if (!(total > 0)) return std::nullopt;
    float x = u * total;
    int last = -1;  // last light at infinity with a positive weight
    for (size_t i = 0; i < infinite_.size(); ++i) {
      float w = infinite_[i](n);
      if (!(w > 0)) continue;
      if (x < w) return LightPick{infinite_ids_[i], w / total};
      x -= w;
      last = int(i);
    }
    if (!(w_tree > 0)) {
      // Rounding carried u past the last positive weight.
      if (last < 0) return std::nullopt;
      return LightPick{infinite_ids_[size_t(last)], infinite_[size_t(last)](n) / total};
    }
    auto pick = tree_.sample(p, n, std::clamp(x / w_tree, 0.0f, kOneMinusEpsilon));
    if (!pick) return std::nullopt;
    pick->pmf *= w_tree / total;
    return pick;
  }

  float pmf(Vec3 p, Vec3 n, int light) const override {
    if (light < 0 || size_t(light) >= in_tree_.size()) return 0;
    if (infinite_.empty()) return tree_.pmf(p, n, light);
    float w_tree = tree_.tree_importance(p, n);
    float total = w_tree, w_light = 0;
    for (size_t i = 0; i < infinite_.size(); ++i) {
      float w = infinite_[i](n);
      total += w;
      if (infinite_ids_[i] == light) w_light = w;
    }
    if (!(total > 0)) return 0;
    if (in_tree_[size_t(light)]) return w_tree / total * tree_.pmf(p, n, light);
    return w_light / total;
  }

  LightSampling type() const override { return LightSampling::Bvh; }

 private:
  std::vector<bool> in_tree_;
  std::vector<IrradianceBound> infinite_;  // of the sampled lights at infinity
  std::vector<int> infinite_ids_;
  LightBvh tree_;
};

}  // namespace

std::unique_ptr<LightSampler> make_light_sampler(LightSampling type, const std::vector<Light>& lights,
                                                 float scene_radius, bool constant_environment) {
  switch (type) {
    case LightSampling::Uniform:
      return std::make_unique<UniformSampler>(lights, constant_environment);
    case LightSampling::Power:
      return std::make_unique<PowerSampler>(lights, scene_radius, constant_environment);
    case LightSampling::Bvh:
      break;
  }
  return std::make_unique<BvhSampler>(lights, constant_environment);
}

}  // namespace dermis

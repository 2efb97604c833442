// render.light_sampler: each name parses to its sampler, the default is the light BVH,
// and a wrong value is an error at its pointer listing the valid names.
#include <gtest/gtest.h>

#include "tests/scene/shot_test_util.h"

namespace dermis {
namespace {

std::string with_sampler(const std::string& value) {
  return R"({"version": 1, "render": {"light_sampler": )" + value + "}}";
}

TEST(LightSamplerKey, EachNameParsesAndBvhIsTheDefault) {
  EXPECT_EQ(test::parse(R"({"version": 1})").render.light_sampler, LightSampling::Bvh);
  EXPECT_EQ(test::parse(with_sampler(R"("uniform")")).render.light_sampler, LightSampling::Uniform);
  EXPECT_EQ(test::parse(with_sampler(R"("power")")).render.light_sampler, LightSampling::Power);
  EXPECT_EQ(test::parse(with_sampler(R"("bvh")")).render.light_sampler, LightSampling::Bvh);
}

TEST(LightSamplerKey, BadValuesAreErrorsAtTheirPointer) {
  test::expect_error(with_sampler(R"("bhv")"), "/render/light_sampler",
                     "unknown light sampler \"bhv\" (valid: uniform, power, bvh); did you mean \"bvh\"?");
  test::expect_error(with_sampler("2"), "/render/light_sampler", "expected a string");
}

}  // namespace
}  // namespace dermis

#include <gtest/gtest.h>

#include "tests/scene/shot_test_util.h"

namespace dermis {
namespace {

std::string with_material(const std::string& material_json) {
  return R"({"version": 1, "render": {"aovs": ["sss"]}, "materials": {"skin": )" + material_json +
         R"(}, "objects": [{"mesh": "meshes/sphere.obj", "material": "skin"}]})";
}

TEST(SubsurfaceKeys, DefaultsAndEveryKey) {
  Shot d = test::parse(with_material(R"({"type": "subsurface"})"));
  const MaterialDesc& m0 = d.materials[0];
  EXPECT_EQ(m0.type, MaterialType::Subsurface);
  EXPECT_FLOAT_EQ(m0.ior, 1.4f);
  ASSERT_EQ(m0.subsurface.lobes.size(), 1u);
  EXPECT_EQ(m0.subsurface.lobes[0].kind, LobeKind::burley);
  EXPECT_EQ(m0.subsurface.lobes[0].radius, Rgb(1, 0.5f, 0.25f));
  EXPECT_EQ(m0.subsurface.options.axes, ProbeAxes::mis);
  EXPECT_EQ(m0.subsurface.options.hits, ProbeHits::all);
  EXPECT_EQ(m0.subsurface.options.lobes, LobeSampling::mis);
  EXPECT_FLOAT_EQ(m0.subsurface.albedo_blur, 0.5f);
  EXPECT_FALSE(m0.subsurface.coat);
  EXPECT_EQ(d.render.aovs, std::vector<std::string>{"sss"});
  EXPECT_FLOAT_EQ(m0.subsurface.options.normal_probability, 0.75f);
  EXPECT_TRUE(m0.subsurface.options.adaptive_normal_probability);  // the default: "auto"
  EXPECT_FLOAT_EQ(ProbeOptions::kSeedNormalProbability, 0.5f);  // King et al.'s u 1/4, v 1/4, n 1/2
  Shot pn = test::parse(with_material(R"({"type": "subsurface", "probe_normal_probability": 0.5})"));
  EXPECT_FLOAT_EQ(pn.materials[0].subsurface.options.normal_probability, 0.5f);
  EXPECT_FALSE(pn.materials[0].subsurface.options.adaptive_normal_probability);
  Shot pa = test::parse(with_material(R"({"type": "subsurface", "probe_normal_probability": "auto"})"));
  EXPECT_TRUE(pa.materials[0].subsurface.options.adaptive_normal_probability);
  Shot sp = test::parse(with_material(R"({"type": "subsurface", "probe_axes": "split"})"));
  EXPECT_EQ(sp.materials[0].subsurface.options.axes, ProbeAxes::split);
  EXPECT_EQ(sp.materials[0].subsurface.options.channels, ProbeChannels::mis);
  Shot ch = test::parse(with_material(R"({"type": "subsurface", "probe_channels": "each"})"));
  EXPECT_EQ(ch.materials[0].subsurface.options.channels, ProbeChannels::each);
  EXPECT_EQ(sp.materials[0].subsurface.options.channel_weights, ChannelWeights::spread);  // the default
  Shot cw = test::parse(with_material(R"({"type": "subsurface", "probe_channel_weights": "uniform"})"));
  EXPECT_EQ(cw.materials[0].subsurface.options.channel_weights, ChannelWeights::uniform);
  Shot named = test::parse(with_material(R"({"type": "subsurface", "profile": "gaussian", "radius": [1, 0.4, 0.2]})"));
  ASSERT_EQ(named.materials[0].subsurface.lobes.size(), 1u);
  EXPECT_EQ(named.materials[0].subsurface.lobes[0].kind, LobeKind::gaussian);
  EXPECT_FLOAT_EQ(named.materials[0].subsurface.lobes[0].radius.b, 0.2f);

  Shot s = test::parse(with_material(R"({"type": "subsurface", "albedo": [0.8, 0.5, 0.4], "albedo_blur": 0.25,
      "scale": 0.1, "ior": 1.33, "coat": {"roughness": 0.4}, "boundary": "lambert", "probe_axes": "normal",
      "probe_hits": "one", "lobe_sampling": "widest", "mis": "power", "diffuse_depth": 2, "sss_set": "head",
      "profile": [{"type": "gaussian", "weight": [0.2, 0.3, 0.4], "radius": 0.01},
                  {"type": "burley", "radius": [1, 0.5, 0.2]}]})"));
  const MaterialDesc& m = s.materials[0];
  const SubsurfaceDesc& ss = m.subsurface;
  EXPECT_FLOAT_EQ(m.albedo.value.g, 0.5f);
  EXPECT_FLOAT_EQ(ss.albedo_blur, 0.25f);
  EXPECT_FLOAT_EQ(ss.scale.value, 0.1f);
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_TRUE(ss.coat);
  EXPECT_FLOAT_EQ(ss.coat_roughness.value, 0.4f);
  EXPECT_EQ(ss.boundary, BoundaryKind::lambert);
  EXPECT_EQ(ss.options.axes, ProbeAxes::normal);
  EXPECT_EQ(ss.options.hits, ProbeHits::one);
  EXPECT_EQ(ss.options.lobes, LobeSampling::widest);
  EXPECT_EQ(ss.options.heuristic, MisHeuristic::power);
  EXPECT_EQ(ss.diffuse_depth, 2);
  EXPECT_EQ(ss.set, "head");
  ASSERT_EQ(ss.lobes.size(), 2u);
  EXPECT_EQ(ss.lobes[0].kind, LobeKind::gaussian);
  EXPECT_FLOAT_EQ(ss.lobes[0].weight.b, 0.4f);
  EXPECT_FLOAT_EQ(ss.lobes[0].radius.r, 0.01f);
  EXPECT_EQ(ss.lobes[1].kind, LobeKind::burley);
}

TEST(SubsurfaceKeys, ReferenceEstimator) {
  Shot d = test::parse(with_material(R"({"type": "subsurface"})"));
  EXPECT_EQ(d.materials[0].subsurface.estimator, SubsurfaceEstimator::probe);
  EXPECT_EQ(d.materials[0].subsurface.reference_samples, kDefaultReferenceSamples);
  Shot r = test::parse(with_material(R"({"type": "subsurface", "estimator": "reference", "reference_samples": 64})"));
  EXPECT_EQ(r.materials[0].subsurface.estimator, SubsurfaceEstimator::reference);
  EXPECT_EQ(r.materials[0].subsurface.reference_samples, 64);
  test::expect_error(with_material(R"({"type": "subsurface", "estimator": "brute"})"), "/materials/skin/estimator",
                     "reference");
  test::expect_error(with_material(R"({"type": "subsurface", "reference_samples": 0})"),
                     "/materials/skin/reference_samples", "[1, 65536]");
  // The negative control of the reference tests is not part of the format.
  test::expect_error(with_material(R"({"type": "subsurface", "radial_disk_weight": true})"),
                     "/materials/skin/radial_disk_weight", "unknown key");
}

TEST(SubsurfaceKeys, Errors) {
  test::expect_error(with_material(R"({"type": "subsurface", "radius": [1, 0, 1]})"), "/materials/skin/radius/1",
                     "> 0");
  test::expect_error(with_material(R"({"type": "subsurface", "profile": "dipole"})"), "/materials/skin/profile",
                     "burley");
  test::expect_error(with_material(R"({"type": "subsurface", "probe_axes": "uvn"})"), "/materials/skin/probe_axes",
                     "mis");
  test::expect_error(with_material(R"({"type": "subsurface", "probe_normal_probability": "often"})"),
                     "/materials/skin/probe_normal_probability", "auto");
  test::expect_error(with_material(R"({"type": "subsurface", "probe_channels": "hero"})"),
                     "/materials/skin/probe_channels", "each");
  test::expect_error(with_material(R"({"type": "subsurface", "probe_channel_weights": "albedo"})"),
                     "/materials/skin/probe_channel_weights", "spread");
  test::expect_error(with_material(R"({"type": "subsurface", "roughness": 0.3})"), "/materials/skin/roughness",
                     "unknown key");
  test::expect_error(with_material(R"({"type": "subsurface", "profile": [{"type": "cubic"}]})"),
                     "/materials/skin/profile/0", "radius");
  test::expect_error(with_material(R"({"type": "subsurface", "coat": {"ior": 1.5}})"), "/materials/skin/coat/ior",
                     "unknown key");
  // A list of lobes carries its own radii: a top-level radius beside it would be ignored.
  test::expect_error(
      with_material(R"({"type": "subsurface", "radius": 1, "profile": [{"type": "cubic", "radius": 1}]})"),
      "/materials/skin/radius", "each lobe");
  test::expect_error(with_material(R"({"type": "subsurface", "albedo_blur": 1.5})"), "/materials/skin/albedo_blur",
                     "[0, 1]");
  test::expect_error(with_material(R"({"type": "subsurface", "probe_normal_probability": 1})"),
                     "/materials/skin/probe_normal_probability", "(0, 1)");
  test::expect_error(with_material(R"({"type": "subsurface", "probe_normal_probability": 0})"),
                     "/materials/skin/probe_normal_probability", "(0, 1)");
}

}  // namespace
}  // namespace dermis

namespace dermis {
namespace {

TEST(CheckerAlbedo, ParsesAndRejectsBadColours) {
  Shot s = test::parse(R"({"version": 1, "materials": {"c": {"albedo": {"checker": {"scale": 4,
      "colors": [[1, 0, 0], 0.2]}}}}, "objects": [{"mesh": "meshes/sphere.obj", "material": "c"}]})");
  ASSERT_TRUE(s.materials[0].albedo.texture);
  ASSERT_EQ(s.materials[0].albedo.texture->kind, TextureDesc::Kind::Checker);
  const CheckerDesc& c = s.materials[0].albedo.texture->checker;
  EXPECT_FLOAT_EQ(c.scale, 4);
  EXPECT_EQ(c.a, Rgb(1, 0, 0));
  EXPECT_EQ(c.b, Rgb(0.2f));
  EXPECT_EQ(s.materials[0].albedo.value, Rgb(0.6f, 0.1f, 0.1f));
  test::expect_error(R"({"version": 1, "materials": {"c": {"albedo": {"checker": {"colors": [[2, 0, 0], 0.2]}}}}})",
                     "/materials/c/albedo/checker/colors/0/0", "[0, 1]");
  auto e = test::errors_of(R"({"version": 1, "materials": {"c": {"albedo": {"checkers": {}}}}})");
  ASSERT_EQ(e.size(), 2u);  // the missing key, then (in file order) the unknown one
  EXPECT_EQ(e[0].location, "/materials/c/albedo");
  EXPECT_EQ(e[1].location, "/materials/c/albedo/checkers");
  EXPECT_NE(e[1].message.find("checker"), std::string::npos);
}

}  // namespace
}  // namespace dermis

// Against an independent Catmull-Clark implementation: Embree's native subdivision
// geometry (RTC_GEOMETRY_TYPE_SUBDIVISION, its own feature-adaptive limit evaluation with
// edge and vertex creases, tessellated at rate 64). Rays hit both surfaces; the distances
// must agree within a tolerance that shrinks as our level rises (our chords are the error).
#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "geometry/accel.h"
#include "geometry/subdiv/tessellator.h"
#include "src/core/sampler.h"
#include "src/core/sampling.h"
#include "tests/subdiv/test_cages.h"

namespace dermis {
namespace {

/// The cage as an Embree subdivision surface in its own scene.
class EmbreeSubdiv {
 public:
  EmbreeSubdiv(const Cage& c, BoundaryInterpolation boundary) {
    device_ = rtcNewDevice(nullptr);
    scene_ = rtcNewScene(device_);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_SUBDIVISION);
    copy(g, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT3, c.positions.data(), sizeof(Vec3), c.positions.size());
    copy(g, RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT, c.face_vertex_indices.data(), 4, c.face_vertex_indices.size());
    copy(g, RTC_BUFFER_TYPE_FACE, RTC_FORMAT_UINT, c.face_vertex_counts.data(), 4, c.face_vertex_counts.size());
    std::vector<uint32_t> crease_pairs, corner_ids, holes;
    std::vector<float> crease_w, corner_w;
    // why: Embree takes +inf for an infinitely sharp crease where OpenSubdiv takes >= 10.
    auto weight = [](float s) { return s >= 10 ? std::numeric_limits<float>::infinity() : s; };
    for (const Crease& k : c.creases) {
      crease_pairs.insert(crease_pairs.end(), {k.v0, k.v1});
      crease_w.push_back(weight(k.sharpness));
    }
    for (const Corner& k : c.corners) {
      corner_ids.push_back(k.vertex);
      corner_w.push_back(weight(k.sharpness));
    }
    for (const Hole& h : c.holes) holes.push_back(h.face);
    if (!crease_w.empty()) {
      copy(g, RTC_BUFFER_TYPE_EDGE_CREASE_INDEX, RTC_FORMAT_UINT2, crease_pairs.data(), 8, crease_w.size());
      copy(g, RTC_BUFFER_TYPE_EDGE_CREASE_WEIGHT, RTC_FORMAT_FLOAT, crease_w.data(), 4, crease_w.size());
    }
    if (!corner_w.empty()) {
      copy(g, RTC_BUFFER_TYPE_VERTEX_CREASE_INDEX, RTC_FORMAT_UINT, corner_ids.data(), 4, corner_w.size());
      copy(g, RTC_BUFFER_TYPE_VERTEX_CREASE_WEIGHT, RTC_FORMAT_FLOAT, corner_w.data(), 4, corner_w.size());
    }
    if (!holes.empty()) copy(g, RTC_BUFFER_TYPE_HOLE, RTC_FORMAT_UINT, holes.data(), 4, holes.size());
    // Embree's boundary modes: SMOOTH_BOUNDARY is OpenSubdiv's edge-only, PIN_CORNERS its
    // edge-and-corner.
    rtcSetGeometrySubdivisionMode(g, 0,
                                  boundary == BoundaryInterpolation::edge ? RTC_SUBDIVISION_MODE_SMOOTH_BOUNDARY
                                                                          : RTC_SUBDIVISION_MODE_PIN_CORNERS);
    rtcSetGeometryTessellationRate(g, 64.0f);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene_);
    EXPECT_EQ(rtcGetDeviceError(device_), RTC_ERROR_NONE);
  }
  ~EmbreeSubdiv() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  float hit(Vec3 o, Vec3 d) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    std::memset(&rh, 0, sizeof(rh));
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = 0;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::nanf("") : rh.ray.tfar;
  }

 private:
  void copy(RTCGeometry g, RTCBufferType type, RTCFormat format, const void* src, size_t stride, size_t count) {
    void* dst = rtcSetNewGeometryBuffer(g, type, 0, format, stride, count);
    std::memcpy(dst, src, stride * count);
  }
  RTCDevice device_;
  RTCScene scene_;
};

struct Rays {
  std::vector<Vec3> o, d;
};

Rays radial_rays(int n, Vec3 center) {
  Pcg32 rng(3);
  Rays r;
  for (int i = 0; i < n; ++i) {
    r.o.push_back(center);
    r.d.push_back(square_to_uniform_sphere({rng.uniform(), rng.uniform()}));
  }
  return r;
}

Rays downward_rays(int n, float radius) {
  Pcg32 rng(4);
  Rays r;
  for (int i = 0; i < n; ++i) {
    Vec2 p = square_to_disk({rng.uniform(), rng.uniform()}) * radius;
    r.o.push_back({p.x, p.y, 5});
    r.d.push_back({0, 0, -1});
  }
  return r;
}

struct Deviation {
  double max = 0, mean = 0;
  int compared = 0, one_sided = 0;
};

/// How two hits of one ray are compared: by their distance along the ray, or by the
/// separation of the surfaces along our normal there (|dt| |cos|: at a grazing hit on a
/// thin spike a tiny separation moves the hit far along the ray).
enum class Measure { along_ray, along_normal };

Deviation compare(const Cage& cage, const SubdivSettings& s, const EmbreeSubdiv& ref, const Rays& rays,
                  Measure measure = Measure::along_ray) {
  Accel ours;
  ours.add(Tessellator(cage, s).evaluate());
  ours.commit();
  Deviation d;
  for (size_t i = 0; i < rays.o.size(); ++i) {
    auto h = ours.intersect(Ray{rays.o[i], rays.d[i]});
    float t = ref.hit(rays.o[i], rays.d[i]);
    if (!h || std::isnan(t)) {
      d.one_sided += (!h) != std::isnan(t);
      continue;
    }
    double e = std::abs(double(h->t) - t);
    if (measure == Measure::along_normal) {
      Ray r{rays.o[i], rays.d[i]};
      e *= std::abs(dot(ours.surface(*h, r).ng, rays.d[i]));
    }
    d.max = std::max(d.max, e);
    d.mean += e;
    ++d.compared;
  }
  d.mean /= std::max(1, d.compared);
  return d;
}

/// Levels 1..5: the deviation from Embree (on `reference`, or the cage itself) falls with
/// the level and ends below the bounds.
Deviation expect_converges(const Cage& cage, BoundaryInterpolation boundary, const Rays& rays, double max_bound,
                           double mean_bound, int max_one_sided, const Cage* reference = nullptr,
                           Measure measure = Measure::along_ray) {
  EmbreeSubdiv ref(reference ? *reference : cage, boundary);
  SubdivSettings s;
  s.boundary = boundary;
  Deviation prev;
  for (int level = 1; level <= 5; ++level) {
    s.level = level;
    Deviation d = compare(cage, s, ref, rays, measure);
    std::printf("%-14s level %d: max %.2e mean %.2e %s over %d rays (%d hit one surface only)\n", cage.name.c_str(),
                level, d.max, d.mean, measure == Measure::along_ray ? "along rays" : "along normals", d.compared,
                d.one_sided);
    EXPECT_GT(d.compared, int(rays.o.size()) / 2);
    EXPECT_LE(d.one_sided, max_one_sided);
    if (level > 1) {
      EXPECT_LT(d.max, prev.max) << cage.name << " level " << level;
      EXPECT_LT(d.mean, prev.mean) << cage.name << " level " << level;
    }
    prev = d;
  }
  EXPECT_LT(prev.max, max_bound) << cage.name;
  EXPECT_LT(prev.mean, mean_bound) << cage.name;
  return prev;
}

TEST(EmbreeReference, Cube) {
  expect_converges(test::cube_cage(), BoundaryInterpolation::edge_and_corner, radial_rays(4000, {0.01f, 0.02f, 0.03f}),
                   2e-3, 5e-4, 0);
}

TEST(EmbreeReference, CubeWithCreasesAndASemiSharpCorner) {
  // Two infinitely sharp edges meeting at vertex 5, two semi-sharp (2.0) edges meeting at
  // vertex 0, and a semi-sharp (2.5) corner at vertex 2.
  // why not a semi-sharp edge ending at an infinitely sharp one: there Embree 3.13 and
  // OpenSubdiv 3.5 disagree (e.g. sharpness 2 on 6-7 and 7-4, inf on 4-5 and 5-6: Embree
  // puts the middle of edge 6-7 at radius 1.347, OpenSubdiv at 1.2425 -- the same as with
  // all four top edges at 2, where Embree agrees, as locality of the rules says it must).
  Cage c = test::cube_cage();
  c.name = "creased_cube";
  c.creases = {{4, 5, 10, 0}, {5, 6, 10, 0}, {0, 1, 2, 0}, {3, 0, 2, 0}};
  c.corners = {{2, 2.5f, 0}};
  // why a looser max: the pointed corner has the largest curvature, hence chord error.
  expect_converges(c, BoundaryInterpolation::edge_and_corner, radial_rays(4000, {0.01f, 0.02f, 0.03f}), 5e-3, 5e-4, 0);
}

TEST(EmbreeReference, NgonsWithBoundaries) {
  // Rays over the whole sheet and past its rim, where the boundary rules differ; rays
  // grazing the rim may see only one of the two surfaces.
  Rays rays = downward_rays(4000, 2.3f);
  Deviation matched;
  for (BoundaryInterpolation b : {BoundaryInterpolation::edge_and_corner, BoundaryInterpolation::edge}) {
    Cage c = test::ngon_sheet_cage();
    c.name = "ngons_" + to_string(b);
    matched = expect_converges(c, b, rays, 2e-3, 5e-4, 4000 / 100);
  }
  // Negative control: against Embree's other boundary rule the deviation stays large,
  // so the agreement above is not an artefact of where the rays go.
  Cage c = test::ngon_sheet_cage();
  EmbreeSubdiv pinned(c, BoundaryInterpolation::edge_and_corner);
  SubdivSettings s;
  s.level = 5;
  s.boundary = BoundaryInterpolation::edge;
  Deviation wrong = compare(c, s, pinned, rays);
  std::printf("edge-only against Embree's pinned corners: max %.2e (%d one-sided)\n", wrong.max, wrong.one_sided);
  EXPECT_GT(wrong.max, 10 * matched.max);
  EXPECT_GT(wrong.one_sided, 10);
}

// ---- non-manifold cages against their manifold equivalents ---------------------------
// OpenSubdiv makes a non-manifold edge an infinitely sharp crease and a non-manifold
// vertex an infinitely sharp corner (Far::TopologyRefinerFactory's component tagging);
// the rules are local, so the manifold part of such a cage is the same surface as that
// part alone with those creases and corners, which Embree can evaluate. Those corners are
// spikes where radial rays graze the surface: the surfaces are compared along the normal.

float kInf = std::numeric_limits<float>::infinity();

TEST(EmbreeReference, FinCubeIsTheCubeWithItsFinEdgeCreased) {
  Cage fin = test::corpus_cage("fin_cube");  // fin on edge (4,5): its last face
  Cage cube = fin;
  cube.face_vertex_counts.pop_back();
  cube.face_vertex_indices.resize(cube.face_vertex_indices.size() - 4);
  cube.positions.resize(8);
  cube.creases = {{4, 5, kInf, 0}};
  cube.corners = {{4, kInf, 0}, {5, kInf, 0}};
  // Rays from inside see only the cube (the fin is outside it).
  expect_converges(fin, BoundaryInterpolation::edge_and_corner, radial_rays(3000, {0.01f, 0.02f, 0.03f}), 5e-3, 5e-4, 0,
                   &cube);
}

TEST(EmbreeReference, FlippedFaceIsTheConsistentCubeWithThatFaceCreased) {
  Cage flipped = test::corpus_cage("flipped_cube");  // face 0 (vertices 4 5 6 7) reversed
  Cage cube = flipped;
  std::reverse(cube.face_vertex_indices.begin(), cube.face_vertex_indices.begin() + 4);
  for (uint32_t k = 0; k < 4; ++k) {
    cube.creases.push_back({4 + k, 4 + (k + 1) % 4, kInf, 0});
    cube.corners.push_back({4 + k, kInf, 0});
  }
  expect_converges(flipped, BoundaryInterpolation::edge_and_corner, radial_rays(3000, {0.01f, 0.02f, 0.03f}), 5e-3,
                   5e-4, 0, &cube, Measure::along_normal);
}

TEST(EmbreeReference, TouchingCubesAreEachACubeWithACorner) {
  Cage both = test::corpus_cage("touching_cubes");  // cube A: vertices 0..7, faces 0..5; shared vertex 6
  Cage a = both;
  a.positions.resize(8);
  a.face_vertex_counts.resize(6);
  a.face_vertex_indices.resize(24);
  a.corners = {{6, kInf, 0}};
  expect_converges(both, BoundaryInterpolation::edge_and_corner, radial_rays(3000, {0.01f, 0.02f, 0.03f}), 5e-3, 5e-4,
                   0, &a, Measure::along_normal);
}

}  // namespace
}  // namespace dermis

// Non-manifold cages (tests/scenes/meshes/nonmanifold): edges shared by 3 and 100 faces,
// faces that repeat a vertex (quad poles, bowties, collapsed quads), neighbours of opposite
// winding and a vertex shared by two closed pieces. Each must tessellate as OpenSubdiv
// defines it: our edges are OpenSubdiv's base-level edges; our vertices are exactly the
// limit points of OpenSubdiv's own uniform refinement (Far::PrimvarRefiner::Limit, a path
// independent of the patch table we evaluate); closed cages give closed meshes; normals
// come from each face's own side; subsurface probes see every face.
//
// With DERMIS_OSD_SHAPES naming a folder of OBJ files extracted from OpenSubdiv's
// regression/shapes (tests/subdiv/osd_regression_shapes.py writes them), the same checks
// run over that corpus too.
#include <gtest/gtest.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <tuple>

#include "geometry/accel.h"
#include "geometry/subdiv/cage_topology.h"
#include "geometry/subdiv/dicing.h"
#include "geometry/subdiv/osd_limit.h"
#include "geometry/subdiv/tessellator.h"
#include "src/core/error.h"
#include "src/core/sampler.h"
#include "src/core/sampling.h"
#include "tests/subdiv/test_cages.h"

namespace dermis {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

struct CorpusCase {
  const char* name;
  SubdivScheme scheme;
  bool closed;  ///< every piece closed: the mesh must be too
};

const CorpusCase kCorpus[] = {
    {"fin_cube", SubdivScheme::catmull_clark, false},      {"flipped_cube", SubdivScheme::catmull_clark, true},
    {"touching_cubes", SubdivScheme::catmull_clark, true}, {"quad_pole", SubdivScheme::catmull_clark, true},
    {"edge100", SubdivScheme::catmull_clark, false},       {"bowtie", SubdivScheme::catmull_clark, false},
    {"loop_fin_tetra", SubdivScheme::loop, false},
};

SubdivSettings uniform(int level, SubdivScheme scheme) {
  SubdivSettings s;
  s.scheme = scheme;
  s.level = level;
  return s;
}

// ---- OpenSubdiv's own uniform refinement, as the independent reference ----------------

struct P3 {
  float x, y, z;
  void Clear(void* = nullptr) { x = y = z = 0; }
  void AddWithWeight(const P3& s, float w) {
    x += w * s.x;
    y += w * s.y;
    z += w * s.z;
  }
};

/// Limit positions of the level-`level` vertices of OpenSubdiv's uniform refinement that
/// belong to faces whose base face renders (not a hole, not collapsed, not dropped by the
/// boundary rule `none`), with the rules the Tessellator takes from the cage's tags.
std::vector<Vec3> uniform_limit_points(const Cage& cage, SubdivScheme scheme, int level) {
  std::vector<int> counts(cage.face_vertex_counts.begin(), cage.face_vertex_counts.end());
  std::vector<int> indices(cage.face_vertex_indices.begin(), cage.face_vertex_indices.end());
  std::vector<int> crease_pairs, corner_vertices, holes;
  std::vector<float> crease_weights, corner_weights;
  for (const Crease& c : cage.creases) {
    crease_pairs.insert(crease_pairs.end(), {int(c.v0), int(c.v1)});
    crease_weights.push_back(std::min(c.sharpness, 10.0f));
  }
  for (const Corner& c : cage.corners) {
    corner_vertices.push_back(int(c.vertex));
    corner_weights.push_back(std::min(c.sharpness, 10.0f));
  }
  for (const Hole& h : cage.holes) holes.push_back(int(h.face));
  Far::TopologyDescriptor d;
  d.numVertices = int(cage.positions.size());
  d.numFaces = int(counts.size());
  d.numVertsPerFace = counts.data();
  d.vertIndicesPerFace = indices.data();
  d.numCreases = int(crease_weights.size());
  d.creaseVertexIndexPairs = crease_pairs.data();
  d.creaseWeights = crease_weights.data();
  d.numCorners = int(corner_weights.size());
  d.cornerVertexIndices = corner_vertices.data();
  d.cornerWeights = corner_weights.data();
  d.numHoles = int(holes.size());
  d.holeIndices = holes.data();
  Sdc::Options o;
  switch (cage.interpolate_boundary.value_or(BoundaryInterpolation::edge_and_corner)) {
    case BoundaryInterpolation::none:
      o.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE);
      break;
    case BoundaryInterpolation::edge:
      o.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
      break;
    case BoundaryInterpolation::edge_and_corner:
      o.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
      break;
  }
  if (cage.crease_method == CreaseMethod::chaikin) o.SetCreasingMethod(Sdc::Options::CREASE_CHAIKIN);
  if (cage.smooth_triangles == true) o.SetTriangleSubdivision(Sdc::Options::TRI_SUB_SMOOTH);
  Sdc::SchemeType type = scheme == SubdivScheme::loop       ? Sdc::SCHEME_LOOP
                         : scheme == SubdivScheme::bilinear ? Sdc::SCHEME_BILINEAR
                                                            : Sdc::SCHEME_CATMARK;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(d, Factory::Options(type, o)));
  EXPECT_TRUE(refiner) << cage.name;
  if (!refiner) return {};
  Far::TopologyRefiner::UniformOptions uo(level);
  uo.fullTopologyInLastLevel = true;  // why: Limit() needs each last-level vertex's neighbourhood
  refiner->RefineUniform(uo);
  std::vector<P3> buf(size_t(refiner->GetNumVerticesTotal()));
  for (size_t i = 0; i < cage.positions.size(); ++i)
    buf[i] = {cage.positions[i].x, cage.positions[i].y, cage.positions[i].z};
  Far::PrimvarRefiner primvar(*refiner);
  P3* src = buf.data();
  for (int l = 1; l <= level; ++l) {
    P3* dst = src + refiner->GetLevel(l - 1).GetNumVertices();
    primvar.Interpolate(l, src, dst);
    src = dst;
  }
  const Far::TopologyLevel& last = refiner->GetLevel(level);
  std::vector<P3> limit(size_t(last.GetNumVertices()));
  primvar.Limit(src, limit);
  // The base face of each last-level face, through the parent chain.
  std::vector<uint8_t> skip = faces_without_surface(cage), keep(limit.size(), 0);
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    int base = f;
    for (int l = level; l > 0; --l) base = refiner->GetLevel(l).GetFaceParentFace(base);
    if (skip[size_t(base)] || refiner->GetLevel(0).IsFaceHole(base)) continue;
    for (int v : last.GetFaceVertices(f)) keep[size_t(v)] = 1;
  }
  std::vector<Vec3> out;
  for (size_t v = 0; v < limit.size(); ++v)
    if (keep[v]) out.push_back({limit[v].x, limit[v].y, limit[v].z});
  return out;
}

/// For each query point, the distance to the nearest of `points`: through a hash grid of
/// cells of size `radius` when that nearest is closer than `radius`, by brute force otherwise.
std::vector<float> nearest_within(const std::vector<Vec3>& points, const std::vector<Vec3>& queries, float radius) {
  using Key = std::tuple<int64_t, int64_t, int64_t>;
  auto key = [&](Vec3 p, int dx, int dy, int dz) {
    return Key{int64_t(std::floor(p.x / radius)) + dx, int64_t(std::floor(p.y / radius)) + dy,
               int64_t(std::floor(p.z / radius)) + dz};
  };
  std::map<Key, std::vector<uint32_t>> grid;
  for (size_t i = 0; i < points.size(); ++i) grid[key(points[i], 0, 0, 0)].push_back(uint32_t(i));
  std::vector<float> out;
  for (Vec3 q : queries) {
    float best = std::numeric_limits<float>::infinity();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find(key(q, dx, dy, dz));
          if (it == grid.end()) continue;
          for (uint32_t i : it->second) best = std::min(best, length(points[i] - q));
        }
    if (!(best <= radius))
      for (Vec3 p : points) best = std::min(best, length(p - q));
    out.push_back(best);
  }
  return out;
}

struct Agreement {
  float worst_ours = 0, worst_theirs = 0;  ///< largest nearest distance, each direction
  size_t ours = 0, theirs = 0;
  float size = 0;  ///< diagonal of the cage's bounding box
};

/// Our level-L tessellation's vertices against OpenSubdiv's level-L uniform limit points:
/// both are the limit surface at the same dyadic parameters, so each set lies on the other.
Agreement agreement(const Cage& cage, SubdivScheme scheme, int level) {
  TriangleMesh m = Tessellator(cage, uniform(level, scheme)).evaluate();
  std::vector<Vec3> ref = uniform_limit_points(cage, scheme, level);
  Vec3 lo(1e30f), hi(-1e30f);
  for (Vec3 p : cage.positions) lo = vmin(lo, p), hi = vmax(hi, p);
  const float radius = 1e-3f * std::max(1.0f, length(hi - lo));
  Agreement a;
  a.size = length(hi - lo);
  a.ours = m.positions.size();
  a.theirs = ref.size();
  for (float d : nearest_within(ref, m.positions, radius)) a.worst_ours = std::max(a.worst_ours, d);
  for (float d : nearest_within(m.positions, ref, radius)) a.worst_theirs = std::max(a.worst_theirs, d);
  return a;
}

void expect_agreement(const Cage& cage, SubdivScheme scheme, int level, float tolerance) {
  Agreement a = agreement(cage, scheme, level);
  std::printf("%-28s level %d: %6zu vertices, %6zu OpenSubdiv limit points, worst %.1e / %.1e\n", cage.name.c_str(),
              level, a.ours, a.theirs, double(a.worst_ours), double(a.worst_theirs));
  EXPECT_GT(a.ours, 0u) << cage.name;
  EXPECT_LE(a.worst_ours, tolerance) << cage.name << ": a vertex of ours is not on OpenSubdiv's limit surface";
  EXPECT_LE(a.worst_theirs, tolerance) << cage.name << ": an OpenSubdiv limit point is missing from our mesh";
}

void expect_same_edges(const Cage& cage, SubdivScheme scheme) {
  LimitOptions o;
  o.scheme = scheme;
  LimitSurface limit(cage, o);
  EXPECT_EQ(build_cage_edges(cage).face_edge, limit.base_face_edges()) << cage.name;
}

// ---- the corpus ---------------------------------------------------------------------

TEST(NonManifoldCorpus, OurEdgesAreOpenSubdivsBaseLevelEdges) {
  for (const CorpusCase& c : kCorpus) expect_same_edges(test::corpus_cage(c.name), c.scheme);
  // The cases one by one: a fin shares its edge; a degenerate edge and a pair used twice
  // by one face get their own edges.
  CageEdges fin = build_cage_edges(test::corpus_cage("fin_cube"));
  EXPECT_EQ(fin.edge_count(), 12u + 3u);
  EXPECT_EQ(std::count(fin.face_count.begin(), fin.face_count.end(), 3), 1);
  CageEdges bow = build_cage_edges(test::corpus_cage("bowtie"));
  // grid 7 + bowtie 4 (pair 3-7 and 3-8 twice each) + collapsed 4 + [5 5 5 10]: 2 + 2
  EXPECT_EQ(bow.edge_count(), 7u + 4u + 4u + 4u);
}

TEST(NonManifoldCorpus, VerticesAreOpenSubdivsUniformLimitPoints) {
  for (const CorpusCase& c : kCorpus) {
    Cage cage = test::corpus_cage(c.name);
    // Up to the isolation level (3 or more) our vertices are patch corners: exact.
    for (int level : {1, 3}) expect_agreement(cage, c.scheme, level, 2e-5f);
    // Deeper they are patch interiors; the Gregory end caps around smooth extraordinary
    // vertices (isolated to 3) approximate the limit there: 4.2e-3 on the plain cube, the
    // same on these cages (their cone points are isolated deeper: 2.6e-2 to 6.6e-2 if not).
    if (std::string(c.name) != "edge100") expect_agreement(cage, c.scheme, 5, 5e-3f);
  }
}

TEST(SharpCorners, ConePointsAreIsolatedDeeplyEnoughToMatchTheLimit) {
  // A torus has no extraordinary vertex; an infinitely sharp corner on one of its smooth
  // vertices makes a cone point, which end-cap patches fit poorly unless isolated deeply
  // (2.6e-2 at level 5 when isolated to 3, like smooth features).
  Cage t = test::torus_cage(6, 4);
  t.corners = {{7, std::numeric_limits<float>::infinity(), 0}};
  expect_agreement(t, SubdivScheme::catmull_clark, 5, 2e-5f);
  EXPECT_EQ(Tessellator(t, uniform(1, SubdivScheme::catmull_clark)).stats().isolation_level, 10);
}

TEST(NonManifoldCorpus, ClosedPiecesGiveClosedMeshesUniformAndAdaptive) {
  for (const CorpusCase& c : kCorpus) {
    if (!c.closed) continue;
    Cage cage = test::corpus_cage(c.name);
    for (int level = 0; level <= 4; ++level) {
      SCOPED_TRACE(std::string(c.name) + " level " + std::to_string(level));
      TriangleMesh m = Tessellator(cage, uniform(level, c.scheme)).evaluate();
      test::EdgeReport r = test::edge_report(m.indices);
      EXPECT_EQ(r.open, 0u);
      EXPECT_EQ(r.overused, 0u);
      EXPECT_EQ(r.degenerate, 0u);
      // Only the flipped face's four cage edges are misoriented, in every segment.
      EXPECT_EQ(r.misoriented, std::string(c.name) == "flipped_cube" ? 4u << level : 0u);
      test::EdgeReport w = test::welded_edge_report(m, 1e-6f);
      EXPECT_EQ(w.open + w.overused + w.degenerate, 0u);
    }
    SubdivSettings s;
    s.scheme = c.scheme;
    s.max_edge_pixels = 3;
    s.max_level = 4;
    TessellationOptions o;
    o.edge_pixels = [](Vec3 a, Vec3 b) {
      return 40 * length(a - b) / std::max(0.2f, length((a + b) * 0.5f - Vec3(3)));
    };
    Tessellator t(cage, s, o);
    EXPECT_LT(t.stats().min_edge_rate, t.stats().max_edge_rate) << c.name;
    test::EdgeReport r = test::edge_report(t.evaluate().indices);
    EXPECT_EQ(r.open + r.overused + r.degenerate, 0u) << c.name << " adaptive";
  }
}

TEST(NonManifoldCorpus, ClosedPiecesHoldEveryRayFromInside) {
  Pcg32 rng(11);
  std::vector<Vec3> dirs;
  for (int i = 0; i < 4000; ++i) dirs.push_back(square_to_uniform_sphere({rng.uniform(), rng.uniform()}));
  const std::pair<const char*, Vec3> inside[] = {{"flipped_cube", {0.1f, 0.05f, 0.02f}},
                                                 {"touching_cubes", {0.1f, 0.05f, 0.02f}},
                                                 {"touching_cubes", {2.1f, 1.95f, 2.02f}},
                                                 {"quad_pole", {0.05f, 0.02f, 0.1f}}};
  for (const auto& [name, o] : inside) {
    Accel accel;
    accel.add(Tessellator(test::corpus_cage(name), uniform(3, SubdivScheme::catmull_clark)).evaluate());
    accel.commit();
    int escaped = 0;
    for (Vec3 d : dirs) escaped += !accel.intersect(Ray{o, d});
    EXPECT_EQ(escaped, 0) << name;
  }
}

TEST(NonManifoldCorpus, LimitNormalsAreTheSurfacesNormalsUpToEveryEdge) {
  // On a grid of sites over every face, up to 0.005 of its edges (non-manifold ones
  // included: each face's own side), the unit normal from the patch derivatives agrees
  // with the normal of finite differences of limit positions within the face.
  for (const CorpusCase& c : kCorpus) {
    Cage cage = test::corpus_cage(c.name);
    LimitOptions o;
    o.scheme = c.scheme;
    LimitSurface limit(cage, o);
    const bool tri = c.scheme == SubdivScheme::loop;
    std::vector<uint32_t> ptex = ptex_offsets(cage, tri ? PatchLayout::triangles : PatchLayout::quads);
    std::vector<uint8_t> skip = faces_without_surface(cage);
    std::vector<LimitSite> sites;
    const int n = 12;
    const float h = 1e-3f;
    for (uint32_t f = 0; f < cage.face_count(); ++f)
      for (uint32_t p = ptex[f]; p < ptex[f + 1] && !skip[f]; ++p)
        for (int j = 0; j <= n; ++j)
          for (int i = 0; i <= n && (!tri || i + j <= n); ++i) {
            float u = 0.005f + 0.98f * float(i) / n, v = 0.005f + 0.98f * float(j) / n;
            sites.insert(sites.end(), {{p, u, v}, {p, u + h, v}, {p, u, v + h}});
          }
    limit.bind(sites);
    std::vector<Vec3> pos, nrm;
    limit.evaluate(cage.positions, pos, nrm);
    float worst = 1;
    for (size_t k = 0; k < sites.size(); k += 3) {
      ASSERT_TRUE(is_finite(nrm[k])) << c.name;
      EXPECT_NEAR(length(nrm[k]), 1.0f, 1e-4f) << c.name;
      worst = std::min(worst, dot(nrm[k], normalize(cross(pos[k + 1] - pos[k], pos[k + 2] - pos[k]))));
    }
    std::printf("%-16s %5zu sites: worst cos(normal, finite-difference normal) %.5f\n", c.name, sites.size() / 3,
                double(worst));
    EXPECT_GT(worst, 0.995f) << c.name;
  }
}

TEST(NonManifoldCorpus, NormalsComeFromEachFacesOwnSide) {
  // Tessellated corner normals face the side of their own triangle everywhere but next to
  // cone points (infinitely sharp corners: the normal turns all the way round them, so
  // facets spanning a sector there never match it), for the pieces whose faces do not fold
  // over themselves, as a bowtie does.
  for (const CorpusCase& c : kCorpus) {
    if (std::string(c.name) == "bowtie") continue;
    Cage cage = test::corpus_cage(c.name);
    LimitOptions o;
    o.scheme = c.scheme;
    std::vector<uint8_t> corner = LimitSurface(cage, o).corner_vertices();
    std::vector<Vec3> cones;
    for (size_t v = 0; v < corner.size(); ++v)
      if (corner[v]) cones.push_back(cage.positions[v]);
    TriangleMesh m = Tessellator(cage, uniform(4, c.scheme)).evaluate();
    ASSERT_EQ(m.corner_normals.size(), m.indices.size());
    float worst = 1;
    size_t compared = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      Vec3 p[3];
      for (int k = 0; k < 3; ++k) p[k] = m.positions[m.indices[3 * t + k]];
      // why 3 edge lengths: a cone is self-similar, so the facets that cannot follow it are
      // those within a few of their own sizes from its point, at every level.
      float size = std::max({length(p[1] - p[0]), length(p[2] - p[1]), length(p[0] - p[2])});
      bool at_cone = false;
      for (Vec3 q : cones) at_cone = at_cone || length(p[0] - q) < 3 * size;
      Vec3 ng = cross(p[1] - p[0], p[2] - p[0]);
      if (at_cone || !(length(ng) > 1e-9f)) continue;
      ++compared;
      for (int k = 0; k < 3; ++k) worst = std::min(worst, dot(m.corner_normals[3 * t + k], normalize(ng)));
    }
    std::printf("%-16s worst cos(corner normal, own facet) over %zu of %zu triangles at level 4: %.3f\n", c.name,
                compared, m.triangle_count(), double(worst));
    EXPECT_GT(compared, m.triangle_count() * 3 / 4) << c.name;
    EXPECT_GT(worst, 0.8f) << c.name;
  }
  // On the fin's edge three faces meet: the vertex in the middle of that edge carries
  // three different normals, one per face, each on its own face's side.
  TriangleMesh m = Tessellator(test::corpus_cage("fin_cube"), uniform(3, SubdivScheme::catmull_clark)).evaluate();
  for (size_t c = 0; c < m.indices.size(); ++c) ASSERT_TRUE(is_finite(m.corner_normals[c]));
  std::vector<Vec3> distinct;
  size_t corners = 0;
  for (size_t c = 0; c < m.indices.size(); ++c) {
    if (length(m.positions[m.indices[c]] - Vec3(0, -1, 1)) > 1e-5f) continue;
    ++corners;
    Vec3 n = m.corner_normals[c];
    if (std::none_of(distinct.begin(), distinct.end(), [&](Vec3 d) { return dot(d, n) > 0.999f; }))
      distinct.push_back(n);
  }
  EXPECT_GE(corners, 6u);
  ASSERT_EQ(distinct.size(), 3u);
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = i + 1; j < 3; ++j) EXPECT_LT(dot(distinct[i], distinct[j]), 0.9f);
}

TEST(NonManifoldCorpus, PolesAreOneVertexAndCollapsedFacesRenderNothing) {
  TriangleMesh pole = Tessellator(test::corpus_cage("quad_pole"), uniform(3, SubdivScheme::catmull_clark)).evaluate();
  for (float z : {1.3f, -1.3f}) {
    size_t n = std::count_if(pole.positions.begin(), pole.positions.end(),
                             [&](Vec3 p) { return length(p - Vec3(0, 0, z)) < 1e-4f; });
    EXPECT_EQ(n, 1u) << "pole at z = " << z;  // the pole is an infinitely sharp corner: its limit is itself
  }
  EXPECT_EQ(test::edge_report(pole.indices).degenerate, 0u);
  // The bowtie cage: two grid quads and the bowtie render 2 * 4^L triangles each; the
  // quads collapsed to one or two vertices render none, and the budget estimate knows it.
  Cage bow = test::corpus_cage("bowtie");
  for (int level = 0; level <= 3; ++level) {
    Tessellator t(bow, uniform(level, SubdivScheme::catmull_clark));
    EXPECT_EQ(Tessellator::estimate_triangles(bow, uniform(level, SubdivScheme::catmull_clark)),
              3u * 2u << (2 * level));
    // At level 0 the bowtie is its own cage polygon A B A C, which encloses no area.
    EXPECT_EQ(t.triangle_count(), level == 0 ? 4u : 3u * 2u << (2 * level)) << "level " << level;
  }
}

TEST(NonManifoldCorpus, PagesOfTheHundredFaceEdgeAreFlatAndShareTheirSpine) {
  const int level = 2;
  TriangleMesh m = Tessellator(test::corpus_cage("edge100"), uniform(level, SubdivScheme::catmull_clark)).evaluate();
  test::EdgeReport r = test::edge_report(m.indices);
  EXPECT_EQ(r.overused, 1u << level);                // the spine's segments, each used by all 100 pages
  EXPECT_EQ(r.open, 100u * 3u << level);             // each page's three free sides
  for (size_t t = 0; t < m.triangle_count(); ++t) {  // each triangle lies in its page's plane
    Vec3 c =
        (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]]) / 3;
    Vec3 radial = normalize(Vec3(c.x, c.y, 0));
    for (int k = 0; k < 3; ++k) {
      Vec3 p = m.positions[m.indices[3 * t + k]];
      EXPECT_LT(std::abs(p.x * radial.y - p.y * radial.x), 1e-5f);
      ASSERT_GE(p.z, -1e-6f);
      ASSERT_LE(p.z, 1 + 1e-6f);
    }
  }
}

/// All crossings of a probe segment through one object in subsurface set 0.
std::vector<Hit> probe(const TriangleMesh& mesh, Vec3 a, Vec3 b) {
  Accel accel;
  accel.set_probe_set(accel.add(mesh), 0);
  accel.commit();
  std::vector<Hit> hits;
  accel.probe(0, Ray{a, normalize(b - a), 0, length(b - a)}, hits);
  return hits;
}

TEST(NonManifoldCorpus, SubsurfaceProbesSeeEveryFace) {
  auto mesh = [](const char* name) {
    return Tessellator(test::corpus_cage(name), uniform(3, SubdivScheme::catmull_clark)).evaluate();
  };
  // Into the fin cube, out of its top, and through the middle of the fin (y = -1.5, z = 1.5).
  std::vector<Hit> fin = probe(mesh("fin_cube"), {0.3f, 1.5f, -0.25f}, {0.3f, -2.7f, 2.2f});
  EXPECT_EQ(fin.size(), 3u);
  // Across the hundred pages at distance 0.5 from their spine: pages 9..41 reach it.
  std::vector<Hit> pages = probe(mesh("edge100"), {-2, 0.5f, 0.5f}, {2, 0.5f, 0.5f});
  EXPECT_EQ(pages.size(), 33u);
  for (size_t i = 1; i < pages.size(); ++i) EXPECT_NE(pages[i].prim, pages[i - 1].prim);
  // Through both quad poles, just off the axis.
  EXPECT_EQ(probe(mesh("quad_pole"), {0.01f, 0.013f, -3}, {0.01f, 0.013f, 3}).size(), 2u);
  // Through both touching cubes along their diagonal, 0.07 off the shared vertex: in and
  // out of each (both are pointed cones there).
  EXPECT_EQ(probe(mesh("touching_cubes"), {-1.5f, -1.45f, -1.55f}, {3.5f, 3.55f, 3.45f}).size(), 4u);
}

// ---- OpenSubdiv's regression shapes, when present ------------------------------------

TEST(OpenSubdivRegressionShapes, EveryShapeButTheHierarchicalEditsTessellatesAsOpenSubdivRefines) {
  const char* dir = std::getenv("DERMIS_OSD_SHAPES");
  // why a skip: OpenSubdiv's regression shapes are not part of this repository or of
  // Debian's packages; the test runs when a folder of them is given (see the header).
  if (!dir) GTEST_SKIP() << "set DERMIS_OSD_SHAPES to a folder written by tests/subdiv/osd_regression_shapes.py";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".obj") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int rendered = 0, refused = 0;
  float worst_all = 0;
  for (const auto& f : files) {
    std::string name = f.stem().string();
    SCOPED_TRACE(name);
    SubdivScheme scheme = name.rfind("loop", 0) == 0       ? SubdivScheme::loop
                          : name.rfind("bilinear", 0) == 0 ? SubdivScheme::bilinear
                                                           : SubdivScheme::catmull_clark;
    try {
      Cage cage = read_cage_obj(f.string(), name);
      expect_same_edges(cage, scheme);
      // The reference is exact only where no semi-sharp feature is left (the limit masks
      // of Far::PrimvarRefiner::Limit treat a crease still sharp at that level as sharp
      // for ever), so compare at the level where every sharpness has decayed: up to our
      // isolation level, where our vertices are patch corners.
      float semi = 0;
      for (const Crease& k : cage.creases)
        if (k.sharpness < 10) semi = std::max(semi, k.sharpness);
      for (const Corner& k : cage.corners)
        if (k.sharpness < 10) semi = std::max(semi, k.sharpness);
      const int level = std::max(2, int(std::ceil(semi)));
      if (uint64_t(cage.face_count()) << (2 * level) > (uint64_t(1) << 21)) {
        std::printf("%-32s not compared: sharpness %g needs level %d\n", name.c_str(), double(semi), level);
        ++rendered;
        continue;
      }
      Agreement a = agreement(cage, scheme, level);
      float worst = std::max(a.worst_ours, a.worst_theirs) / a.size;
      std::printf("%-32s level %d: %6zu vertices, worst %.1e of the size%s\n", name.c_str(), level, a.ours,
                  double(worst), worst > 1e-5f ? "  (patch approximation)" : "");
      worst_all = std::max(worst_all, worst);
      // why so loose: where OpenSubdiv's patches approximate its limit (smooth features
      // isolated to 3 levels, valence-2 vertices, some inf-sharp configurations) shapes
      // deviate by up to ~1e-2 of their size; a missing or extra face gives more.
      EXPECT_LE(worst, 3e-2f);
      ++rendered;
    } catch (const Error& e) {
      std::printf("%-32s refused: %s\n", name.c_str(), e.entries().at(0).message.c_str());
      EXPECT_NE(name.find("hedit"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("OpenSubdiv 3 has no hierarchical edits"), std::string::npos);
      ++refused;
    }
  }
  std::printf("%d of %zu shapes tessellate, %d refused; worst deviation %.1e of a shape's size\n", rendered,
              files.size(), refused, double(worst_all));
  EXPECT_EQ(refused, 5);
}

}  // namespace
}  // namespace dermis

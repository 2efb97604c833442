// Tessellator: check the cage, plan the dicing (and enforce the triangle budget) from the
// cage alone, then build OpenSubdiv's limit surface once (osd_limit.cpp), dice the faces
// crack-free in ptex space (dicing.cpp) and bind every dicing site to its patch. A time
// step evaluates the bound sites for its cage positions; indices and UVs never change.
// The one-topology, many-steps shape follows Cycles' src/subd (refine once, evaluate per
// motion step) and OpenSubdiv's far/tutorial_5_3 (build once, re-evaluate per pose).
#include "geometry/subdiv/tessellator.h"

#include <algorithm>
#include <cmath>

#include "geometry/subdiv/cage_topology.h"
#include "geometry/subdiv/dicing.h"
#include "geometry/subdiv/osd_limit.h"
#include "src/core/check.h"
#include "src/core/error.h"

namespace dermis {

namespace {

/// Settings over tags over defaults, validated.
struct Resolved {
  SubdivScheme scheme = SubdivScheme::catmull_clark;
  LimitOptions limit;
  bool adaptive = false;
  int level = 2;
  float max_edge_pixels = 0;
  int max_level = 6;
  PatchLayout layout = PatchLayout::quads;
};

[[noreturn]] void settings_error(const Cage& cage, const std::string& what) {
  throw Error("", "", "object '" + cage.name + "': " + what);
}

Resolved resolve(const Cage& cage, const SubdivSettings& s, const TessellationOptions& options) {
  Resolved r;
  r.scheme = s.scheme;
  r.layout = s.scheme == SubdivScheme::loop ? PatchLayout::triangles : PatchLayout::quads;
  r.limit.scheme = s.scheme;
  r.limit.boundary = s.boundary.value_or(cage.interpolate_boundary.value_or(BoundaryInterpolation::edge_and_corner));
  r.limit.face_varying =
      s.face_varying.value_or(cage.face_varying_boundary.value_or(FaceVaryingInterpolation::corners_plus1));
  r.limit.crease_method = s.crease_method.value_or(cage.crease_method.value_or(CreaseMethod::uniform));
  r.limit.smooth_triangles = s.smooth_triangles.value_or(cage.smooth_triangles.value_or(false));
  auto in_range = [](int l) { return l >= 0 && l <= kMaxSubdivLevel; };
  const std::string range = " is outside [0, " + std::to_string(kMaxSubdivLevel) + "]";
  if (s.level && s.max_edge_pixels) settings_error(cage, "set either a subdivision level or max_edge_pixels, not both");
  r.level = s.resolved_level();
  if (!in_range(r.level)) settings_error(cage, "subdivision level " + std::to_string(r.level) + range);
  if (s.max_edge_pixels) {
    r.adaptive = true;
    r.max_edge_pixels = *s.max_edge_pixels;
    r.max_level = s.max_level;
    if (!(r.max_edge_pixels > 0) || !std::isfinite(r.max_edge_pixels))
      settings_error(cage, "max_edge_pixels must be a positive number (got " + format_number(r.max_edge_pixels) + ")");
    if (!in_range(r.max_level)) settings_error(cage, "max_level " + std::to_string(r.max_level) + range);
    if (!options.edge_pixels && s.scheme != SubdivScheme::none)
      settings_error(cage, "adaptive dicing (max_edge_pixels) needs the camera's edge projection");
  }
  return r;
}

void check_or_throw(const Cage& cage, SubdivScheme scheme) {
  ErrorList errors;
  check_cage(cage, scheme, errors);
  errors.throw_if_any();
}

uint64_t none_triangles(const Cage& cage) {
  std::vector<uint8_t> skip = faces_without_surface(cage);
  uint64_t t = 0;
  for (size_t f = 0; f < cage.face_count(); ++f)
    if (!skip[f]) t += cage.face_vertex_counts[f] - 2;
  return t;
}

DicingPlan make_plan(const Cage& cage, const CageEdges& edges, const Resolved& r, const TessellationOptions& options) {
  if (!r.adaptive) return plan_uniform(cage, edges, r.layout, r.level);
  std::vector<float> pixels(edges.edge_count());
  for (size_t e = 0; e < pixels.size(); ++e)
    pixels[e] = options.edge_pixels(cage.positions[edges.v0[e]], cage.positions[edges.v1[e]]);
  return plan_adaptive(cage, edges, r.layout, pixels, r.max_edge_pixels, r.max_level);
}

// why: vertex and site ids are 32-bit; a mesh this large must be split whatever the budget.
constexpr uint64_t kMaxTrianglesPerMesh = uint64_t(1) << 30;

void check_budget(const Cage& cage, const Resolved& r, const DicingPlan& plan, uint64_t max_triangles) {
  max_triangles = std::min(max_triangles, kMaxTrianglesPerMesh);
  if (plan.triangles <= max_triangles) return;
  std::string how;
  if (r.adaptive) {
    int level = 0;
    while ((1u << level) < plan.max_rate) ++level;
    how = "adaptive dicing (max_edge_pixels " + format_number(r.max_edge_pixels) + ", up to level " +
          std::to_string(level) + " of max_level " + std::to_string(r.max_level) + ")";
  } else {
    how = "subdivision level " + std::to_string(r.level);
  }
  throw Error(cage.source, "",
              "object '" + cage.name + "': " + how + " would make an estimated " + std::to_string(plan.triangles) +
                  " triangles, above the budget of " + std::to_string(max_triangles) +
                  " (render.max_triangles); lower the level or raise the budget");
}

}  // namespace

struct Tessellator::Impl {
  std::string name;
  std::vector<Vec3> base_positions;
  SubdivScheme scheme = SubdivScheme::catmull_clark;
  std::unique_ptr<LimitSurface> limit;  // null for scheme `none`
  std::vector<uint32_t> position_site;  // per output vertex (limit) or cage vertex (none)
  std::vector<uint32_t> corner_sites;   // per corner (limit)
  std::vector<uint32_t> indices;
  std::vector<Vec2> corner_uvs;
  TessellationStats stats;

  void build_none(const Cage& cage);
  void build_limit(const Cage& cage, const Resolved& r, const CageEdges& edges, const DicingPlan& plan);
};

void Tessellator::Impl::build_none(const Cage& cage) {
  std::vector<uint8_t> skip = faces_without_surface(cage);
  std::vector<uint32_t> out_of(cage.positions.size(), kNoIndex);
  auto vertex = [&](uint32_t cv) {
    if (out_of[cv] == kNoIndex) {
      out_of[cv] = uint32_t(position_site.size());
      position_site.push_back(cv);
    }
    return out_of[cv];
  };
  const bool uv = !cage.uv_indices.empty();
  size_t offset = 0;
  for (size_t f = 0; f < cage.face_count(); offset += cage.face_vertex_counts[f], ++f) {
    if (skip[f]) continue;
    // Fan from corner 0: the cage is used as is, so its faces should be convex. A fan
    // triangle that repeats a vertex has no area and is left out.
    const uint32_t* v = cage.face_vertex_indices.data() + offset;
    for (uint32_t k = 1; k + 1 < cage.face_vertex_counts[f]; ++k) {
      if (v[0] == v[k] || v[k] == v[k + 1] || v[0] == v[k + 1]) continue;
      for (uint32_t c : {0u, k, k + 1}) {
        indices.push_back(vertex(cage.face_vertex_indices[offset + c]));
        if (uv) corner_uvs.push_back(cage.uvs[cage.uv_indices[offset + c]]);
      }
    }
  }
}

void Tessellator::Impl::build_limit(const Cage& cage, const Resolved& r, const CageEdges& edges,
                                    const DicingPlan& plan) {
  limit = std::make_unique<LimitSurface>(cage, r.limit);
  // Faces to leave out: holes, faces without area (fewer than 3 distinct vertices), and
  // faces OpenSubdiv made no patch for (open boundaries with boundary interpolation `none`).
  std::vector<uint32_t> ptex = ptex_offsets(cage, r.layout);
  std::vector<uint8_t> skip = faces_without_surface(cage);
  for (uint32_t f = 0; f < cage.face_count(); ++f) {
    DERMIS_CHECK(limit->first_ptex(f) == ptex[f]);  // our ptex numbering is OpenSubdiv's
    for (uint32_t p = ptex[f]; p < ptex[f + 1] && !skip[f]; ++p)
      if (!limit->has_patch(p, 0.5f, 0.25f)) skip[f] = 1;
  }
  DicedMesh diced = dice(cage, edges, r.layout, plan, skip, limit->corner_vertices());
  limit->bind(diced.sites);
  std::vector<Vec2> site_uv;
  limit->evaluate_uvs(site_uv);
  if (!site_uv.empty()) {
    corner_uvs.resize(diced.corner_sites.size());
    for (size_t c = 0; c < corner_uvs.size(); ++c) corner_uvs[c] = site_uv[diced.corner_sites[c]];
  }
  for (uint32_t s : diced.position_site) DERMIS_CHECK(s != kNoIndex);
  indices = std::move(diced.indices);
  position_site = std::move(diced.position_site);
  corner_sites = std::move(diced.corner_sites);
  stats.sites = limit->site_count();
  stats.control_points = limit->control_points();
  stats.isolation_level = limit->isolation_level();
}

Tessellator::Tessellator(const Cage& cage, const SubdivSettings& settings, const TessellationOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Resolved r = resolve(cage, settings, options);
  check_or_throw(cage, r.scheme);
  Impl& m = *impl_;
  m.name = cage.name;
  m.base_positions = cage.positions;
  m.scheme = r.scheme;
  if (r.scheme == SubdivScheme::none) {
    DicingPlan plan;
    plan.triangles = none_triangles(cage);
    check_budget(cage, r, plan, options.max_triangles);
    m.build_none(cage);
  } else {
    CageEdges edges = build_cage_edges(cage);
    DicingPlan plan = make_plan(cage, edges, r, options);
    check_budget(cage, r, plan, options.max_triangles);  // before anything large exists
    m.build_limit(cage, r, edges, plan);
    m.stats.min_edge_rate = plan.min_rate;
    m.stats.max_edge_rate = plan.max_rate;
    DERMIS_CHECK(m.indices.size() / 3 <= plan.triangles);  // equal unless faces were dropped
  }
  m.stats.triangles = m.indices.size() / 3;
  m.stats.vertices = m.position_site.size();
  m.stats.static_bytes = (m.indices.size() + m.corner_sites.size() + m.position_site.size()) * sizeof(uint32_t) +
                         m.corner_uvs.size() * sizeof(Vec2) + (m.limit ? m.limit->bytes() : 0);
}

Tessellator::~Tessellator() = default;
Tessellator::Tessellator(Tessellator&&) noexcept = default;
Tessellator& Tessellator::operator=(Tessellator&&) noexcept = default;

uint64_t Tessellator::estimate_triangles(const Cage& cage, const SubdivSettings& settings,
                                         const TessellationOptions& options) {
  Resolved r = resolve(cage, settings, options);
  check_or_throw(cage, r.scheme);
  if (r.scheme == SubdivScheme::none) return none_triangles(cage);
  return make_plan(cage, build_cage_edges(cage), r, options).triangles;
}

void Tessellator::evaluate_step(const std::vector<Vec3>& cage_positions, std::vector<Vec3>& positions,
                                std::vector<Vec3>& corner_normals) const {
  const Impl& m = *impl_;
  if (cage_positions.size() != m.base_positions.size())
    throw Error("", "",
                "object '" + m.name + "': a pose has " + std::to_string(cage_positions.size()) +
                    " positions but the cage has " + std::to_string(m.base_positions.size()) + " vertices");
  for (size_t i = 0; i < cage_positions.size(); ++i)
    if (!is_finite(cage_positions[i]))
      throw Error("", "", "object '" + m.name + "': vertex " + std::to_string(i) + " of a pose is not finite");
  positions.resize(m.position_site.size());
  corner_normals.resize(m.indices.size());
  if (!m.limit) {
    for (size_t v = 0; v < positions.size(); ++v) positions[v] = cage_positions[m.position_site[v]];
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      Vec3 p0 = positions[m.indices[t]], p1 = positions[m.indices[t + 1]], p2 = positions[m.indices[t + 2]];
      corner_normals[t] = corner_normals[t + 1] = corner_normals[t + 2] = normalize(cross(p1 - p0, p2 - p0));
    }
    return;
  }
  std::vector<Vec3> p, n;
  m.limit->evaluate(cage_positions, p, n);
  for (size_t v = 0; v < positions.size(); ++v) positions[v] = p[m.position_site[v]];
  for (size_t c = 0; c < corner_normals.size(); ++c) corner_normals[c] = n[m.corner_sites[c]];
}

TriangleMesh Tessellator::evaluate(const std::vector<Vec3>& cage_positions) const {
  TriangleMesh mesh;
  mesh.name = impl_->name;
  evaluate_step(cage_positions, mesh.positions, mesh.corner_normals);
  mesh.indices = impl_->indices;
  mesh.corner_uvs = impl_->corner_uvs;
  return mesh;
}

TriangleMesh Tessellator::evaluate() const { return evaluate(impl_->base_positions); }

const std::string& Tessellator::name() const { return impl_->name; }
size_t Tessellator::cage_vertex_count() const { return impl_->base_positions.size(); }
const std::vector<uint32_t>& Tessellator::indices() const { return impl_->indices; }
const std::vector<Vec2>& Tessellator::corner_uvs() const { return impl_->corner_uvs; }
TessellationStats Tessellator::stats() const { return impl_->stats; }

}  // namespace dermis

// Limit surface evaluation with OpenSubdiv 3.5's Far API, used as documented:
//  - Far::TopologyRefinerFactory<Far::TopologyDescriptor> with creases, corners, holes and a
//    face-varying UV channel (OpenSubdiv tutorials far/tutorial_2_2 for face-varying data);
//  - RefineAdaptive + Far::PatchTableFactory (Gregory end caps, infinitely-sharp patches,
//    non-linear face-varying patches) and Far::PatchMap to find the sub-patch of a
//    (ptex, u, v); PatchTable::EvaluateBasis for position and derivatives;
//  - per pose, Far::PrimvarRefiner over the (sparse) adaptive levels and
//    PatchTable::ComputeLocalPointValues for the end-cap points, into one buffer laid out
//    as the patch table indexes it: cage vertices, refined levels, local points (the
//    layout of OpenSubdiv's far/tutorial_6).
// why not factorized stencil tables (StencilTableFactory + AppendLocalPointStencilTable,
// as Cycles does): expressed over the cage vertices, stencils of points 4 levels deep near
// extraordinary vertices hold ~20x more weights; on a torus with 1 quad in 7 split they
// took 20 MB and 160 ms to build for 1.3k faces, for no faster a pose.
// Everything topological is built once; a pose costs the level-by-level refinement of the
// control points plus one basis evaluation per site (patch handles are found in bind()).
#include "geometry/subdiv/osd_limit.h"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>

#include "geometry/subdiv/cage_topology.h"
#include "src/core/check.h"
#include "src/core/error.h"

namespace dermis {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

namespace {

/// Primvar types for Far's templated interpolation (Clear/AddWithWeight protocol).
struct OsdPoint {
  float x, y, z;
  void Clear(void* = nullptr) { x = y = z = 0; }
  void AddWithWeight(const OsdPoint& s, float w) {
    x += w * s.x;
    y += w * s.y;
    z += w * s.z;
  }
};
struct OsdUv {
  float u, v;
  void Clear(void* = nullptr) { u = v = 0; }
  void AddWithWeight(const OsdUv& s, float w) {
    u += w * s.u;
    v += w * s.v;
  }
};

// OpenSubdiv reports through process-wide callbacks. Messages go to the thread that is
// inside a LimitSurface constructor (a capture is active there), or to stderr otherwise.
thread_local std::string* t_capture = nullptr;

void on_osd_error(Far::ErrorType, const char* message) {
  if (t_capture)
    t_capture->append(t_capture->empty() ? "" : "; ").append(message ? message : "");
  else
    std::fprintf(stderr, "dermis: OpenSubdiv: %s\n", message ? message : "");
}
void on_osd_warning(const char* message) { on_osd_error(Far::FAR_RUNTIME_ERROR, message); }

void install_osd_callbacks() {
  static std::once_flag once;
  std::call_once(once, [] {
    Far::SetErrorCallback(on_osd_error);
    Far::SetWarningCallback(on_osd_warning);
  });
}

struct Capture {
  std::string text;
  Capture() { t_capture = &text; }
  ~Capture() { t_capture = nullptr; }
};

Sdc::SchemeType sdc_scheme(SubdivScheme s) {
  switch (s) {
    case SubdivScheme::loop:
      return Sdc::SCHEME_LOOP;
    case SubdivScheme::bilinear:
      return Sdc::SCHEME_BILINEAR;
    default:
      return Sdc::SCHEME_CATMARK;
  }
}

Sdc::Options sdc_options(const LimitOptions& o) {
  Sdc::Options s;
  switch (o.boundary) {
    case BoundaryInterpolation::none:
      s.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE);
      break;
    case BoundaryInterpolation::edge:
      s.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
      break;
    case BoundaryInterpolation::edge_and_corner:
      s.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
      break;
  }
  static constexpr Sdc::Options::FVarLinearInterpolation kFvar[] = {
      Sdc::Options::FVAR_LINEAR_NONE,          Sdc::Options::FVAR_LINEAR_CORNERS_ONLY,
      Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1, Sdc::Options::FVAR_LINEAR_CORNERS_PLUS2,
      Sdc::Options::FVAR_LINEAR_BOUNDARIES,    Sdc::Options::FVAR_LINEAR_ALL};
  s.SetFVarLinearInterpolation(kFvar[int(o.face_varying)]);
  s.SetCreasingMethod(o.crease_method == CreaseMethod::chaikin ? Sdc::Options::CREASE_CHAIKIN
                                                               : Sdc::Options::CREASE_UNIFORM);
  s.SetTriangleSubdivision(o.smooth_triangles ? Sdc::Options::TRI_SUB_SMOOTH : Sdc::Options::TRI_SUB_CATMARK);
  return s;
}

// why 3: with Gregory end caps, isolating smooth extraordinary vertices deeper than 3
// changed no figure of the Embree comparison (max deviation at level 5: cube 4.9e-4 at 2,
// 3, 4 and 6; n-gon sheet 1.7e-4 at 3 and 4), while each level costs memory and time
// around every such vertex (irregular torus: 1.1 kB/triangle static at level 1 with 3,
// 1.4 kB with 4, 2.1 kB with 6). Semi-sharp features are isolated to their sharpness
// (up to 10): patches are exact only once a crease has decayed (sharpness-2.5 corner:
// 6.7e-3 with 2 levels, 3.0e-3 with 3).
constexpr int kSmoothIsolation = 3;
constexpr int kMaxIsolation = 10;

float osd_sharpness(float s) { return std::min(s, Sdc::Crease::SHARPNESS_INFINITE); }

/// Whether the derivatives span no reliable tangent plane: one is a thousand times
/// shorter than the other (zero up to rounding, next to a collapsed edge), they are
/// parallel within a milliradian, or not finite.
bool degenerate(Vec3 du, Vec3 dv, Vec3 n) {
  float lu = length_squared(du), lv = length_squared(dv);
  return !(lu > 1e-6f * lv) || !(lv > 1e-6f * lu) || !(length_squared(n) > 1e-6f * lu * lv);
}

int isolation_for(const Cage& cage) {
  float semi = 0;
  for (const Crease& c : cage.creases)
    if (c.sharpness < Sdc::Crease::SHARPNESS_INFINITE) semi = std::max(semi, c.sharpness);
  for (const Corner& c : cage.corners)
    if (c.sharpness < Sdc::Crease::SHARPNESS_INFINITE) semi = std::max(semi, c.sharpness);
  return std::clamp(int(std::ceil(semi)), kSmoothIsolation, kMaxIsolation);
}

/// The isolation depth the base level's sharp corners need: an infinitely sharp vertex
/// with an incident edge that is not infinitely sharp (a corner tag inside a smooth
/// region, a non-manifold vertex OpenSubdiv sharpened) is a cone point, which OpenSubdiv
/// calls an irregular inf-sharp corner and keeps isolating down to the primary level; the
/// end-cap patch left around it there fits the cone poorly. Measured against
/// Far::PrimvarRefiner::Limit on an 6x4 torus with one such corner: limit points one level
/// below the isolation are off by 1.7e-2, 1.1e-2 and 7.3e-3 with 3, 4 and 5 levels (the
/// error halves per level); up to the isolation level they are exact. A corner between
/// sharp edges only is a regular patch corner and needs nothing.
/// why 10, or 6 with non-manifold edges: each level also refines the faces along every
/// non-manifold edge over the edge's whole length (selected at every level, unlike smooth
/// features): catmark_nonman_edges takes 1.3 MB at 3 levels, 5.1 MB at 6 and 69 MB at 10,
/// while a cube with one corner takes 140, 154 and 173 kB.
int corner_isolation(const Far::TopologyLevel& base) {
  bool corner = false, non_manifold_edge = false;
  for (int v = 0; v < base.GetNumVertices() && !corner; ++v) {
    if (!base.IsVertexInfSharp(v)) continue;
    for (int e : base.GetVertexEdges(v))
      if (!base.IsEdgeInfSharp(e)) corner = true;
  }
  if (!corner) return 0;
  for (int e = 0; e < base.GetNumEdges() && !non_manifold_edge; ++e) non_manifold_edge = base.IsEdgeNonManifold(e);
  return non_manifold_edge ? 6 : kMaxIsolation;
}

}  // namespace

struct LimitSurface::Impl {
  std::string name, source;
  size_t cage_vertices = 0;
  int isolation = 0;
  bool triangles = false;  // Loop: triangular patches
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::unique_ptr<const Far::PatchTable> patches;
  std::unique_ptr<Far::PatchMap> map;
  std::unique_ptr<Far::PtexIndices> ptex;
  std::vector<OsdUv> uv_values;  // the cage's, when it has UVs
  struct Bound {
    Far::PatchTable::PatchHandle handle;
    float u, v;
  };
  std::vector<Bound> sites;

  /// Every control point of the patch table from the cage's values: refined levels by
  /// PrimvarRefiner, then the patches' local points.
  template <typename T>
  std::vector<T> control_points(const T* cage, bool face_varying) const {
    size_t refined = face_varying ? size_t(refiner->GetNumFVarValuesTotal(0)) : size_t(refiner->GetNumVerticesTotal());
    size_t local = size_t(face_varying ? patches->GetNumLocalPointsFaceVarying(0) : patches->GetNumLocalPoints());
    std::vector<T> buf(refined + local);
    size_t base = face_varying ? size_t(refiner->GetLevel(0).GetNumFVarValues(0)) : cage_vertices;
    std::copy(cage, cage + base, buf.begin());
    Far::PrimvarRefiner primvar(*refiner);
    T* src = buf.data();
    for (int level = 1; level <= refiner->GetMaxLevel(); ++level) {
      const Far::TopologyLevel& parent = refiner->GetLevel(level - 1);
      T* dst = src + (face_varying ? parent.GetNumFVarValues(0) : parent.GetNumVertices());
      if (face_varying)
        primvar.InterpolateFaceVarying(level, src, dst, 0);
      else
        primvar.Interpolate(level, src, dst);
      src = dst;
    }
    if (local > 0) {
      if (face_varying)
        patches->ComputeLocalPointValuesFaceVarying(buf.data(), buf.data() + refined, 0);
      else
        patches->ComputeLocalPointValues(buf.data(), buf.data() + refined);
    }
    return buf;
  }

  [[noreturn]] void fail(const std::string& what) const { throw Error(source, "", "object '" + name + "': " + what); }
};

LimitSurface::LimitSurface(const Cage& cage, const LimitOptions& options) : impl_(std::make_unique<Impl>()) {
  install_osd_callbacks();
  Impl& m = *impl_;
  m.name = cage.name;
  m.source = cage.source;
  m.cage_vertices = cage.positions.size();
  m.isolation = isolation_for(cage);
  m.triangles = options.scheme == SubdivScheme::loop;
  const bool has_uv = !cage.uv_indices.empty();

  // Topology descriptor over the cage's arrays (Far::Index is int).
  std::vector<int> counts(cage.face_vertex_counts.begin(), cage.face_vertex_counts.end());
  std::vector<int> indices(cage.face_vertex_indices.begin(), cage.face_vertex_indices.end());
  std::vector<int> crease_pairs, corner_vertices, holes;
  std::vector<float> crease_weights, corner_weights;
  for (const Crease& c : cage.creases) {
    crease_pairs.insert(crease_pairs.end(), {int(c.v0), int(c.v1)});
    crease_weights.push_back(osd_sharpness(c.sharpness));
  }
  for (const Corner& c : cage.corners) {
    corner_vertices.push_back(int(c.vertex));
    corner_weights.push_back(osd_sharpness(c.sharpness));
  }
  for (const Hole& h : cage.holes) holes.push_back(int(h.face));
  std::vector<int> uv_indices(cage.uv_indices.begin(), cage.uv_indices.end());
  Far::TopologyDescriptor desc;
  desc.numVertices = int(cage.positions.size());
  desc.numFaces = int(counts.size());
  desc.numVertsPerFace = counts.data();
  desc.vertIndicesPerFace = indices.data();
  desc.numCreases = int(crease_weights.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  desc.numCorners = int(corner_weights.size());
  desc.cornerVertexIndices = corner_vertices.data();
  desc.cornerWeights = corner_weights.data();
  desc.numHoles = int(holes.size());
  desc.holeIndices = holes.data();
  Far::TopologyDescriptor::FVarChannel uv_channel;
  if (has_uv) {
    uv_channel.numValues = int(cage.uvs.size());
    uv_channel.valueIndices = uv_indices.data();
    desc.numFVarChannels = 1;
    desc.fvarChannels = &uv_channel;
  }

  Capture capture;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  m.refiner.reset(Factory::Create(desc, Factory::Options(sdc_scheme(options.scheme), sdc_options(options))));
  if (!m.refiner || !capture.text.empty())
    m.fail("OpenSubdiv rejected the cage: " + (capture.text.empty() ? std::string("no reason given") : capture.text));

  m.isolation = std::max(m.isolation, corner_isolation(m.refiner->GetLevel(0)));
  Far::PatchTableFactory::Options po(unsigned(m.isolation));
  po.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
  po.useInfSharpPatch = true;  // why: exact patches along sharp creases without isolating them
  po.generateVaryingTables = false;
  static const int kUvChannel = 0;
  if (has_uv) {
    po.generateFVarTables = true;
    po.generateFVarLegacyLinearPatches = false;  // smooth UVs per the face-varying rule
    po.numFVarChannels = 1;
    po.fvarChannelIndices = &kUvChannel;
  }
  Far::TopologyRefiner::AdaptiveOptions ao = po.GetRefineAdaptiveOptions();
  ao.SetSecondaryLevel(kSmoothIsolation);  // smooth irregular features stop at 3
  m.refiner->RefineAdaptive(ao);
  m.patches.reset(Far::PatchTableFactory::Create(*m.refiner, po));
  m.map = std::make_unique<Far::PatchMap>(*m.patches);
  m.ptex = std::make_unique<Far::PtexIndices>(*m.refiner);

  if (has_uv) {
    m.uv_values.resize(cage.uvs.size());
    for (size_t i = 0; i < cage.uvs.size(); ++i) m.uv_values[i] = {cage.uvs[i].x, cage.uvs[i].y};
  }
  if (!capture.text.empty()) m.fail("OpenSubdiv failed to build patches: " + capture.text);
}

LimitSurface::~LimitSurface() = default;

bool LimitSurface::has_patch(uint32_t ptex, float u, float v) const {
  return impl_->map->FindPatch(int(ptex), u, v) != nullptr;
}

uint32_t LimitSurface::first_ptex(uint32_t face) const { return uint32_t(impl_->ptex->GetFaceId(int(face))); }

void LimitSurface::bind(const std::vector<LimitSite>& sites) {
  Impl& m = *impl_;
  m.sites.resize(sites.size());
  for (size_t i = 0; i < sites.size(); ++i) {
    const Far::PatchTable::PatchHandle* h = m.map->FindPatch(int(sites[i].ptex), sites[i].u, sites[i].v);
    DERMIS_CHECK(h != nullptr);
    m.sites[i] = {*h, sites[i].u, sites[i].v};
  }
}

size_t LimitSurface::site_count() const { return impl_->sites.size(); }

void LimitSurface::evaluate(const std::vector<Vec3>& cage_positions, std::vector<Vec3>& p, std::vector<Vec3>& n) const {
  const Impl& m = *impl_;
  DERMIS_CHECK(cage_positions.size() == m.cage_vertices);
  std::vector<OsdPoint> src(cage_positions.size());
  for (size_t i = 0; i < src.size(); ++i) src[i] = {cage_positions[i].x, cage_positions[i].y, cage_positions[i].z};
  std::vector<OsdPoint> cv = m.control_points(src.data(), false);

  p.resize(m.sites.size());
  n.resize(m.sites.size());
  // why 20: the largest patch is a Gregory basis patch (20 points); DERMIS_CHECK guards it.
  float w[20], wu[20], wv[20];
  auto eval = [&](const Impl::Bound& b, float u, float v, Vec3& pos, Vec3& du, Vec3& dv) {
    Far::ConstIndexArray idx = m.patches->GetPatchVertices(b.handle);
    DERMIS_CHECK(idx.size() <= 20);
    m.patches->EvaluateBasis(b.handle, u, v, w, wu, wv);
    pos = du = dv = Vec3(0);
    for (int k = 0; k < idx.size(); ++k) {
      const OsdPoint& c = cv[size_t(idx[k])];
      Vec3 q{c.x, c.y, c.z};
      pos += q * w[k];
      du += q * wu[k];
      dv += q * wv[k];
    }
  };
  for (size_t i = 0; i < m.sites.size(); ++i) {
    const Impl::Bound& b = m.sites[i];
    Vec3 du, dv;
    eval(b, b.u, b.v, p[i], du, dv);
    Vec3 nn = cross(du, dv);
    // why: at a degenerate point (a collapsed cage edge, a pole, a cone point) one
    // derivative vanishes, up to rounding noise whose cross product with the other is no
    // normal at all; take the normal a little inside the sub-patch instead, stepping from
    // 1% of the way to its centre (noise grows with the patch's depth, so the step is
    // relative to the sub-patch, not the face).
    if (degenerate(du, dv, nn)) {
      Far::PatchParam param = m.patches->GetPatchParam(b.handle);
      float cu = m.triangles ? 1.0f / 3 : 0.5f, cv = cu;
      if (m.triangles)
        param.UnnormalizeTriangle(cu, cv);
      else
        param.Unnormalize(cu, cv);
      for (float step = 1e-2f; degenerate(du, dv, nn) && step <= 0.64f; step *= 4) {
        Vec3 pp;
        eval(b, b.u + (cu - b.u) * step, b.v + (cv - b.v) * step, pp, du, dv);
        nn = cross(du, dv);
      }
    }
    // why: only a face of zero area has no tangent plane anywhere; any unit vector will do.
    if (!(length_squared(nn) > 0) || !is_finite(nn)) nn = Vec3(0, 0, 1);
    n[i] = normalize(nn);
  }
}

void LimitSurface::evaluate_uvs(std::vector<Vec2>& uv) const {
  const Impl& m = *impl_;
  uv.clear();
  if (m.uv_values.empty()) return;
  std::vector<OsdUv> values = m.control_points(m.uv_values.data(), true);
  uv.resize(m.sites.size());
  float w[20];
  for (size_t i = 0; i < m.sites.size(); ++i) {
    const Impl::Bound& b = m.sites[i];
    Far::ConstIndexArray idx = m.patches->GetPatchFVarValues(b.handle, 0);
    DERMIS_CHECK(idx.size() <= 20);
    m.patches->EvaluateBasisFaceVarying(b.handle, b.u, b.v, w, nullptr, nullptr, nullptr, nullptr, nullptr, 0);
    Vec2 t{0, 0};
    for (int k = 0; k < idx.size(); ++k) t = t + Vec2{values[size_t(idx[k])].u, values[size_t(idx[k])].v} * w[k];
    uv[i] = t;
  }
}

std::vector<uint8_t> LimitSurface::corner_vertices() const {
  const Far::TopologyLevel& base = impl_->refiner->GetLevel(0);
  std::vector<uint8_t> corner(size_t(base.GetNumVertices()), 0);
  for (int v = 0; v < base.GetNumVertices(); ++v)
    corner[size_t(v)] = Sdc::Crease::IsInfinite(base.GetVertexSharpness(v)) ? 1 : 0;
  return corner;
}

std::vector<uint32_t> LimitSurface::base_face_edges() const {
  const Far::TopologyLevel& base = impl_->refiner->GetLevel(0);
  std::vector<uint32_t> out;
  out.reserve(size_t(base.GetNumFaceVertices()));
  for (int f = 0; f < base.GetNumFaces(); ++f)
    for (int e : base.GetFaceEdges(f)) out.push_back(uint32_t(e));
  return out;
}

int LimitSurface::isolation_level() const { return impl_->isolation; }

size_t LimitSurface::control_points() const {
  return size_t(impl_->refiner->GetNumVerticesTotal() + impl_->patches->GetNumLocalPoints());
}

size_t LimitSurface::bytes() const {
  const Impl& m = *impl_;
  // About: the refiner's incidence arrays per level (face-vertices and -edges, edge-vertices
  // and -faces, vertex-faces and -edges with local indices, tags and sharpness), the
  // local-point stencils and patch vertex indices of the patch table, and the sites.
  size_t refiner = 0;
  for (int l = 0; l <= m.refiner->GetMaxLevel(); ++l) {
    const Far::TopologyLevel& t = m.refiner->GetLevel(l);
    refiner += 4 * (4 * size_t(t.GetNumFaceVertices()) + 8 * size_t(t.GetNumEdges()) + 4 * size_t(t.GetNumVertices()));
  }
  // why the <float> accessors: the untemplated ones static_cast a StencilTableReal<float>
  // to StencilTable, which UBSan reports as an invalid downcast.
  auto stencil_bytes = [](const Far::StencilTableReal<float>* t) -> size_t {
    return t ? size_t(t->GetNumStencils()) * 8 + t->GetControlIndices().size() * 4 + t->GetWeights().size() * 4 : 0;
  };
  size_t patches = 0;
  for (int a = 0; a < m.patches->GetNumPatchArrays(); ++a)
    patches +=
        size_t(m.patches->GetNumPatches(a)) * size_t(m.patches->GetPatchArrayDescriptor(a).GetNumControlVertices()) * 4;
  patches += stencil_bytes(m.patches->GetLocalPointStencilTable<float>());
  if (!m.uv_values.empty()) patches += stencil_bytes(m.patches->GetLocalPointFaceVaryingStencilTable<float>(0));
  return refiner + patches + m.sites.size() * sizeof(Impl::Bound);
}

}  // namespace dermis

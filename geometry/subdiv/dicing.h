#pragma once
/// Internal to geometry/subdiv: crack-free dicing of a cage's faces into triangles in
/// their ptex parameter domains, before any limit evaluation.
///
/// Crack-free by construction: every cage edge has ONE segment count (its rate), and the
/// vertices along it are created once and shared by all its faces (two on a manifold edge,
/// any number on a non-manifold one, where OpenSubdiv makes the edge an infinitely sharp
/// crease that every face meets), so neighbouring faces with different rates meet at the
/// same vertices (no T-junctions). An edge OpenSubdiv splits into instances (see
/// CageEdges) is diced once per instance: each face gets its own boundary there. Each face fills its
/// interior with a grid at the largest rate of its edges and stitches the grid to its
/// edges' points, as tessellation shaders stitch a patch's inner ring to its outer
/// edges (Moreton, "Watertight Tessellation using Forward Differencing", HWWS 2001;
/// the D3D11 tessellator's ring stitching). Non-quad faces of the quad schemes are
/// split into one ptex quad per corner, as OpenSubdiv parametrizes them (Far::PtexIndices).

#include <cstdint>
#include <vector>

#include "geometry/subdiv/cage_topology.h"

namespace dermis {

/// A point of the limit surface to evaluate: ptex face and its (u,v) in [0,1]^2 (or the
/// unit triangle for Loop).
struct LimitSite {
  uint32_t ptex = 0;
  float u = 0, v = 0;
};

/// Quad ptex faces (Catmull-Clark, bilinear: n-gons split into n quads) or triangles (Loop).
enum class PatchLayout { quads, triangles };

/// Segments per cage edge and the triangle count they imply (holes excluded).
struct DicingPlan {
  std::vector<uint32_t> edge_rate;
  uint64_t triangles = 0;
  uint32_t min_rate = 1, max_rate = 1;
};

/// Every edge cut into 2^level segments.
DicingPlan plan_uniform(const Cage& cage, const CageEdges& edges, PatchLayout layout, int level);
/// Edge e cut into ceil(edge_pixels[e] / max_edge_pixels) segments, within [1, 2^max_level]
/// (a non-finite length gets the maximum).
DicingPlan plan_adaptive(const Cage& cage, const CageEdges& edges, PatchLayout layout,
                         const std::vector<float>& edge_pixels, float max_edge_pixels, int max_level);

/// First ptex face of each cage face (quads: 1 per quad, n per n-gon; triangles: 1).
std::vector<uint32_t> ptex_offsets(const Cage& cage, PatchLayout layout);

/// The diced topology: output vertices, each with the site its position comes from, and
/// triangles whose corners name a vertex and the site (of the triangle's own face) their
/// normal and uv come from — so creases and uv seams keep one value per side.
struct DicedMesh {
  std::vector<LimitSite> sites;
  std::vector<uint32_t> position_site;  ///< per output vertex
  std::vector<uint32_t> indices;        ///< 3 per triangle, counter-clockwise in (u,v)
  std::vector<uint32_t> corner_sites;   ///< 3 per triangle
};

/// Dice every face whose skip flag is 0 (skip: holes, faces without area, faces OpenSubdiv
/// made no patch for). Triangles that would repeat a vertex are left out. `corner_vertex`
/// (empty, or one flag per cage vertex) marks infinitely sharp corners: a degenerate edge
/// (a face repeating such a vertex) collapses to that vertex's one point instead of being
/// cut into segments, so the faces around a pole fan from one vertex.
DicedMesh dice(const Cage& cage, const CageEdges& edges, PatchLayout layout, const DicingPlan& plan,
               const std::vector<uint8_t>& skip_face, const std::vector<uint8_t>& corner_vertex = {});

}  // namespace dermis

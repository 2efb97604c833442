#pragma once
/// Cages and mesh checks shared by the subdivision tests.

#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/subdiv/cage.h"

namespace dermis::test {

/// Cube [-h,h]^3, 6 quads wound counter-clockwise seen from outside; each face has its own
/// four UVs (every cube edge is a UV seam).
Cage cube_cage(float h = 1);
/// Pentagonal prism: 2 pentagons + 5 quads, closed.
Cage pentagonal_prism_cage();
/// Torus of nu x nv quads (closed, genus 1).
Cage torus_cage(int nu, int nv, float major = 2, float minor = 0.7f);
/// Regular tetrahedron and icosahedron (triangles, centred at the origin).
Cage tetrahedron_cage();
Cage icosahedron_cage();
/// Open height-field sheet: a hexagon ringed by pentagons, quads and triangles, with an
/// open boundary; z = 0.3 sin(x) cos(y).
Cage ngon_sheet_cage();
/// Flat grid [0,nx] x [0,ny] at z = 0 with shared UVs (u,v) = (x/nx, y/ny).
Cage grid_cage(int nx, int ny);

/// A cage of the non-manifold corpus, tests/scenes/meshes/nonmanifold/<name>.obj (see
/// make_nonmanifold.py there), read with read_cage_obj; the object is named `name`.
Cage corpus_cage(const std::string& name);

/// Write `text` to a fresh file in the temp directory; returns its path.
std::string write_temp(const std::string& file_name, const std::string& text);

/// Edge topology of a triangle index buffer.
struct EdgeReport {
  size_t edges = 0;        ///< undirected edges
  size_t open = 0;         ///< used by one triangle
  size_t overused = 0;     ///< used by more than two
  size_t misoriented = 0;  ///< two uses in the same direction
  size_t degenerate = 0;   ///< triangles with a repeated vertex
};
EdgeReport edge_report(const std::vector<uint32_t>& indices);
/// The same after merging vertices closer than eps (a T-junction or a duplicated vertex
/// then shows up as an open edge).
EdgeReport welded_edge_report(const TriangleMesh& mesh, float eps);

}  // namespace dermis::test

#pragma once
/// Internal to geometry/subdiv: the edges of a cage and the checks that turn a bad cage
/// into dermis::Error entries instead of a crash inside OpenSubdiv. Non-manifold edges and
/// vertices, faces that repeat a vertex and neighbours of opposite winding are valid:
/// OpenSubdiv's Far::TopologyRefiner tags them non-manifold and makes them infinitely sharp.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/subdiv/cage.h"
#include "src/core/error.h"

namespace dermis {

inline constexpr uint32_t kNoIndex = 0xffffffffu;

/// Edges of a valid cage exactly as OpenSubdiv's base level has them, in its order: one
/// edge per vertex pair shared by every face that uses it (any number of faces, either
/// direction), except that a degenerate edge (both ends one vertex) belongs to its face
/// alone and a face that uses a pair twice gets a second edge for it.
struct CageEdges {
  std::vector<uint32_t> v0, v1;       ///< endpoints, v0 <= v1 (equal for a degenerate edge)
  std::vector<uint32_t> face_offset;  ///< first face-vertex of each face
  std::vector<uint32_t> face_edge;    ///< per face-vertex k: the edge from corner k to k+1
  std::vector<uint8_t> face_count;    ///< faces on each edge (1 boundary, 2 interior; capped at 255)
  size_t edge_count() const { return v0.size(); }
};

/// Adds errors (at most ~20) for everything that would make the cage unusable: sizes that
/// disagree, faces with < 3 corners, indices out of range, non-finite positions or UVs,
/// Loop on non-triangles (when `scheme` says Loop), tags naming missing vertices, edges or
/// faces, and negative or NaN sharpness. Each entry names the object and the face, edge or tag (and
/// the file and line when the cage came from a file).
void check_cage(const Cage& cage, std::optional<SubdivScheme> scheme, ErrorList& errors);

/// Edges of a cage that passed check_cage.
CageEdges build_cage_edges(const Cage& cage);

/// Per face, 1 if it renders nothing: a hole, or a face with fewer than 3 distinct
/// vertices (its limit surface lies on a curve or a point: all its edges and corners are
/// infinitely sharp there).
std::vector<uint8_t> faces_without_surface(const Cage& cage);

/// A float for messages: shortest form ("0.5", "2", "nan").
std::string format_number(float v);

/// "object 'name': " + what, at the cage's file and the given line (0: none).
void add_cage_error(ErrorList& errors, const Cage& cage, int line, const std::string& what);

}  // namespace dermis

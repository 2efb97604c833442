#include "geometry/subdiv/cage_topology.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

namespace dermis {

namespace {

// why: a broken asset can have millions of bad faces; the first few say what is wrong.
constexpr size_t kMaxErrors = 20;

uint64_t edge_key(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(a) << 32) | b;
}

std::string face_name(size_t f) { return "face " + std::to_string(f); }

int face_line(const Cage& cage, size_t f) { return f < cage.face_lines.size() ? cage.face_lines[f] : 0; }

/// One use of a vertex pair by a face, for sorting.
struct EdgeUse {
  uint64_t key;
  uint32_t face;
};

std::vector<EdgeUse> edge_uses(const Cage& cage) {
  std::vector<EdgeUse> uses;
  uses.reserve(cage.face_vertex_indices.size());
  size_t offset = 0;
  for (size_t f = 0; f < cage.face_count(); ++f) {
    uint32_t n = cage.face_vertex_counts[f];
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t a = cage.face_vertex_indices[offset + k], b = cage.face_vertex_indices[offset + (k + 1) % n];
      uses.push_back({edge_key(a, b), uint32_t(f)});
    }
    offset += n;
  }
  // why: sorted by (key, face) for the binary search of check_tags and a stable error order.
  std::sort(uses.begin(), uses.end(),
            [](const EdgeUse& x, const EdgeUse& y) { return x.key != y.key ? x.key < y.key : x.face < y.face; });
  return uses;
}

bool check_faces(const Cage& cage, std::optional<SubdivScheme> scheme, ErrorList& errors) {
  size_t total = 0;
  for (uint32_t n : cage.face_vertex_counts) total += n;
  if (total != cage.face_vertex_indices.size()) {
    add_cage_error(errors, cage, 0,
                   "face vertex counts add up to " + std::to_string(total) + " but there are " +
                       std::to_string(cage.face_vertex_indices.size()) + " face-vertex indices");
    return false;
  }
  if (cage.face_count() == 0) {
    add_cage_error(errors, cage, 0, "the cage has no faces");
    return false;
  }
  bool ok = true;
  size_t offset = 0;
  const size_t nv = cage.positions.size();
  for (size_t f = 0; f < cage.face_count() && errors.size() < kMaxErrors; ++f) {
    uint32_t n = cage.face_vertex_counts[f];
    const uint32_t* idx = cage.face_vertex_indices.data() + offset;
    offset += n;
    if (n < 3) {
      add_cage_error(errors, cage, face_line(cage, f),
                     face_name(f) + " has " + std::to_string(n) + " vertices (need at least 3)");
      ok = false;
      continue;
    }
    if (scheme == SubdivScheme::loop && n != 3) {
      add_cage_error(errors, cage, face_line(cage, f),
                     face_name(f) + " has " + std::to_string(n) +
                         " vertices: the loop scheme needs triangles (use catmull-clark, or triangulate the cage)");
      ok = false;
    }
    for (uint32_t k = 0; k < n; ++k) {
      if (idx[k] >= nv) {
        add_cage_error(errors, cage, face_line(cage, f),
                       face_name(f) + " references vertex " + std::to_string(idx[k]) + " (0-based) but the cage has " +
                           std::to_string(nv) + " vertices");
        ok = false;
        break;
      }
    }
  }
  return ok;
}

bool check_values(const Cage& cage, ErrorList& errors) {
  bool ok = true;
  for (size_t i = 0; i < cage.positions.size() && errors.size() < kMaxErrors; ++i)
    if (!is_finite(cage.positions[i])) {
      add_cage_error(errors, cage, 0, "vertex " + std::to_string(i) + " has a non-finite position");
      ok = false;
    }
  if (cage.uvs.empty() && cage.uv_indices.empty()) return ok;
  if (cage.uv_indices.size() != cage.face_vertex_indices.size()) {
    add_cage_error(errors, cage, 0,
                   "the cage has " + std::to_string(cage.uv_indices.size()) + " uv indices for " +
                       std::to_string(cage.face_vertex_indices.size()) + " face-vertices (need one each)");
    return false;
  }
  for (size_t i = 0; i < cage.uvs.size() && errors.size() < kMaxErrors; ++i)
    if (!std::isfinite(cage.uvs[i].x) || !std::isfinite(cage.uvs[i].y)) {
      add_cage_error(errors, cage, 0, "uv " + std::to_string(i) + " is not finite");
      ok = false;
    }
  size_t offset = 0;
  for (size_t f = 0; f < cage.face_count() && errors.size() < kMaxErrors; ++f) {
    for (uint32_t k = 0; k < cage.face_vertex_counts[f]; ++k)
      if (cage.uv_indices[offset + k] >= cage.uvs.size()) {
        add_cage_error(errors, cage, face_line(cage, f),
                       face_name(f) + " references uv " + std::to_string(cage.uv_indices[offset + k]) +
                           " but the cage has " + std::to_string(cage.uvs.size()) + " uvs");
        ok = false;
        break;
      }
    offset += cage.face_vertex_counts[f];
  }
  return ok;
}

bool valid_sharpness(float s) { return s >= 0; }  // false for NaN too

void check_tags(const Cage& cage, const std::vector<EdgeUse>& uses, ErrorList& errors) {
  const size_t nv = cage.positions.size();
  for (size_t i = 0; i < cage.creases.size() && errors.size() < kMaxErrors; ++i) {
    const Crease& c = cage.creases[i];
    std::string what = "crease (" + std::to_string(c.v0) + ", " + std::to_string(c.v1) + ")";
    if (c.v0 >= nv || c.v1 >= nv) {
      add_cage_error(errors, cage, c.line, what + " names a vertex beyond the cage's " + std::to_string(nv));
      continue;
    }
    uint64_t key = edge_key(c.v0, c.v1);
    auto it = std::lower_bound(uses.begin(), uses.end(), key, [](const EdgeUse& u, uint64_t k) { return u.key < k; });
    if (it == uses.end() || it->key != key)
      add_cage_error(errors, cage, c.line, what + " names an edge that does not exist in the cage");
    if (!valid_sharpness(c.sharpness))
      add_cage_error(errors, cage, c.line, what + " has sharpness " + format_number(c.sharpness) + " (need >= 0)");
  }
  for (size_t i = 0; i < cage.corners.size() && errors.size() < kMaxErrors; ++i) {
    const Corner& c = cage.corners[i];
    if (c.vertex >= nv)
      add_cage_error(errors, cage, c.line,
                     "corner names vertex " + std::to_string(c.vertex) + " but the cage has " + std::to_string(nv));
    if (!valid_sharpness(c.sharpness))
      add_cage_error(
          errors, cage, c.line,
          "corner " + std::to_string(c.vertex) + " has sharpness " + format_number(c.sharpness) + " (need >= 0)");
  }
  for (size_t i = 0; i < cage.holes.size() && errors.size() < kMaxErrors; ++i)
    if (cage.holes[i].face >= cage.face_count())
      add_cage_error(errors, cage, cage.holes[i].line,
                     "hole names face " + std::to_string(cage.holes[i].face) + " but the cage has " +
                         std::to_string(cage.face_count()) + " faces");
}

}  // namespace

std::string format_number(float v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void add_cage_error(ErrorList& errors, const Cage& cage, int line, const std::string& what) {
  errors.add(cage.source, line > 0 ? std::to_string(line) : "", "object '" + cage.name + "': " + what);
}

void check_cage(const Cage& cage, std::optional<SubdivScheme> scheme, ErrorList& errors) {
  bool faces_ok = check_faces(cage, scheme, errors);
  bool values_ok = check_values(cage, errors);
  (void)values_ok;
  if (!faces_ok) return;  // edges cannot be built from broken faces
  check_tags(cage, edge_uses(cage), errors);
}

std::vector<uint8_t> faces_without_surface(const Cage& cage) {
  std::vector<uint8_t> skip(cage.face_count(), 0);
  for (const Hole& h : cage.holes)
    if (h.face < skip.size()) skip[h.face] = 1;
  size_t offset = 0;
  for (size_t f = 0; f < cage.face_count(); offset += cage.face_vertex_counts[f], ++f) {
    const uint32_t* v = cage.face_vertex_indices.data() + offset;
    const uint32_t n = cage.face_vertex_counts[f];
    uint32_t second = kNoIndex;
    bool third = false;
    for (uint32_t k = 1; k < n && !third; ++k) {
      if (v[k] == v[0] || v[k] == second) continue;
      if (second == kNoIndex)
        second = v[k];
      else
        third = true;
    }
    if (!third) skip[f] = 1;
  }
  return skip;
}

CageEdges build_cage_edges(const Cage& cage) {
  CageEdges edges;
  edges.face_offset.resize(cage.face_count());
  size_t total = 0;
  for (size_t f = 0; f < cage.face_count(); ++f) {
    edges.face_offset[f] = uint32_t(total);
    total += cage.face_vertex_counts[f];
  }
  edges.face_edge.assign(total, kNoIndex);
  std::unordered_map<uint64_t, uint32_t> first_edge;  // vertex pair -> its first edge
  first_edge.reserve(total);
  std::vector<uint32_t> last_face;  // per edge: the last face that used it
  auto new_edge = [&](uint32_t a, uint32_t b) {
    edges.v0.push_back(std::min(a, b));
    edges.v1.push_back(std::max(a, b));
    edges.face_count.push_back(0);
    last_face.push_back(kNoIndex);
    return uint32_t(edges.v0.size() - 1);
  };
  // Edges as OpenSubdiv's Vtr::Level::completeTopologyFromFaceVertices makes them, in the
  // same order: faces in order, corners in order; a degenerate edge (a == b) is always
  // new; a pair already used by this same face gets a new instance; otherwise the pair's
  // first edge is shared, whatever the orientation or the number of faces.
  for (uint32_t f = 0; f < cage.face_count(); ++f) {
    const uint32_t n = cage.face_vertex_counts[f], base = edges.face_offset[f];
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t a = cage.face_vertex_indices[base + k], b = cage.face_vertex_indices[base + (k + 1) % n];
      uint32_t e = kNoIndex;
      if (a != b) {
        auto [it, inserted] = first_edge.try_emplace(edge_key(a, b), kNoIndex);
        if (inserted) it->second = new_edge(a, b);
        e = it->second;
        if (last_face[e] == f) e = new_edge(a, b);
      } else {
        e = new_edge(a, b);
      }
      last_face[e] = f;
      edges.face_count[e] = uint8_t(std::min(255, edges.face_count[e] + 1));
      edges.face_edge[base + k] = e;
    }
  }
  return edges;
}

}  // namespace dermis

#include "tests/subdiv/test_cages.h"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>
#include <unordered_map>

namespace dermis::test {

namespace {

void add_face(Cage& c, std::initializer_list<uint32_t> v) {
  c.face_vertex_counts.push_back(uint32_t(v.size()));
  c.face_vertex_indices.insert(c.face_vertex_indices.end(), v);
}

/// Triangles of a convex, origin-centred point set whose edges have length `edge`.
Cage convex_triangles(const std::string& name, std::vector<Vec3> pts, float edge) {
  Cage c;
  c.name = name;
  c.positions = pts;
  auto close = [&](int a, int b) { return std::abs(length(pts[a] - pts[b]) - edge) < 1e-3f * edge; };
  int n = int(pts.size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int d = b + 1; d < n; ++d)
        if (close(a, b) && close(b, d) && close(a, d)) {
          Vec3 nrm = cross(pts[b] - pts[a], pts[d] - pts[a]);
          if (dot(nrm, pts[a] + pts[b] + pts[d]) > 0)
            add_face(c, {uint32_t(a), uint32_t(b), uint32_t(d)});
          else
            add_face(c, {uint32_t(a), uint32_t(d), uint32_t(b)});
        }
  return c;
}

}  // namespace

Cage cube_cage(float h) {
  Cage c;
  c.name = "cube";
  c.positions = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h}, {-h, -h, h}, {h, -h, h}, {h, h, h}, {-h, h, h}};
  for (auto f : {std::initializer_list<uint32_t>{0, 3, 2, 1},
                 {4, 5, 6, 7},
                 {0, 1, 5, 4},
                 {2, 3, 7, 6},
                 {0, 4, 7, 3},
                 {1, 2, 6, 5}})
    add_face(c, f);
  // Each face gets its own square in a 3x2 atlas: all cube edges are UV seams.
  for (int f = 0; f < 6; ++f) {
    float u0 = float(f % 3) / 3, v0 = float(f / 3) / 2, du = 1.0f / 3 * 0.9f, dv = 0.5f * 0.9f;
    uint32_t b = uint32_t(c.uvs.size());
    c.uvs.insert(c.uvs.end(), {{u0, v0}, {u0 + du, v0}, {u0 + du, v0 + dv}, {u0, v0 + dv}});
    c.uv_indices.insert(c.uv_indices.end(), {b, b + 1, b + 2, b + 3});
  }
  return c;
}

Cage pentagonal_prism_cage() {
  Cage c;
  c.name = "prism";
  for (int z = 0; z < 2; ++z)
    for (int k = 0; k < 5; ++k) {
      float a = 2 * kPi * float(k) / 5;
      c.positions.push_back({std::cos(a), std::sin(a), z ? 1.0f : -1.0f});
    }
  add_face(c, {4, 3, 2, 1, 0});  // bottom, seen from below
  add_face(c, {5, 6, 7, 8, 9});
  for (uint32_t k = 0; k < 5; ++k) add_face(c, {k, (k + 1) % 5, (k + 1) % 5 + 5, k + 5});
  return c;
}

Cage torus_cage(int nu, int nv, float major, float minor) {
  Cage c;
  c.name = "torus";
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      float u = 2 * kPi * float(i) / float(nu), v = 2 * kPi * float(j) / float(nv);
      float r = major + minor * std::cos(v);
      c.positions.push_back({r * std::cos(u), r * std::sin(u), minor * std::sin(v)});
    }
  auto id = [&](int i, int j) { return uint32_t((j % nv) * nu + (i % nu)); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) add_face(c, {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return c;
}

Cage tetrahedron_cage() {
  return convex_triangles("tetrahedron", {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}}, std::sqrt(8.0f));
}

Cage icosahedron_cage() {
  const float p = (1 + std::sqrt(5.0f)) / 2;
  std::vector<Vec3> v;
  for (float a : {-1.0f, 1.0f})
    for (float b : {-p, p}) {
      v.push_back({0, a, b});
      v.push_back({a, b, 0});
      v.push_back({b, 0, a});
    }
  return convex_triangles("icosahedron", v, 2);
}

Cage ngon_sheet_cage() {
  Cage c;
  c.name = "ngon_sheet";
  for (int k = 0; k < 6; ++k) {  // hexagon H0..H5 at radius 1
    float a = 2 * kPi * float(k) / 6;
    c.positions.push_back({std::cos(a), std::sin(a), 0});
  }
  for (int k = 0; k < 12; ++k) {  // outer ring O0..O11 at radius 2.2
    float a = 2 * kPi * float(k) / 12;
    c.positions.push_back({2.2f * std::cos(a), 2.2f * std::sin(a), 0});
  }
  for (auto& q : c.positions) q.z = 0.3f * std::sin(q.x) * std::cos(q.y);
  auto h = [](uint32_t k) { return k % 6; };
  auto o = [](uint32_t k) { return 6 + k % 12; };
  add_face(c, {0, 1, 2, 3, 4, 5});
  for (uint32_t k = 0; k < 6; ++k) {
    if (k % 2 == 0) {
      add_face(c, {h(k + 1), h(k), o(2 * k), o(2 * k + 1), o(2 * k + 2)});  // pentagon
    } else {
      add_face(c, {h(k + 1), h(k), o(2 * k), o(2 * k + 1)});  // quad
      add_face(c, {h(k + 1), o(2 * k + 1), o(2 * k + 2)});    // triangle
    }
  }
  return c;
}

Cage grid_cage(int nx, int ny) {
  Cage c;
  c.name = "grid";
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      c.positions.push_back({float(i), float(j), 0});
      c.uvs.push_back({float(i) / float(nx), float(j) / float(ny)});
    }
  auto id = [&](int i, int j) { return uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      add_face(c, {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      c.uv_indices.insert(c.uv_indices.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return c;
}

Cage corpus_cage(const std::string& name) {
  const char* src = std::getenv("DERMIS_SOURCE");
  std::string dir = std::string(src ? src : ".") + "/tests/scenes/meshes/nonmanifold/";
  return read_cage_obj(dir + name + ".obj", name);
}

std::string write_temp(const std::string& file_name, const std::string& text) {
  auto dir = std::filesystem::temp_directory_path() / ("dermis_subdiv_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string path = (dir / file_name).string();
  std::ofstream(path) << text;
  return path;
}

EdgeReport edge_report(const std::vector<uint32_t>& indices) {
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> uses;  // (lo,hi) -> (forward, backward)
  EdgeReport r;
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    uint32_t v[3] = {indices[t], indices[t + 1], indices[t + 2]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) ++r.degenerate;
    for (int k = 0; k < 3; ++k) {
      uint32_t a = v[k], b = v[(k + 1) % 3];
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      (a < b ? u.first : u.second)++;
    }
  }
  r.edges = uses.size();
  for (const auto& [e, u] : uses) {
    int n = u.first + u.second;
    if (n == 1)
      ++r.open;
    else if (n > 2)
      ++r.overused;
    else if (u.first != 1)
      ++r.misoriented;
  }
  return r;
}

EdgeReport welded_edge_report(const TriangleMesh& mesh, float eps) {
  // Quantize to cells of size eps; vertices in the same or a neighbouring cell merge.
  std::unordered_map<uint64_t, uint32_t> cell_rep;
  std::vector<uint32_t> rep(mesh.positions.size());
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return (uint64_t(x & 0x1fffff) << 42) | (uint64_t(y & 0x1fffff) << 21) | uint64_t(z & 0x1fffff);
  };
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    Vec3 p = mesh.positions[i] / eps;
    int64_t x = int64_t(std::floor(p.x)), y = int64_t(std::floor(p.y)), z = int64_t(std::floor(p.z));
    uint32_t found = uint32_t(i);
    for (int dx = -1; dx <= 1 && found == i; ++dx)
      for (int dy = -1; dy <= 1 && found == i; ++dy)
        for (int dz = -1; dz <= 1 && found == i; ++dz) {
          auto it = cell_rep.find(key(x + dx, y + dy, z + dz));
          if (it != cell_rep.end() && length(mesh.positions[it->second] - mesh.positions[i]) < eps) found = it->second;
        }
    rep[i] = found;
    if (found == i) cell_rep.emplace(key(x, y, z), uint32_t(i));
  }
  std::vector<uint32_t> welded(mesh.indices.size());
  for (size_t k = 0; k < welded.size(); ++k) welded[k] = rep[mesh.indices[k]];
  return edge_report(welded);
}

}  // namespace dermis::test

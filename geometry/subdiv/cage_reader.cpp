// OBJ subdivision cages: the records come from the shared strict reader (geometry/obj_file.h);
// this file turns them into a Cage and applies the `t` tags. Tag meanings follow
// OpenSubdiv's regression/common/far_utils.h; `crease` takes a chain of vertices as
// RenderMan does (edges v0-v1, v1-v2, ...; one sharpness or one per edge).
#include <cmath>
#include <limits>
#include <sstream>

#include "geometry/obj_file.h"
#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/cage_topology.h"
#include "src/core/error.h"

namespace dermis {

namespace {

/// Errors of one file: its path, and "object 'name': ".
struct FileErrors {
  std::string path, prefix;
  ErrorList list;
  void add(int line, const std::string& msg) { list.add(path, line > 0 ? std::to_string(line) : "", prefix + msg); }
};

/// One `t` record: name, counts and the values.
struct Tag {
  std::string name;
  std::vector<uint32_t> ints;
  std::vector<double> floats;
  std::vector<std::string> strings;
};

bool parse_tag(int ln, const std::vector<std::string>& tok, Tag& tag, FileErrors& errors) {
  auto parse_index = [](const std::string& s, uint32_t& v) {
    std::optional<uint32_t> x = parse_obj_uint(s);
    if (x) v = *x;
    return x.has_value();
  };
  auto fail = [&](const std::string& msg) {
    errors.add(ln, msg);
    return false;
  };
  if (!tok.empty() && (tok[0] == "vertexedit" || tok[0] == "edgeedit" || tok[0] == "faceedit"))
    return fail("tag '" + tok[0] +
                "': hierarchical edits are not supported: OpenSubdiv 3 has no hierarchical edits; bake the "
                "edit into the cage");
  if (tok.size() < 2) return fail("tag needs a name and counts (t name nints/nfloats/nstrings ...)");
  tag.name = tok[0];
  uint32_t counts[3] = {0, 0, 0};
  std::istringstream cs(tok[1]);
  std::string part;
  int k = 0;
  for (; std::getline(cs, part, '/'); ++k)
    if (k >= 3 || !parse_index(part, counts[k]))
      return fail("tag '" + tag.name + "' has bad counts \"" + tok[1] + "\"");
  size_t need = size_t(counts[0]) + counts[1] + counts[2];
  if (tok.size() - 2 != need)
    return fail("tag '" + tag.name + "' announces " + std::to_string(need) + " values (" + tok[1] + ") but has " +
                std::to_string(tok.size() - 2));
  size_t at = 2;
  for (uint32_t i = 0; i < counts[0]; ++i, ++at) {
    uint32_t v;
    if (!parse_index(tok[at], v))
      return fail("tag '" + tag.name + "': \"" + tok[at] + "\" is not a non-negative integer index");
    tag.ints.push_back(v);
  }
  for (uint32_t i = 0; i < counts[1]; ++i, ++at) {
    std::optional<double> v = parse_obj_number(tok[at]);
    if (!v || std::isnan(*v)) return fail("tag '" + tag.name + "': \"" + tok[at] + "\" is not a number");
    tag.floats.push_back(*v);
  }
  for (uint32_t i = 0; i < counts[2]; ++i, ++at) tag.strings.push_back(tok[at]);
  return true;
}

float sharpness_value(double s) { return s > 1e30 ? std::numeric_limits<float>::infinity() : float(s); }

/// Apply one tag to the cage; errors name the line.
void apply_tag(int ln, const Tag& t, Cage& cage, FileErrors& errors) {
  auto fail = [&](const std::string& msg) { errors.add(ln, "tag '" + t.name + "': " + msg); };
  auto one_int = [&](uint32_t max) -> std::optional<uint32_t> {
    if (t.ints.size() != 1 || !t.floats.empty() || !t.strings.empty()) {
      fail("expects one integer (1/0/0)");
      return std::nullopt;
    }
    if (t.ints[0] > max) {
      fail("value " + std::to_string(t.ints[0]) + " is out of range 0.." + std::to_string(max));
      return std::nullopt;
    }
    return t.ints[0];
  };
  if (t.name == "crease") {
    if (t.ints.size() < 2 || !(t.floats.size() == 1 || t.floats.size() == t.ints.size() - 1) || !t.strings.empty())
      return fail("expects a chain of n >= 2 vertices and 1 or n-1 sharpness values (e.g. 2/1/0 v0 v1 s)");
    for (size_t i = 0; i + 1 < t.ints.size(); ++i)
      cage.creases.push_back(
          {t.ints[i], t.ints[i + 1], sharpness_value(t.floats.size() == 1 ? t.floats[0] : t.floats[i]), ln});
  } else if (t.name == "corner") {
    if (t.ints.empty() || !(t.floats.size() == 1 || t.floats.size() == t.ints.size()) || !t.strings.empty())
      return fail("expects n >= 1 vertices and 1 or n sharpness values (e.g. 1/1/0 v s)");
    for (size_t i = 0; i < t.ints.size(); ++i)
      cage.corners.push_back({t.ints[i], sharpness_value(t.floats.size() == 1 ? t.floats[0] : t.floats[i]), ln});
  } else if (t.name == "hole") {
    if (t.ints.empty() || !t.floats.empty() || !t.strings.empty()) return fail("expects face indices (e.g. 1/0/0 f)");
    for (uint32_t f : t.ints) cage.holes.push_back({f, ln});
  } else if (t.name == "interpolateboundary") {
    // OpenSubdiv's numbering: 0 none, 1 edge-and-corner, 2 edge only.
    static constexpr BoundaryInterpolation kMap[] = {
        BoundaryInterpolation::none, BoundaryInterpolation::edge_and_corner, BoundaryInterpolation::edge};
    if (auto v = one_int(2)) cage.interpolate_boundary = kMap[*v];
  } else if (t.name == "facevaryingboundary" || t.name == "facevaryinginterpolateboundary") {
    if (auto v = one_int(5)) cage.face_varying_boundary = FaceVaryingInterpolation(*v);  // same order as Sdc
  } else if (t.name == "creasemethod") {
    if (t.strings.size() != 1 || !t.ints.empty() || !t.floats.empty())
      return fail("expects one string (0/0/1 chaikin)");
    const std::string& s = t.strings[0];
    if (s == "chaikin")
      cage.crease_method = CreaseMethod::chaikin;
    else if (s == "uniform" || s == "normal")
      cage.crease_method = CreaseMethod::uniform;
    else
      fail("unknown method \"" + s + "\" (uniform, normal or chaikin)");
  } else if (t.name == "smoothtriangles") {
    if (t.strings.size() != 1 || !t.ints.empty() || !t.floats.empty()) return fail("expects one string (0/0/1 smooth)");
    if (t.strings[0] == "smooth")
      cage.smooth_triangles = true;
    else if (t.strings[0] == "catmark")
      cage.smooth_triangles = false;
    else
      fail("unknown rule \"" + t.strings[0] + "\" (smooth or catmark)");
  } else {
    fail(
        "unknown tag (known: crease, corner, hole, interpolateboundary, facevaryingboundary, creasemethod, "
        "smoothtriangles)");
  }
}

}  // namespace

Cage read_cage_obj(const std::string& path, const std::string& name) {
  const std::string prefix = "object '" + name + "': ";
  ObjFile obj = read_obj_file(path, prefix);
  Cage cage;
  cage.name = name;
  cage.source = path;
  cage.positions = std::move(obj.positions);
  cage.face_vertex_counts = std::move(obj.face_sizes);
  cage.face_vertex_indices = std::move(obj.position_indices);
  cage.face_lines = std::move(obj.face_lines);
  if (!obj.uv_indices.empty()) {
    cage.uvs = std::move(obj.uvs);
    cage.uv_indices = std::move(obj.uv_indices);
  }
  FileErrors errors{path, prefix, {}};
  for (const ObjTag& t : obj.tags) {
    Tag tag;
    if (parse_tag(t.line, t.tokens, tag, errors)) apply_tag(t.line, tag, cage, errors);
  }
  errors.list.throw_if_any();
  check_cage(cage, std::nullopt, errors.list);
  errors.list.throw_if_any();
  return cage;
}

std::vector<Vec3> read_cage_positions(const std::string& path) {
  return std::move(read_obj_file(path, "", ObjRecords::positions_only).positions);
}

}  // namespace dermis

#pragma once
/// The one Wavefront OBJ reader of Dermis, shared by plain triangle meshes (read_obj) and
/// subdivision cages (read_cage_obj): it parses the polygonal subset of the format
/// (Wavefront "Advanced Visualizer" appendix B1, "Object Files (.obj)") strictly and
/// returns the records as they are, 0-based; turning them into triangles or a cage is the
/// caller's job.
///
/// Records and the policy for each:
///  - `v x y z` (an optional `w`, or an `r g b` vertex colour, is checked and ignored);
///    `vt u [v [w]]` (v defaults to 0, w ignored); `vn x y z`. Every value must be a
///    finite number that fits a float (no "nan", "inf", 1e39).
///  - `f` with corners `v`, `v/vt`, `v//vn` or `v/vt/vn`; one form per face. Indices are
///    1-based, or negative for "relative to the last record so far" (-1 = the previous
///    `v`); 0, an index that does not fit 32 bits, or one past the records is an error.
///  - `t name ...` (subdivision tags) are kept verbatim, with their line, for the cage
///    reader; plain meshes ignore them.
///  - `o`, `g`, `s`, `mg`, `usemtl`, `mtllib`, `l`, `p` and the display attributes
///    (`bevel`, `c_interp`, `d_interp`, `lod`, `maplib`, `usemap`, `shadow_obj`,
///    `trace_obj`, `ctech`, `stech`) are ignored: all groups form one mesh, materials come
///    from the shot, smoothing comes from `vn` (or the limit surface), lines and points
///    are not surfaces.
///  - free-form geometry (`vp`, `cstype`, `deg`, `bmat`, `step`, `curv`, `curv2`, `surf`,
///    `parm`, `trim`, `hole`, `scrv`, `sp`, `end`, `con`) and any other keyword are errors.
///  - `#` starts a comment anywhere on a line; a `\` at the end of a line continues it
///    on the next; CRLF line ends are accepted.
///
/// Only regular files are read (a directory, FIFO or device is an error, never a wait).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/vec.h"

namespace dermis {

/// A `t` record: its line and the tokens after `t`.
struct ObjTag {
  int line = 0;
  std::vector<std::string> tokens;
};

struct ObjFile {
  std::string path;
  std::vector<Vec3> positions;             ///< `v`
  std::vector<Vec2> uvs;                   ///< `vt`
  std::vector<Vec3> normals;               ///< `vn`
  std::vector<uint32_t> face_sizes;        ///< corners per `f` record, in file order
  std::vector<uint32_t> position_indices;  ///< 0-based, one per corner
  std::vector<uint32_t> uv_indices;        ///< empty (no face has `vt` indices) or one per corner
  std::vector<uint32_t> normal_indices;    ///< empty (no face has `vn` indices) or one per corner
  std::vector<int> face_lines;             ///< source line of each face
  std::vector<ObjTag> tags;                ///< `t` records, in file order
  size_t face_count() const { return face_sizes.size(); }
};

/// The most corners accepted in one face (OpenSubdiv's valence limit, 2^16 - 1).
inline constexpr uint32_t kMaxObjFaceCorners = 65535;

enum class ObjRecords {
  all,             ///< every record, checked as described above
  positions_only,  ///< only the `v` records (one pose of a sequence); other lines are skipped
};

/// Reads and checks an OBJ file. Throws dermis::Error with every problem found (at most
/// 20), each at the file and "line:column" and prefixed with `prefix` (e.g. "object 'x': "):
/// the file missing or not a regular file, a bad number or index, an unknown or free-form
/// record, a face with fewer than 3 or more than kMaxObjFaceCorners corners, mixed index
/// forms within a face, `vt` or `vn` indices on some faces but not others, or (with
/// ObjRecords::all) a file without faces.
ObjFile read_obj_file(const std::string& path, const std::string& prefix, ObjRecords records = ObjRecords::all);

/// A whole token as a number, locale-independent ("1.5", "+2", "-3e-2", "inf", "nan");
/// nullopt for anything else. Values beyond the double range are +-inf, below it 0.
std::optional<double> parse_obj_number(std::string_view s);
/// A whole token as a decimal integer in [0, 4294967294]; nullopt for anything else,
/// including a value that does not fit (never wrapped).
std::optional<uint32_t> parse_obj_uint(std::string_view s);

}  // namespace dermis

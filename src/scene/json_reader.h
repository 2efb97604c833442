#pragma once
/// Internal to src/scene (includes nlohmann-json; never include it from a public header).
/// Strict, typed reads of a parsed JSON document that report every problem to an
/// ErrorList at its JSON pointer instead of throwing, so that one pass over a shot file
/// finds all of its errors.

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "src/core/error.h"
#include "src/core/rgb.h"
#include "src/core/transform.h"
#include "src/core/vec.h"

namespace dermis::scene_detail {

/// Objects keep the file's key order (materials are listed in the order they were written).
using Json = nlohmann::ordered_json;

/// Parse `text`; on malformed JSON adds one error at "line:col" and returns nullopt.
/// Duplicate keys (which JSON parsers silently collapse) are reported at their pointer.
std::optional<Json> parse_json(std::string_view text, const std::string& file, ErrorList& errors);

/// A number for messages, printf "%g" ("1e+12", "0.5").
std::string format_number(double v);

/// Escape one reference token of a JSON pointer (RFC 6901: '~' -> "~0", '/' -> "~1").
std::string pointer_token(std::string_view key);

/// The allowed-key closest to `key` by edit distance, if it is close enough to be a
/// plausible typo (case-insensitive equality always is).
std::optional<std::string> nearest(std::string_view key, const std::vector<std::string>& candidates);

/// A closed/open interval for numeric checks, printed as ">= 1", "in (0, 180)", ...
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  /// Why the range is what it is, printed after it ("must be in [a, b] (<why>), got x").
  const char* why = nullptr;
  bool contains(double v) const;
  std::string describe() const;
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true}; }
  static Range closed(double lo, double hi) { return {lo, hi}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  Range because(const char* reason) const {
    Range r = *this;
    r.why = reason;
    return r;
  }
  /// A coordinate of a position (limits::kMaxCoordinate).
  static Range coordinate();
  /// A positive length or distance (limits::kMinLength .. kMaxCoordinate).
  static Range length();
};

/// "a string \"abc\"", "an array of 3 elements", "1.5": what the user wrote, briefly.
std::string describe_value(const Json& v);

class Reader {
 public:
  Reader(std::string file, std::filesystem::path base_dir, ErrorList& errors)
      : file_(std::move(file)), base_dir_(std::move(base_dir)), errors_(errors) {}

  /// Collects at most kMaxCollected errors and counts the rest (a file of a million bad keys
  /// under a deep pointer must not hold a million copies of it).
  void error(const std::string& ptr, std::string message) {
    if (errors_.size() < kMaxCollected)
      errors_.add(file_, ptr, std::move(message));
    else
      ++dropped_;
  }
  size_t error_count() const { return errors_.size() + dropped_; }
  /// Errors found beyond kMaxCollected.
  size_t dropped() const { return dropped_; }
  static constexpr size_t kMaxCollected = 1000;
  const std::string& file() const { return file_; }

  /// True if `v` is an object; otherwise reports "expected <what>".
  bool expect_object(const Json& v, const std::string& ptr);
  bool expect_array(const Json& v, const std::string& ptr);
  /// Reports every key of `obj` not in `allowed`, suggesting the nearest valid one.
  /// `context` names the object in messages ("a quad light"); keys in `elsewhere` are valid
  /// for a sibling variant and get a "only valid for ..." note from `elsewhere_note`.
  void check_keys(const Json& obj, const std::string& ptr, const std::vector<std::string>& allowed,
                  const std::string& context = "", const std::vector<std::string>& elsewhere = {},
                  const std::string& elsewhere_note = "");
  /// The member `key` of `obj` (an object) or null; `child` receives its pointer.
  const Json* member(const Json& obj, const std::string& ptr, const std::string& key, std::string& child);
  /// Like member(), but a missing key is an error.
  const Json* required(const Json& obj, const std::string& ptr, const std::string& key, std::string& child);

  // Scalar reads: on success store into `out` and return true; on failure report and leave
  // `out` untouched (it keeps its default).
  bool read_number(const Json& v, const std::string& ptr, double& out, Range r = {});
  bool read_float(const Json& v, const std::string& ptr, float& out, Range r = {});
  /// Integers (an integral float such as 16.0 is accepted, as JSON Schema does).
  bool read_int64(const Json& v, const std::string& ptr, int64_t& out, Range r = {});
  bool read_int(const Json& v, const std::string& ptr, int& out, Range r = {});
  bool read_uint64(const Json& v, const std::string& ptr, uint64_t& out);
  bool read_bool(const Json& v, const std::string& ptr, bool& out);
  bool read_string(const Json& v, const std::string& ptr, std::string& out, bool allow_empty = false);
  /// One of `names`; stores its index. Reports the valid names and a near miss.
  bool read_enum(const Json& v, const std::string& ptr, const std::vector<std::string>& names, int& out,
                 const std::string& what);

  /// An array of exactly `n` numbers, each in `r` (errors point at the element).
  bool read_numbers(const Json& v, const std::string& ptr, size_t n, std::vector<double>& out, Range r = {});
  bool read_vec3(const Json& v, const std::string& ptr, Vec3& out, Range r = {});
  /// A position: three coordinates in Range::coordinate().
  bool read_position(const Json& v, const std::string& ptr, Vec3& out) {
    return read_vec3(v, ptr, out, Range::coordinate());
  }
  /// A direction: three numbers, not all zero (normalized in double precision, so that a
  /// tiny but non-zero vector is still a direction).
  bool read_direction(const Json& v, const std::string& ptr, Vec3& out, const std::string& what);
  /// A colour: [r, g, b] or one number for a grey; each component in `r`.
  bool read_rgb(const Json& v, const std::string& ptr, Rgb& out, Range r);
  /// 16 numbers, row-major; must be affine and invertible, with its translation in
  /// Range::coordinate() and each column of its 3x3 part of a length in [kMinLength,
  /// kMaxScale].
  bool read_matrix(const Json& v, const std::string& ptr, Transform& out);

  /// A path as written, resolved relative to the shot file's directory.
  std::string resolve(const std::string& path) const;
  /// A path key that must name an existing regular file; stores the resolved path.
  bool read_existing_file(const Json& v, const std::string& ptr, std::string& out, const std::string& what);

 private:
  bool check_range(const std::string& ptr, double v, const Range& r, const Json& original);

  std::string file_;
  std::filesystem::path base_dir_;
  ErrorList& errors_;
  size_t dropped_ = 0;
};

}  // namespace dermis::scene_detail

#include "src/scene/json_reader.h"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "src/scene/limits.h"

namespace dermis::scene_detail {

namespace {

/// nlohmann reports the number of bytes read when it failed; editors want line:col.
/// Same counting as nlohmann's own message: the failing byte's line, 1-based column.
std::string line_col(std::string_view text, size_t byte) {
  size_t end = std::min(byte, text.size());
  size_t line = 1, line_start = 0;
  for (size_t i = 0; i < end; ++i)
    if (text[i] == '\n') ++line, line_start = i + 1;
  // why: an error on the newline itself would be column 0; call it column 1.
  size_t col = std::max<size_t>(byte > line_start ? byte - line_start : 0, 1);
  return std::to_string(line) + ":" + std::to_string(col);
}

/// nlohmann's what() is "[json.exception.parse_error.101] parse error at line 2, column 5:
/// syntax error ..."; keep only the part after the position (we print our own).
std::string parse_message(const std::string& what) {
  size_t col = what.find("column ");
  size_t colon = what.find(": ", col == std::string::npos ? 0 : col);
  if (colon != std::string::npos) return what.substr(colon + 2);
  size_t bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

/// Tracks the JSON pointer of the value being parsed, to report duplicate keys.
struct PointerTracker {
  struct Frame {
    bool array = false;
    std::string ptr;
    size_t next_index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  std::vector<std::pair<std::string, std::string>> duplicates;  // pointer, key
  size_t more_duplicates = 0;

  std::string child_ptr() const {
    if (stack.empty()) return "";
    const Frame& f = stack.back();
    return f.ptr + "/" + (f.array ? std::to_string(f.next_index) : pointer_token(f.key));
  }
  void element_done() {
    if (!stack.empty() && stack.back().array) ++stack.back().next_index;
  }
  bool on_event(Json::parse_event_t event, const Json& parsed) {
    using E = Json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start: {
        Frame f;
        f.array = event == E::array_start;
        f.ptr = child_ptr();
        stack.push_back(std::move(f));
        break;
      }
      case E::object_end:
      case E::array_end:
        if (!stack.empty()) stack.pop_back();
        element_done();
        break;
      case E::key:
        if (!stack.empty()) {
          stack.back().key = parsed.get<std::string>();
          if (!stack.back().keys.insert(stack.back().key).second) {
            // why a cap: each entry holds a pointer that may be long; count the others.
            if (duplicates.size() < 100)
              duplicates.emplace_back(child_ptr(), stack.back().key);
            else
              ++more_duplicates;
          }
        }
        break;
      case E::value:
        element_done();
        break;
    }
    return true;
  }
};

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

/// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

/// One linear pass over the raw text, before parsing: refuses nesting deeper than
/// kMaxJsonDepth, objects of more than kMaxObjectMembers members and strings longer than
/// kMaxStringBytes at the line:col where the limit is crossed. Brackets and commas inside
/// strings do not count; a malformed file passes on to the parser, which reports it.
bool check_limits(std::string_view text, const std::string& file, ErrorList& errors) {
  int depth = 0;
  // Per open bracket: whether it is an object, and its members so far (commas + 1).
  std::vector<std::pair<bool, int>> open;
  bool in_string = false, escaped = false;
  size_t string_start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      if (in_string && i - string_start > limits::kMaxStringBytes) {
        errors.add(file, line_col(text, string_start + 1),
                   "string longer than " + std::to_string(limits::kMaxStringBytes) + " bytes (the longest allowed)");
        return false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      string_start = i;
    } else if (c == '[' || c == '{') {
      if (++depth > limits::kMaxJsonDepth) {
        errors.add(file, line_col(text, i + 1),
                   "arrays and objects nested deeper than " + std::to_string(limits::kMaxJsonDepth) +
                       " levels (the deepest allowed)");
        return false;
      }
      open.emplace_back(c == '{', 1);
    } else if (c == ']' || c == '}') {
      --depth;
      if (!open.empty()) open.pop_back();
    } else if (c == ',' && !open.empty() && open.back().first && ++open.back().second > limits::kMaxObjectMembers) {
      errors.add(
          file, line_col(text, i + 1),
          "an object with more than " + std::to_string(limits::kMaxObjectMembers) + " members (the most allowed)");
      return false;
    }
  }
  return true;
}

}  // namespace

std::optional<Json> parse_json(std::string_view text, const std::string& file, ErrorList& errors) {
  if (!check_limits(text, file, errors)) return std::nullopt;
  PointerTracker tracker;
  try {
    Json j = Json::parse(text, [&](int, Json::parse_event_t e, Json& parsed) { return tracker.on_event(e, parsed); });
    for (const auto& [p, key] : tracker.duplicates)
      errors.add(file, p, "duplicate key \"" + key + "\" (the last one would silently win)");
    if (tracker.more_duplicates)
      errors.add(file, "", "and " + std::to_string(tracker.more_duplicates) + " more duplicate keys");
    return j;
  } catch (const Json::parse_error& e) {
    errors.add(file, line_col(text, e.byte), parse_message(e.what()));
  } catch (const Json::exception& e) {
    // A number too large for a double ("number overflow parsing '1e400'") carries no
    // position: find the quoted token in the text instead.
    std::string what = parse_message(e.what()), loc;
    size_t a = what.find('\''), b = what.rfind('\'');
    if (a != std::string::npos && b > a + 1)
      if (size_t at = text.find(what.substr(a + 1, b - a - 1)); at != std::string_view::npos)
        loc = line_col(text, at + 1);
    errors.add(file, loc, what);
  }
  return std::nullopt;
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string pointer_token(std::string_view key) {
  std::string s;
  for (char c : key) {
    if (c == '~')
      s += "~0";
    else if (c == '/')
      s += "~1";
    else
      s += c;
  }
  return s;
}

std::optional<std::string> nearest(std::string_view key, const std::vector<std::string>& candidates) {
  std::string k = lower(key);
  // why: longer names tolerate more typos; a 3-letter key with 2 edits is a different word.
  size_t max_d = k.size() <= 3 ? 1 : (k.size() <= 6 ? 2 : 3);
  std::optional<std::string> best;
  size_t best_d = max_d + 1;
  for (const std::string& c : candidates) {
    size_t d = edit_distance(k, lower(c));
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

bool Range::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

Range Range::coordinate() {
  return closed(-limits::kMaxCoordinate, limits::kMaxCoordinate).because("the largest coordinate Dermis traces");
}

Range Range::length() {
  return closed(limits::kMinLength, limits::kMaxCoordinate).because("the lengths Dermis represents");
}

std::string Range::describe() const {
  bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
           (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + format_number(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + format_number(hi);
  return "a number";
}

std::string describe_value(const Json& v) {
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return "string \"" + s + "\"";
  }
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + (v.size() == 1 ? " element" : " elements");
  if (v.is_object()) return "an object";
  return v.dump();  // number, true, false, null
}

bool Reader::expect_object(const Json& v, const std::string& ptr) {
  if (v.is_object()) return true;
  error(ptr, "expected an object, got " + describe_value(v));
  return false;
}

bool Reader::expect_array(const Json& v, const std::string& ptr) {
  if (v.is_array()) return true;
  error(ptr, "expected an array, got " + describe_value(v));
  return false;
}

void Reader::check_keys(const Json& obj, const std::string& ptr, const std::vector<std::string>& allowed,
                        const std::string& context, const std::vector<std::string>& elsewhere,
                        const std::string& elsewhere_note) {
  for (const auto& [key, value] : obj.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string where = context.empty() ? "" : " for " + context;
    std::string p = ptr + "/" + pointer_token(key);
    if (std::find(elsewhere.begin(), elsewhere.end(), key) != elsewhere.end()) {
      error(p, "key \"" + key + "\" is not valid" + where + " (" + elsewhere_note + ")");
    } else if (auto near = nearest(key, allowed)) {
      error(p, "unknown key \"" + key + "\"" + where + " (did you mean \"" + *near + "\"?)");
    } else {
      error(p, "unknown key \"" + key + "\"" + where + " (valid: " + join(allowed) + ")");
    }
  }
}

const Json* Reader::member(const Json& obj, const std::string& ptr, const std::string& key, std::string& child) {
  child = ptr + "/" + pointer_token(key);
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const Json* Reader::required(const Json& obj, const std::string& ptr, const std::string& key, std::string& child) {
  const Json* v = member(obj, ptr, key, child);
  if (!v) error(ptr, "missing required key \"" + key + "\"");
  return v;
}

bool Reader::check_range(const std::string& ptr, double v, const Range& r, const Json& original) {
  if (r.contains(v)) return true;
  error(ptr, "must be " + r.describe() + (r.why ? std::string(" (") + r.why + ")" : "") + ", got " + original.dump());
  return false;
}

bool Reader::read_number(const Json& v, const std::string& ptr, double& out, Range r) {
  if (!v.is_number()) {
    error(ptr, "expected a number, got " + describe_value(v));
    return false;
  }
  double d = v.get<double>();
  if (!check_range(ptr, d, r, v)) return false;
  out = d;
  return true;
}

bool Reader::read_float(const Json& v, const std::string& ptr, float& out, Range r) {
  double d;
  if (!read_number(v, ptr, d, r)) return false;
  if (std::abs(d) > double(FLT_MAX)) {
    error(ptr, "number " + v.dump() + " is too large (single precision)");
    return false;
  }
  out = float(d);
  return true;
}

bool Reader::read_int64(const Json& v, const std::string& ptr, int64_t& out, Range r) {
  int64_t i = 0;
  if (v.is_number_unsigned()) {
    uint64_t u = v.get<uint64_t>();
    if (u > uint64_t(std::numeric_limits<int64_t>::max())) {
      error(ptr, "integer " + v.dump() + " is too large");
      return false;
    }
    i = int64_t(u);
  } else if (v.is_number_integer()) {
    i = v.get<int64_t>();
  } else if (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() &&
             std::abs(v.get<double>()) < 9.007199254740992e15) {
    i = int64_t(v.get<double>());  // why: JSON Schema's "integer" also accepts 16.0
  } else {
    error(ptr, "expected an integer, got " + describe_value(v));
    return false;
  }
  if (!check_range(ptr, double(i), r, v)) return false;
  out = i;
  return true;
}

bool Reader::read_int(const Json& v, const std::string& ptr, int& out, Range r) {
  int64_t i;
  if (!read_int64(v, ptr, i, r)) return false;
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) {
    error(ptr, "integer " + v.dump() + " is too large");
    return false;
  }
  out = int(i);
  return true;
}

bool Reader::read_uint64(const Json& v, const std::string& ptr, uint64_t& out) {
  if (v.is_number_unsigned()) {
    out = v.get<uint64_t>();
    return true;
  }
  int64_t i;
  if (!read_int64(v, ptr, i, Range::at_least(0))) return false;
  out = uint64_t(i);
  return true;
}

bool Reader::read_bool(const Json& v, const std::string& ptr, bool& out) {
  if (!v.is_boolean()) {
    error(ptr, "expected true or false, got " + describe_value(v));
    return false;
  }
  out = v.get<bool>();
  return true;
}

bool Reader::read_string(const Json& v, const std::string& ptr, std::string& out, bool allow_empty) {
  if (!v.is_string()) {
    error(ptr, "expected a string, got " + describe_value(v));
    return false;
  }
  if (!allow_empty && v.get_ref<const std::string&>().empty()) {
    error(ptr, "must not be empty");
    return false;
  }
  out = v.get<std::string>();
  return true;
}

bool Reader::read_enum(const Json& v, const std::string& ptr, const std::vector<std::string>& names, int& out,
                       const std::string& what) {
  std::string s;
  if (!read_string(v, ptr, s, true)) return false;
  auto it = std::find(names.begin(), names.end(), s);
  if (it != names.end()) {
    out = int(it - names.begin());
    return true;
  }
  std::string msg = "unknown " + what + " \"" + s + "\" (valid: " + join(names) + ")";
  if (auto near = nearest(s, names)) msg += "; did you mean \"" + *near + "\"?";
  error(ptr, msg);
  return false;
}

bool Reader::read_numbers(const Json& v, const std::string& ptr, size_t n, std::vector<double>& out, Range r) {
  if (!v.is_array() || v.size() != n) {
    error(ptr, "expected an array of " + std::to_string(n) + " numbers, got " + describe_value(v));
    return false;
  }
  std::vector<double> vals(n);
  bool ok = true;
  for (size_t i = 0; i < n; ++i) {
    std::string p = ptr + "/" + std::to_string(i);
    bool good = read_number(v[i], p, vals[i], r);
    ok = good && ok;
    if (good && std::abs(vals[i]) > double(FLT_MAX)) {
      error(p, "number " + v[i].dump() + " is too large (single precision)");
      ok = false;
    }
  }
  if (ok) out = std::move(vals);
  return ok;
}

bool Reader::read_vec3(const Json& v, const std::string& ptr, Vec3& out, Range r) {
  std::vector<double> d;
  if (!read_numbers(v, ptr, 3, d, r)) return false;
  out = Vec3(float(d[0]), float(d[1]), float(d[2]));
  return true;
}

bool Reader::read_direction(const Json& v, const std::string& ptr, Vec3& out, const std::string& what) {
  std::vector<double> d;
  if (!read_numbers(v, ptr, 3, d)) return false;
  double len = std::hypot(d[0], d[1], d[2]);
  if (!(len > 0)) {
    error(ptr, what + " has zero length");
    return false;
  }
  out = Vec3(float(d[0] / len), float(d[1] / len), float(d[2] / len));
  return true;
}

bool Reader::read_rgb(const Json& v, const std::string& ptr, Rgb& out, Range r) {
  if (v.is_number()) {
    float g;
    if (!read_float(v, ptr, g, r)) return false;
    out = Rgb(g);
    return true;
  }
  if (!v.is_array() || v.size() != 3) {
    error(ptr, "expected a colour [r, g, b] or a number, got " + describe_value(v));
    return false;
  }
  std::vector<double> d;
  if (!read_numbers(v, ptr, 3, d, r)) return false;
  out = Rgb(float(d[0]), float(d[1]), float(d[2]));
  return true;
}

bool Reader::read_matrix(const Json& v, const std::string& ptr, Transform& out) {
  std::vector<double> d;
  if (!v.is_array() || v.size() != 16) {
    error(ptr, "expected an array of 16 numbers (a row-major 4x4 matrix), got " + describe_value(v));
    return false;
  }
  if (!read_numbers(v, ptr, 16, d)) return false;
  Mat4 m;
  for (int i = 0; i < 16; ++i) m.m[i] = float(d[i]);
  if (m.m[12] != 0 || m.m[13] != 0 || m.m[14] != 0 || m.m[15] != 1) {
    // why: the usual cause is a column-major (or row-vector) matrix pasted from a DCC.
    error(ptr, "the last row must be [0, 0, 0, 1], got [" + format_number(d[12]) + ", " + format_number(d[13]) + ", " +
                   format_number(d[14]) + ", " + format_number(d[15]) +
                   "]; matrices are row-major with the translation in elements 3, 7, 11 (is it transposed?)");
    return false;
  }
  bool ok = true;
  for (int r = 0; r < 3; ++r)
    if (!Range::coordinate().contains(d[size_t(4 * r + 3)])) {
      error(ptr + "/" + std::to_string(4 * r + 3), "translation must be " + Range::coordinate().describe() + " (" +
                                                       Range::coordinate().why + "), got " +
                                                       v[size_t(4 * r + 3)].dump());
      ok = false;
    }
  for (int c = 0; c < 3; ++c) {
    double len = std::hypot(d[size_t(c)], d[size_t(4 + c)], d[size_t(8 + c)]);
    if (len > limits::kMaxScale || (len > 0 && len < limits::kMinLength)) {
      error(ptr, "column " + std::to_string(c) + " of the 3x3 part has length " + format_number(len) +
                     ": scale factors must be in [" + format_number(limits::kMinLength) + ", " +
                     format_number(limits::kMaxScale) + "]");
      ok = false;
    }
  }
  if (!ok) return false;
  try {
    Transform t = Transform::from_matrix(m);
    for (float x : t.inv.m)
      if (!std::isfinite(x)) throw std::invalid_argument("inverse overflows");
    out = t;
    return true;
  } catch (const std::invalid_argument&) {
    error(ptr, "matrix is not invertible (its 3x3 part is singular)");
    return false;
  }
}

std::string Reader::resolve(const std::string& path) const {
  std::filesystem::path p(path);
  if (p.is_absolute() || base_dir_.empty()) return p.lexically_normal().string();
  return (base_dir_ / p).lexically_normal().string();
}

bool Reader::read_existing_file(const Json& v, const std::string& ptr, std::string& out, const std::string& what) {
  std::string s;
  if (!read_string(v, ptr, s)) return false;
  std::string resolved = resolve(s);
  std::error_code ec;
  auto status = std::filesystem::status(resolved, ec);
  if (!std::filesystem::exists(status)) {
    std::string msg = what + " not found: \"" + s + "\"";
    if (resolved != s) msg += " (resolved to \"" + resolved + "\")";
    error(ptr, msg);
    return false;
  }
  if (!std::filesystem::is_regular_file(status)) {
    error(ptr, what + " \"" + s + "\" is not a regular file");
    return false;
  }
  out = resolved;
  return true;
}

}  // namespace dermis::scene_detail

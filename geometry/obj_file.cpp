// Strict OBJ parsing (see obj_file.h for the records and the policy on each). The file is
// read whole through a non-blocking descriptor that must be a regular file, then split into
// records of tokens that keep their line and column for messages. Numbers are parsed with
// std::from_chars: locale-independent, no silent wrap (an index that does not fit is an
// error) and no silent 0 for garbage, unlike atoi/atof.
#include "geometry/obj_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>
#include <utility>

#include "src/core/error.h"

namespace dermis {

namespace {

// why: a broken file can have millions of bad records; the first few say what is wrong.
constexpr size_t kMaxErrors = 20;
constexpr uint32_t kAbsent = 0xffffffffu;

struct Token {
  std::string_view text;
  int line = 0, col = 0;
};

/// Errors of one file, at "line:col", each prefixed.
struct Errors {
  std::string path, prefix;
  ErrorList list;
  bool full() const { return list.size() >= kMaxErrors; }
  void add(int line, int col, const std::string& msg) {
    if (full()) return;
    std::string where;
    if (line > 0) where = std::to_string(line);
    if (line > 0 && col > 0) where.append(":").append(std::to_string(col));
    list.add(path, where, prefix + msg);
  }
  void add(const Token& t, const std::string& msg) { add(t.line, t.col, msg); }
};

/// A token for a message: quoted, at most 40 characters, bytes outside printable ASCII as '?'.
std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size() && i < 40; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    out.push_back(c < 32 || c > 126 ? '?' : char(c));
  }
  if (s.size() > 40) out.append("...");
  return out + "\"";
}

const char* file_kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

/// The whole file, or an error. O_NONBLOCK: opening a FIFO must not wait for a writer;
/// fstat on the open descriptor (not the path) decides, so no swap can slip in between.
std::string read_whole_file(const std::string& path, const std::string& prefix, const char* kind) {
  int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    int e = errno;
    throw Error(path, "",
                prefix + kind + (e == ENOENT ? " not found" : std::string(": cannot open: ") + std::strerror(e)));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    std::string what = ::fstat(fd, &st) == 0 ? file_kind(st.st_mode) : std::strerror(errno);
    ::close(fd);
    throw Error(path, "", prefix + kind + " is " + what + ", not a regular file");
  }
  std::string data;
  data.reserve(size_t(st.st_size));
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      int e = errno;
      ::close(fd);
      throw Error(path, "", prefix + "cannot read " + kind + ": " + std::strerror(e));
    }
    if (n == 0) break;
    data.append(buf, size_t(n));
  }
  ::close(fd);
  return data;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// Splits a buffer into records: whitespace-separated tokens up to the end of a line, a
/// `#` comment, or across a line that ends in `\`.
class Records {
 public:
  explicit Records(std::string_view text) : p_(text.data()), end_(text.data() + text.size()), line_start_(p_) {}

  bool next(std::vector<Token>& out) {
    out.clear();
    while (p_ < end_) {
      char c = *p_;
      if (c == '\n') {
        newline();
        if (!out.empty()) return true;
      } else if (is_space(c)) {
        ++p_;
      } else if (c == '#') {
        while (p_ < end_ && *p_ != '\n') ++p_;
      } else if (c == '\\' && continues(p_ + 1)) {
        skip_to_next_line();
      } else {
        const char* s = p_;
        while (p_ < end_ && !is_space(*p_) && *p_ != '\n') ++p_;
        std::string_view t(s, size_t(p_ - s));
        bool cont = t.size() > 1 && t.back() == '\\' && continues(p_);
        if (cont) t.remove_suffix(1);
        out.push_back({t, line_, int(s - line_start_) + 1});
        if (cont) skip_to_next_line();
      }
    }
    return !out.empty();
  }

 private:
  /// Whether only spaces stand between q and the end of its line (a `\` continuation).
  bool continues(const char* q) const {
    while (q < end_ && is_space(*q)) ++q;
    return q == end_ || *q == '\n';
  }
  void skip_to_next_line() {
    while (p_ < end_ && *p_ != '\n') ++p_;
    if (p_ < end_) newline();
  }
  void newline() {
    ++p_;
    ++line_;
    line_start_ = p_;
  }
  const char* p_;
  const char* end_;
  const char* line_start_;
  int line_ = 1;
};

enum class Parsed { ok, not_a_number, not_finite };

/// A float-range finite number; "nan", "inf" and 1e39 are not finite.
Parsed parse_float(std::string_view s, float& out) {
  std::optional<double> v = parse_obj_number(s);
  if (!v) return Parsed::not_a_number;
  if (!std::isfinite(*v) || std::abs(*v) > double(std::numeric_limits<float>::max())) return Parsed::not_finite;
  out = float(*v);
  return Parsed::ok;
}

const char* kIgnored[] = {"o",      "g",      "s",          "mg",        "usemtl",   "mtllib",
                          "l",      "p",      "bevel",      "c_interp",  "d_interp", "lod",
                          "maplib", "usemap", "shadow_obj", "trace_obj", "ctech",    "stech"};
const char* kFreeForm[] = {"vp",   "cstype", "deg",  "bmat", "step", "curv", "curv2", "surf",
                           "parm", "trim",   "hole", "scrv", "sp",   "end",  "con"};

template <size_t N>
bool one_of(std::string_view s, const char* (&list)[N]) {
  return std::find(std::begin(list), std::end(list), s) != std::end(list);
}

/// Reads the records of one file into an ObjFile.
class Parser {
 public:
  Parser(ObjFile& obj, Errors& errors, ObjRecords mode) : obj_(obj), errors_(errors), mode_(mode) {}

  void record(const std::vector<Token>& tok) {
    std::string_view key = tok[0].text;
    if (key == "v") return vertex(tok);
    if (mode_ == ObjRecords::positions_only) return;
    if (key == "vt") return uv(tok);
    if (key == "vn") return normal(tok);
    if (key == "f") return face(tok);
    if (key == "t") {
      ObjTag tag{tok[0].line, {}};
      for (size_t i = 1; i < tok.size(); ++i) tag.tokens.emplace_back(tok[i].text);
      obj_.tags.push_back(std::move(tag));
      return;
    }
    if (one_of(key, kIgnored)) return;
    if (one_of(key, kFreeForm))
      return errors_.add(tok[0],
                         "free-form geometry ('" + std::string(key) + "' records) is not supported: export polygons");
    errors_.add(tok[0], "unknown record " + quoted(key) + " (known: v, vt, vn, f, t; o, g, s, usemtl, mtllib ignored)");
  }

  /// Checks that need the whole file: forward references, uv/normal indices on all faces.
  void finish() {
    check_forward_references();
    all_or_none(obj_.uv_indices, 1, "'vt'");
    all_or_none(obj_.normal_indices, 2, "'vn'");
    if (mode_ == ObjRecords::all && obj_.face_count() == 0 && errors_.list.empty())
      errors_.add(0, 0, "file has no faces");
    if (mode_ == ObjRecords::positions_only && obj_.positions.empty() && errors_.list.empty())
      errors_.add(0, 0, "file has no 'v' records");
  }

 private:
  /// Values 1..count of a record as floats; false (after an error) if one is bad.
  bool numbers(const std::vector<Token>& tok, size_t count, float* out) {
    for (size_t k = 0; k < count; ++k) {
      const Token& t = tok[1 + k];
      float v = 0;
      switch (parse_float(t.text, v)) {
        case Parsed::ok:
          break;
        case Parsed::not_a_number:
          errors_.add(t, "coordinate " + quoted(t.text) + " is not a number");
          return false;
        case Parsed::not_finite:
          errors_.add(t, "coordinate " + quoted(t.text) + " is not finite (or beyond the float range)");
          return false;
      }
      if (out) out[k] = v;
    }
    return true;
  }

  void vertex(const std::vector<Token>& tok) {
    size_t n = tok.size() - 1;
    Vec3 p(0);
    if (n != 3 && n != 4 && n != 6) {
      errors_.add(tok[0],
                  "'v' record has " + std::to_string(n) + " values (need x y z, optionally w or an r g b colour)");
    } else {
      float v[6] = {0, 0, 0, 0, 0, 0};
      numbers(tok, n, v);
      p = {v[0], v[1], v[2]};
    }
    obj_.positions.push_back(p);  // why: kept even when bad, so later indices stay aligned
  }

  void uv(const std::vector<Token>& tok) {
    size_t n = tok.size() - 1;
    float v[3] = {0, 0, 0};
    if (n < 1 || n > 3)
      errors_.add(tok[0], "'vt' record has " + std::to_string(n) + " values (need u, optionally v and w)");
    else
      numbers(tok, n, v);
    obj_.uvs.push_back({v[0], v[1]});
  }

  void normal(const std::vector<Token>& tok) {
    size_t n = tok.size() - 1;
    float v[3] = {0, 0, 0};
    if (n != 3)
      errors_.add(tok[0], "'vn' record has " + std::to_string(n) + " values (need x y z)");
    else
      numbers(tok, n, v);
    obj_.normals.push_back({v[0], v[1], v[2]});
  }

  /// One index of a corner: 1-based, or negative relative to `count` records so far.
  /// Positive ones are range-checked in finish() (forward references are legal OBJ).
  uint32_t index(std::string_view s, const Token& t, int kind, size_t count) {
    static const char* kWhat[3] = {"vertex", "uv", "normal"};
    static const char* kRecord[3] = {"'v'", "'vt'", "'vn'"};
    const char* what = kWhat[kind];
    const char* record = kRecord[kind];
    int64_t x = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
    if (s.empty() || ptr != s.data() + s.size() || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
      errors_.add(t, std::string(what) + " index " + quoted(s) + " is not an integer");
      return kAbsent;
    }
    if (ec == std::errc::result_out_of_range || x >= int64_t(kAbsent) || x <= -int64_t(kAbsent)) {
      errors_.add(t, std::string(what) + " index " + quoted(s) + " is out of range (at most 4294967294)");
      return kAbsent;
    }
    if (x == 0) {
      errors_.add(t, std::string(what) + " index 0 is invalid (OBJ indices start at 1; negative ones count back)");
      return kAbsent;
    }
    if (x > 0) {
      // why: only references past the records read so far wait for the end of the file.
      if (uint64_t(x) > count) forward_.push_back({kind, uint32_t(x - 1), t.line, t.col});
      return uint32_t(x - 1);
    }
    if (uint64_t(-x) > count) {
      errors_.add(t, "relative " + std::string(what) + " index " + std::to_string(x) + " reaches before the first " +
                         record + " record (" + std::to_string(count) + " so far)");
      return kAbsent;
    }
    return uint32_t(int64_t(count) + x);
  }

  void face(const std::vector<Token>& tok) {
    const uint32_t n = uint32_t(tok.size() - 1);
    obj_.face_lines.push_back(tok[0].line);
    obj_.face_sizes.push_back(n);
    face_cols_.push_back(tok[0].col);
    if (n < 3) errors_.add(tok[0], "face has " + std::to_string(n) + " vertices (need at least 3)");
    if (n > kMaxObjFaceCorners)
      errors_.add(tok[0],
                  "face has " + std::to_string(n) + " vertices (at most " + std::to_string(kMaxObjFaceCorners) + ")");
    int form = -1;  // bit 0: has vt, bit 1: has vn
    for (uint32_t k = 0; k < n; ++k) {
      const Token& t = tok[1 + k];
      std::string_view s = t.text;
      size_t a = s.find('/'), b = a == std::string_view::npos ? a : s.find('/', a + 1);
      bool bad = (b != std::string_view::npos && s.find('/', b + 1) != std::string_view::npos) ||
                 (a != std::string_view::npos && b == std::string_view::npos && a + 1 == s.size()) ||
                 (b != std::string_view::npos && b + 1 == s.size());
      std::string_view sv = s.substr(0, a), st, sn;
      if (a != std::string_view::npos)
        st = s.substr(a + 1, b == std::string_view::npos ? std::string_view::npos : b - a - 1);
      if (b != std::string_view::npos) sn = s.substr(b + 1);
      if (bad || sv.empty()) {
        errors_.add(t, "face corner " + quoted(s) + " is not v, v/vt, v//vn or v/vt/vn");
        push_corner(kAbsent, kAbsent, kAbsent);
        continue;
      }
      int f = (st.empty() ? 0 : 1) | (sn.empty() ? 0 : 2);
      if (form >= 0 && f != form)
        errors_.add(t, "face corner " + quoted(s) + " mixes index forms with the face's first corner");
      if (form < 0) form = f;
      uint32_t iv = index(sv, t, 0, obj_.positions.size());
      uint32_t it = st.empty() ? kAbsent : index(st, t, 1, obj_.uvs.size());
      uint32_t in = sn.empty() ? kAbsent : index(sn, t, 2, obj_.normals.size());
      push_corner(iv, it, in);
    }
    face_form_.push_back(form < 0 ? 0 : form);
  }

  void push_corner(uint32_t v, uint32_t t, uint32_t n) {
    obj_.position_indices.push_back(v);
    obj_.uv_indices.push_back(t);
    obj_.normal_indices.push_back(n);
  }

  /// Forward references (legal OBJ) that point past the last record of their kind.
  void check_forward_references() {
    const size_t count[3] = {obj_.positions.size(), obj_.uvs.size(), obj_.normals.size()};
    static const char* what[3] = {"vertex", "uv", "normal"};
    static const char* record[3] = {"'v'", "'vt'", "'vn'"};
    int last_line = 0;  // why: one message per face line is enough
    for (const Pending& c : forward_)
      if (c.index >= count[c.kind] && std::exchange(last_line, c.line) != c.line)
        errors_.add(c.line, c.col,
                    "face references " + std::string(what[c.kind]) + " " + std::to_string(uint64_t(c.index) + 1) +
                        " but the file has " + std::to_string(count[c.kind]) + " " + record[c.kind] + " records");
  }

  /// `vt` (bit 1) or `vn` (bit 2) indices on every face or on none; none clears them.
  void all_or_none(std::vector<uint32_t>& indices, int bit, const char* record) {
    if (face_form_.empty()) return;
    const bool first = face_form_[0] & bit;
    for (size_t f = 1; f < face_form_.size(); ++f)
      if (bool(face_form_[f] & bit) != first) {
        errors_.add(obj_.face_lines[f], face_cols_[f],
                    std::string(first ? "face has no " : "face has ") + record + " indices but the face at line " +
                        std::to_string(obj_.face_lines[0]) + (first ? " has them" : " has none") +
                        " (give every face the same corner form)");
        return;
      }
    if (!first) indices.clear();
  }

  struct Pending {
    int kind;  ///< 0 vertex, 1 uv, 2 normal
    uint32_t index;
    int line, col;
  };

  ObjFile& obj_;
  Errors& errors_;
  ObjRecords mode_;
  std::vector<Pending> forward_;
  std::vector<int> face_cols_;
  std::vector<int> face_form_;
};

}  // namespace

std::optional<double> parse_obj_number(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);  // from_chars takes no '+'
  double v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ptr != s.data() + s.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) {
    // why: from_chars reports underflow and overflow alike; a negative exponent means a
    // magnitude below the double range, which is 0 for geometry.
    size_t e = s.find_first_of("eE");
    bool tiny = e != std::string_view::npos && e + 1 < s.size() && s[e + 1] == '-';
    bool negative = s[0] == '-';
    if (tiny) return negative ? -0.0 : 0.0;
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  if (ec != std::errc()) return std::nullopt;
  return v;
}

std::optional<uint32_t> parse_obj_uint(std::string_view s) {
  uint64_t x = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ptr != s.data() + s.size() || ec != std::errc() || x >= kAbsent) return std::nullopt;
  return uint32_t(x);
}

ObjFile read_obj_file(const std::string& path, const std::string& prefix, ObjRecords records) {
  std::string text = read_whole_file(path, prefix, "OBJ file");
  ObjFile obj;
  obj.path = path;
  Errors errors{path, prefix, {}};
  Parser parser(obj, errors, records);
  Records rec(text);
  std::vector<Token> tok;
  while (!errors.full() && rec.next(tok)) parser.record(tok);
  parser.finish();
  errors.list.throw_if_any();
  return obj;
}

}  // namespace dermis

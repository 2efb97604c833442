#include "src/app/frame_list.h"

#include <algorithm>
#include <charconv>
#include <cstdint>

namespace dermis {

namespace {

/// An optionally negative decimal integer spanning all of [b, e); false on anything else.
bool read_int(const char* b, const char* e, int64_t& out, bool& overflow) {
  overflow = false;
  if (b == e) return false;
  auto [ptr, ec] = std::from_chars(b, e, out);
  if (ec == std::errc::result_out_of_range) {
    overflow = true;
    return false;
  }
  return ec == std::errc() && ptr == e;
}

/// One "A", "A-B" or "A-BxS" item.
bool parse_item(const std::string& item, std::vector<int>& out, std::string& error) {
  const char* b = item.data();
  const char* e = b + item.size();
  auto fail = [&](const std::string& why) {
    error.assign(1, '"');
    error.append(item).append("\": ").append(why);
    return false;
  };
  if (b == e) return fail("empty item (expected A, A-B or A-BxS)");
  // The dash between A and B is the first '-' after A's own optional sign.
  const char* dash = std::find(b + 1, e, '-');
  const char* x = std::find(b, e, 'x');
  int64_t a = 0, last = 0, step = 1;
  bool overflow = false;
  const char* a_end = std::min(dash, x);
  if (!read_int(b, a_end, a, overflow))
    return fail(overflow ? "number out of range" : "expected A, A-B or A-BxS with integers");
  last = a;
  if (dash != e) {
    const char* b_end = x;
    if (x < dash) return fail("expected A, A-B or A-BxS with integers");
    if (!read_int(dash + 1, b_end, last, overflow))
      return fail(overflow ? "number out of range" : "expected A, A-B or A-BxS with integers");
  }
  if (x != e) {
    if (dash == e) return fail("a step (xS) needs a range A-B");
    if (!read_int(x + 1, e, step, overflow))
      return fail(overflow ? "step out of range" : "expected an integer step after 'x'");
    if (step < 1) return fail("the step must be at least 1");
  }
  for (int64_t v : {a, last})
    if (v < -kMaxFrameMagnitude || v > kMaxFrameMagnitude)
      return fail("frame " + std::to_string(v) + " is beyond +-" + std::to_string(kMaxFrameMagnitude));
  if (last < a) return fail("the end frame " + std::to_string(last) + " is before the start " + std::to_string(a));
  if ((last - a) / step + 1 + int64_t(out.size()) > int64_t(kMaxFrameCount))
    return fail("more than " + std::to_string(kMaxFrameCount) + " frames");
  for (int64_t f = a; f <= last; f += step) out.push_back(int(f));
  return true;
}

}  // namespace

std::optional<std::vector<int>> parse_frame_list(const std::string& text, std::string& error) {
  std::vector<int> frames;
  if (text.empty()) {
    error = "empty frame list (expected e.g. 1-48, 1-48x2 or 1,5,9-12)";
    return std::nullopt;
  }
  size_t start = 0;
  while (true) {
    size_t comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!parse_item(item, frames, error)) return std::nullopt;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::string format_frame_list(const std::vector<int>& f) {
  std::string out;
  size_t i = 0;
  while (i < f.size()) {
    if (!out.empty()) out += ',';
    // why: a run of three or more equally spaced frames reads better as a range; two
    // frames are listed on their own ("1,5" rather than "1-5x4").
    size_t j = i + 1;
    if (j < f.size()) {
      int64_t step = int64_t(f[j]) - f[i];
      while (j + 1 < f.size() && int64_t(f[j + 1]) - f[j] == step) ++j;
      if (j - i >= 2 || step == 1) {
        out += std::to_string(f[i]) + "-" + std::to_string(f[j]);
        if (step != 1) out.append(1, 'x').append(std::to_string(step));
        i = j + 1;
        continue;
      }
    }
    out += std::to_string(f[i]);
    ++i;
  }
  return out;
}

std::vector<std::vector<int>> chunk_frames(const std::vector<int>& frames, int chunk) {
  std::vector<std::vector<int>> out;
  size_t n = size_t(std::max(chunk, 1));
  for (size_t i = 0; i < frames.size(); i += n)
    out.emplace_back(frames.begin() + long(i), frames.begin() + long(std::min(frames.size(), i + n)));
  return out;
}

}  // namespace dermis

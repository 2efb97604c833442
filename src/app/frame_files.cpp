#include "src/app/frame_files.h"

#include <algorithm>
#include <charconv>
#include <filesystem>

#include "src/core/error.h"
#include "src/scene/shot.h"

namespace fs = std::filesystem;

namespace dermis {

std::vector<int> frames_on_disk(const std::string& pattern, const std::string& option) {
  const fs::path p(pattern);
  if (p.parent_path().string().find('#') != std::string::npos)
    throw Error("", option,
                "the frame field of \"" + pattern + "\" is in a folder name: give the frames with --frames");
  const std::string name = p.filename().string();
  const size_t hash = name.find('#');
  std::vector<int> frames;
  if (hash == std::string::npos) return frames;
  // Candidates: the text before the first frame field, then digits; frame_path confirms.
  const std::string head = name.substr(0, hash);
  std::error_code ec;
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.size() <= head.size() || n.compare(0, head.size(), head) != 0) continue;
    const char* b = n.data() + head.size();
    int f = 0;
    auto [ptr, err] = std::from_chars(b, n.data() + n.size(), f);
    if (err != std::errc() || ptr == b) continue;
    if (fs::path(frame_path(pattern, f)).filename() == n) frames.push_back(f);
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::string sheet_source(const std::string& pattern, int frame) {
  std::error_code ec;
  const std::string file = frame_path(pattern, frame);
  fs::path png = fs::path(file).replace_extension(".png");
  if (fs::is_regular_file(png, ec)) return png.string();
  if (fs::is_regular_file(file, ec)) return file;
  return "";
}

}  // namespace dermis

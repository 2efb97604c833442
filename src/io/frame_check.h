#pragma once
/// Whether a frame on disk is complete, for resuming a batch render: a crashed or killed
/// run leaves no file at a final name (frames are renamed into place), but a file copied
/// by hand, cut short by a full disk elsewhere or written by another program may be there.

#include <string>
#include <vector>

namespace dermis {

/// Empty when `path` is an OpenEXR file of `width` x `height` with exactly `channels` (in
/// any order) whose every pixel reads back; otherwise what is wrong ("truncated or corrupt:
/// <OpenImageIO's error>", "is 64x36, expected 128x72", "has channels R,G,B, expected
/// R,G,B,A"). Never throws.
std::string exr_frame_problem(const std::string& path, int width, int height, const std::vector<std::string>& channels);

}  // namespace dermis

#pragma once
/// Frame lists as a farm renderer writes them: "1-48", "1-48x2" (every second frame),
/// "1,5,9-12", negative frames ("-3--1"), and the compact form of a list for messages and
/// for the frame arguments of farm tasks.

#include <optional>
#include <string>
#include <vector>

namespace dermis {

/// Bounds of a frame number and of a list's length: a typo such as "1-100000000" is an
/// error instead of an hours-long loop, and frame numbers stay far from int overflow when
/// shutter offsets are added.
inline constexpr int kMaxFrameMagnitude = 9'999'999;
inline constexpr size_t kMaxFrameCount = 1'000'000;

/// Parses a comma-separated list of items "A", "A-B" or "A-BxS" (A <= B, S >= 1) into
/// ascending frames without duplicates. Returns nothing and sets `error` to what is wrong
/// (quoting the item) for an empty item, a non-integer, an overflowing number, a number
/// beyond +-kMaxFrameMagnitude, B < A, S < 1, or more than kMaxFrameCount frames.
std::optional<std::vector<int>> parse_frame_list(const std::string& text, std::string& error);

/// The shortest "A-BxS,C,..." form of an ascending list (runs of equal steps), the inverse
/// of parse_frame_list: parse_frame_list(format_frame_list(f)) == f.
std::string format_frame_list(const std::vector<int>& frames);

/// Consecutive chunks of at most `chunk` frames (chunk >= 1), in order.
std::vector<std::vector<int>> chunk_frames(const std::vector<int>& frames, int chunk);

}  // namespace dermis

#pragma once
/// Finding the frames of an output pattern on disk (contact sheets, farm status).

#include <string>
#include <vector>

namespace dermis {

/// The frames whose file exists for `pattern` (normalized: '#' runs; '#' only in the file
/// name), ascending. Throws dermis::Error (location `option`) when the frame field is in a
/// folder name, where the frames cannot be listed.
std::vector<int> frames_on_disk(const std::string& pattern, const std::string& option);

/// The display image of a frame for a contact sheet: for an EXR pattern its PNG preview
/// when present, else the EXR; empty when neither exists.
std::string sheet_source(const std::string& pattern, int frame);

}  // namespace dermis

#pragma once
/// Reading images (lat-long environment maps, test references) through OpenImageIO.

#include <string>

#include "src/core/image.h"

namespace dermis {

/// Read the first subimage of any file OpenImageIO can read as float RGB or RGBA: channels
/// named R, G, B (and A when the file has alpha), values as stored (no colour conversion:
/// pass scene-linear files such as EXR or HDR for lighting). A one- or two-channel file
/// (Y or Y,A) is replicated to grey RGB. Row 0 is the top of the data window.
/// Throws dermis::Error naming the file for a missing, unreadable, deep or empty file.
Image read_image(const std::string& path);

/// Read the first subimage with every channel under its own name (e.g. "R", "sss.G",
/// "motion.X"), as float, values as stored. Throws dermis::Error as read_image does.
Image read_image_channels(const std::string& path);

}  // namespace dermis

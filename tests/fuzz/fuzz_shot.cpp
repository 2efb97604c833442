// libFuzzer target: the shot loader on arbitrary text. Every input must either load or
// throw dermis::Error (a located user error); any other exception, a crash, a sanitizer
// report, a hang or unbounded memory is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "src/core/error.h"
#include "src/scene/shot.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  // why this path: relative paths in the shot resolve against tests/scenes, so that
  // corpus shots naming "meshes/sphere.obj" reach the checks behind the file lookups.
  try {
    dermis::parse_shot(text, DERMIS_FUZZ_SCENES "/fuzz_input.json");
  } catch (const dermis::Error&) {
  }
  return 0;
}

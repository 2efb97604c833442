// libFuzzer target: the OBJ readers on arbitrary bytes. The input is written to a file of
// this process and read as a plain mesh (read_obj), as a subdivision cage with tags
// (read_cage_obj) and as a pose (read_cage_positions); a cage that reads is then refined
// and diced at level 1 by every scheme under a small triangle budget, which runs OpenSubdiv on every
// topology the reader lets through. Each step must succeed or throw dermis::Error.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "geometry/mesh.h"
#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/tessellator.h"
#include "src/core/error.h"

namespace {

const std::string& input_path() {
  static const std::string path = "/tmp/dermis_fuzz_obj_" + std::to_string(::getpid()) + ".obj";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = input_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  bool written = std::fwrite(data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !written) return 0;
  try {
    dermis::read_obj(path, "fuzz");
  } catch (const dermis::Error&) {
  }
  try {
    dermis::read_cage_positions(path);
  } catch (const dermis::Error&) {
  }
  try {
    dermis::Cage cage = dermis::read_cage_obj(path, "fuzz");
    for (dermis::SubdivScheme scheme : {dermis::SubdivScheme::catmull_clark, dermis::SubdivScheme::loop,
                                         dermis::SubdivScheme::bilinear, dermis::SubdivScheme::none}) {
      dermis::SubdivSettings settings;
      settings.scheme = scheme;
      settings.level = 1;
      dermis::TessellationOptions options;
      options.max_triangles = 20000;  // why: bounds the work per input, not a limit under test
      try {
        dermis::Tessellator t(cage, settings, options);
        t.evaluate(cage.positions);
      } catch (const dermis::Error&) {
      }
    }
  } catch (const dermis::Error&) {
  }
  return 0;
}

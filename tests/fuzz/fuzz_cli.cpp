// libFuzzer target: the command-line parser on arbitrary argument vectors (the input split
// at newlines, one argument per line). parse_cli must never throw, and its result must be
// one of its documented outcomes: a command, or no command with exit status 0 (help,
// version) or 2 (a usage error, with a message). Anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <variant>
#include <vector>

#include "src/app/cli.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args(1);
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == '\n')
      args.emplace_back();
    else
      args.back().push_back(char(data[i]));
  }
  dermis::ParseResult r = dermis::parse_cli(args);
  if (std::holds_alternative<std::monostate>(r.command)) {
    if (r.exit_code != 0 && r.exit_code != 2) std::abort();
    if (r.exit_code == 2 && r.err.empty()) std::abort();  // a usage error always says why
  } else if (r.exit_code != 0) {
    std::abort();
  }
  if (const auto* c = std::get_if<dermis::RenderCommand>(&r.command)) {
    for (size_t i = 1; i < c->overrides.frames.size(); ++i)
      if (c->overrides.frames[i - 1] >= c->overrides.frames[i]) std::abort();  // ascending, no repeats
    if (c->overrides.spp && (*c->overrides.spp < 1 || *c->overrides.spp > dermis::kMaxSpp)) std::abort();
    if (c->threads < 0 || c->threads > dermis::kMaxThreads) std::abort();
  }
  return 0;
}

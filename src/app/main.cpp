// dermis: the command-line entry point. Parses the arguments (src/app/cli.h) and runs the
// command; exit status 0 ok, 1 render failure, 2 bad input or usage, 130/143 interrupted.
#include <cstdio>
#include <string>
#include <vector>

#include "src/app/batch.h"
#include "src/app/cli.h"
#include "src/app/farm.h"
#include "src/app/seams.h"

int main(int argc, char** argv) {
  dermis::ParseResult parsed = dermis::parse_cli(std::vector<std::string>(argv + 1, argv + argc));
  std::fputs(parsed.out.c_str(), stdout);
  std::fputs(parsed.err.c_str(), stderr);
  if (auto* c = std::get_if<dermis::RenderCommand>(&parsed.command)) return dermis::run_render(*c);
  if (auto* c = std::get_if<dermis::ContactSheetCommand>(&parsed.command)) return dermis::run_contact_sheet(*c);
  if (auto* c = std::get_if<dermis::FarmSubmitCommand>(&parsed.command)) return dermis::run_farm_submit(*c);
  if (auto* c = std::get_if<dermis::FarmStatusCommand>(&parsed.command)) return dermis::run_farm_status(*c);
  if (auto* c = std::get_if<dermis::SeamsCommand>(&parsed.command)) return dermis::run_seams(*c);
  return parsed.exit_code;
}

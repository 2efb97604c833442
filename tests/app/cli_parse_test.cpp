// parse_cli and the frame lists as functions: every accepted form, every refusal with a
// message naming the option, no overflow, hints for misspelt subcommands.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/app/cli.h"
#include "src/app/frame_list.h"

namespace dermis {
namespace {

ParseResult parse(std::vector<std::string> args) { return parse_cli(args); }

const RenderCommand& render_of(const ParseResult& r) {
  static RenderCommand none;
  const auto* c = std::get_if<RenderCommand>(&r.command);
  EXPECT_NE(c, nullptr) << r.err;
  return c ? *c : none;
}

/// A usage error (exit 2, no command) whose message contains every one of `words`.
void expect_usage_error(std::vector<std::string> args, std::vector<std::string> words) {
  ParseResult r = parse(args);
  std::string joined;
  for (const auto& a : args) joined += a + " ";
  EXPECT_TRUE(std::holds_alternative<std::monostate>(r.command)) << joined;
  EXPECT_EQ(r.exit_code, 2) << joined;
  for (const std::string& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << joined << "-> " << r.err;
  // why: CLI::PositiveNumber printed the whole double range ("... 1.79769e+308").
  EXPECT_LT(r.err.size(), 400u) << r.err;
}

TEST(FrameList, AcceptedForms) {
  std::string e;
  EXPECT_EQ(parse_frame_list("1-5", e), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parse_frame_list("1-9x2", e), (std::vector<int>{1, 3, 5, 7, 9}));
  EXPECT_EQ(parse_frame_list("1-10x4", e), (std::vector<int>{1, 5, 9}));
  EXPECT_EQ(parse_frame_list("1,5,9-12", e), (std::vector<int>{1, 5, 9, 10, 11, 12}));
  EXPECT_EQ(parse_frame_list("7", e), (std::vector<int>{7}));
  EXPECT_EQ(parse_frame_list("-3--1", e), (std::vector<int>{-3, -2, -1}));
  EXPECT_EQ(parse_frame_list("-1-1", e), (std::vector<int>{-1, 0, 1}));
  // Sorted, without duplicates.
  EXPECT_EQ(parse_frame_list("5,1-3,2", e), (std::vector<int>{1, 2, 3, 5}));
}

TEST(FrameList, RefusedForms) {
  for (std::string bad : {"", "5-2", "1-", "-", "a", "1-5x0", "1-5x-1", "1x2", "1,,2", "1-5x", "+3",
                          "99999999999999999999", "1-100000000", "0-2000000", "1.5", "1-5y2", " 1", "1-2-3"}) {
    std::string e;
    EXPECT_FALSE(parse_frame_list(bad, e).has_value()) << "accepted \"" << bad << "\"";
    EXPECT_FALSE(e.empty()) << bad;
  }
  std::string e;
  parse_frame_list("5-2", e);
  EXPECT_NE(e.find("before the start"), std::string::npos) << e;
  parse_frame_list("1-99999999999999999999", e);
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

TEST(FrameList, FormatIsTheInverseOfParse) {
  const std::vector<std::vector<int>> lists = {
      {1}, {1, 2}, {1, 5}, {1, 2, 3, 4}, {1, 3, 5, 7}, {1, 5, 9, 10, 11, 12}, {-3, -2, 0, 4, 8}, {2, 4, 5, 6, 100}};
  for (const auto& f : lists) {
    std::string text = format_frame_list(f), e;
    EXPECT_EQ(parse_frame_list(text, e), f) << text;
  }
  EXPECT_EQ(format_frame_list({1, 2, 3, 4, 5}), "1-5");
  EXPECT_EQ(format_frame_list({1, 3, 5, 7}), "1-7x2");
  EXPECT_EQ(format_frame_list({1, 5, 9, 10, 11, 12}), "1-9x4,10-12");
}

TEST(FrameList, Chunks) {
  auto c = chunk_frames({1, 2, 3, 4, 5, 6, 7}, 3);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(c[2], (std::vector<int>{7}));
  EXPECT_EQ(chunk_frames({1, 2}, 8).size(), 1u);
}

TEST(ParseCli, RenderWithEveryOption) {
  ParseResult r = parse({"render",       "shot.json",
                         "-o",           "out/f.####.exr",
                         "--spp",        "64",
                         "--res",        "960x540",
                         "--frames",     "1-48x2",
                         "--threads",    "3",
                         "--seed",       "18446744073709551615",
                         "--quiet",      "--no-preview",
                         "--resume",     "--no-contact-sheet",
                         "--max-memory", "1.5G"});
  const RenderCommand& c = render_of(r);
  EXPECT_EQ(c.shot, "shot.json");
  EXPECT_EQ(c.overrides.output, "out/f.####.exr");
  EXPECT_EQ(c.overrides.spp, 64);
  EXPECT_EQ(c.overrides.width, 960);
  EXPECT_EQ(c.overrides.height, 540);
  EXPECT_EQ(c.overrides.frames.size(), 24u);
  EXPECT_EQ(c.overrides.seed, 18446744073709551615ull);
  EXPECT_EQ(c.threads, 3);
  EXPECT_TRUE(c.quiet && c.resume);
  EXPECT_FALSE(c.preview);
  EXPECT_FALSE(c.contact_sheet);
  EXPECT_EQ(c.max_memory, uint64_t(1.5 * 1024 * 1024 * 1024));
}

TEST(ParseCli, Defaults) {
  const ParseResult r = parse({"render", "s.json"});  // why: render_of returns into r
  const RenderCommand& c = render_of(r);
  EXPECT_FALSE(c.overrides.spp || c.overrides.width || c.overrides.seed || c.overrides.output);
  EXPECT_TRUE(c.overrides.frames.empty());
  EXPECT_TRUE(c.preview && c.contact_sheet);
  EXPECT_FALSE(c.resume || c.quiet);
}

TEST(ParseCli, HelpAndVersionExitZero) {
  ParseResult v = parse({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("dermis "), std::string::npos);
  ParseResult h = parse({"render", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--resume"), std::string::npos) << h.out;
  ParseResult f = parse({"farm", "submit", "--help"});
  EXPECT_EQ(f.exit_code, 0);
  EXPECT_NE(f.out.find("--chunk"), std::string::npos) << f.out;
}

TEST(ParseCli, MisspeltSubcommandsGetAHint) {
  expect_usage_error({"rendr", "shot.json"}, {"unknown subcommand 'rendr', did you mean 'render'?"});
  expect_usage_error({"contactsheet"}, {"did you mean 'contact-sheet'?"});
  expect_usage_error({"farm", "sumbit"}, {"unknown farm subcommand 'sumbit', did you mean 'submit'?"});
  expect_usage_error({"frobnicate"}, {"unknown subcommand 'frobnicate'", "render, contact-sheet, farm"});
  expect_usage_error({}, {"subcommand"});
}

TEST(ParseCli, IntegerOptionsAreRangeCheckedWithoutOverflow) {
  expect_usage_error({"render", "s.json", "--spp", "0"}, {"--spp: must be at least 1, got 0"});
  expect_usage_error({"render", "s.json", "--spp", "-4"}, {"--spp", "at least 1"});
  expect_usage_error({"render", "s.json", "--spp", "4294967297"}, {"--spp", "out of range"});
  expect_usage_error({"render", "s.json", "--spp", "16777217"}, {"--spp", "out of range", "16777216"});
  expect_usage_error({"render", "s.json", "--spp", "4x"}, {"--spp: expected an integer", "\"4x\""});
  expect_usage_error({"render", "s.json", "--threads", "-1"}, {"--threads", "(0 = all cores)"});
  expect_usage_error({"render", "s.json", "--seed", "18446744073709551616"}, {"--seed", "out of range"});
  expect_usage_error({"render", "s.json", "--seed", "-1"}, {"--seed"});
  expect_usage_error({"render", "s.json", "--res", "10by10"}, {"--res: expected WxH", "\"10by10\""});
  expect_usage_error({"render", "s.json", "--res", "0x10"}, {"--res"});
  expect_usage_error({"render", "s.json", "--res", "65537x10"}, {"--res", "65536"});
  expect_usage_error({"render", "s.json", "--res", "4294967306x10"}, {"--res"});
  expect_usage_error({"render", "s.json", "--frames", "5-2"}, {"--frames", "before the start"});
  expect_usage_error({"render", "s.json", "--max-memory", "lots"}, {"--max-memory", "\"lots\""});
  expect_usage_error({"farm", "submit", "s.json", "--frames", "1-4", "--chunk", "0"}, {"--chunk"});
  expect_usage_error({"contact-sheet", "f.####.png", "-o", "s.png", "--columns", "0"}, {"--columns"});
}

TEST(ParseCli, SeveralBadOptionsAreReportedTogether) {
  ParseResult r = parse({"render", "s.json", "--spp", "0", "--res", "axb", "--frames", "x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--spp"), std::string::npos);
  EXPECT_NE(r.err.find("--res"), std::string::npos);
  EXPECT_NE(r.err.find("--frames"), std::string::npos);
}

TEST(ParseCli, UnknownOptionsAndMissingArgumentsExitTwo) {
  expect_usage_error({"render"}, {"shot"});
  expect_usage_error({"render", "s.json", "--bogus"}, {"--bogus"});
  expect_usage_error({"render", "s.json", "--spp"}, {"--spp"});
  expect_usage_error({"farm", "submit", "s.json"}, {"--frames"});
  expect_usage_error({"farm"}, {"subcommand"});
}

TEST(ParseCli, FarmAndContactSheetCommands) {
  ParseResult s = parse({"farm", "submit", "s.json", "--frames", "1-240", "--chunk", "8", "--partition", "gpu",
                         "--time", "1:00:00", "--dry-run", "--spp", "16"});
  const auto* fs = std::get_if<FarmSubmitCommand>(&s.command);
  ASSERT_NE(fs, nullptr) << s.err;
  EXPECT_EQ(fs->overrides.frames.size(), 240u);
  EXPECT_EQ(fs->chunk, 8);
  EXPECT_EQ(fs->partition, "gpu");
  EXPECT_EQ(fs->time, "1:00:00");
  EXPECT_TRUE(fs->dry_run);
  EXPECT_EQ(fs->overrides.spp, 16);
  ParseResult st = parse({"farm", "status", "1234"});
  const auto* fst = std::get_if<FarmStatusCommand>(&st.command);
  ASSERT_NE(fst, nullptr);
  EXPECT_EQ(fst->job, "1234");
  ParseResult cs = parse({"contact-sheet", "out/f.####.exr", "-o", "sheet.png", "--columns", "6", "--frames", "1-24"});
  const auto* c = std::get_if<ContactSheetCommand>(&cs.command);
  ASSERT_NE(c, nullptr) << cs.err;
  EXPECT_EQ(c->columns, 6);
  EXPECT_EQ(c->frames.size(), 24u);
}

TEST(ParseByteSize, Units) {
  EXPECT_EQ(parse_byte_size("4096"), 4096u);
  EXPECT_EQ(parse_byte_size("2K"), 2048u);
  EXPECT_EQ(parse_byte_size("512M"), 512ull << 20);
  EXPECT_EQ(parse_byte_size("8G"), 8ull << 30);
  EXPECT_EQ(parse_byte_size("1T"), 1ull << 40);
  EXPECT_FALSE(parse_byte_size("8Q"));
  EXPECT_FALSE(parse_byte_size("-1G"));
  EXPECT_FALSE(parse_byte_size(""));
  EXPECT_FALSE(parse_byte_size("1e30"));
  EXPECT_FALSE(parse_byte_size("99999999999T"));
}

}  // namespace
}  // namespace dermis

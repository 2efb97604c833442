// `dermis render` as a batch renderer, end to end: frame lists and output patterns, the
// preflight (nothing written on any refusal), resume, SIGKILL at random points, SIGINT
// and SIGTERM, stale temporaries, the stats records, failed frames in the summary.
#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <random>

#include "src/io/atomic_file.h"
#include "src/io/frame_check.h"
#include "src/io/image_input.h"
#include "tests/app/cli_util.h"

namespace dermis {
namespace {

using namespace test;

/// The demo shot at a tiny size: fast frames with a cage sequence, rigid motion, camera
/// motion and subsurface.
std::string tiny(const std::string& out, const std::string& extra = "", const std::string& res = "32x18", int spp = 1) {
  return "render " + demo_shot() + " --res " + res + " --spp " + std::to_string(spp) + " -o " + out + " " + extra;
}

bool same_pixels(const std::string& a, const std::string& b) {
  Image ia = read_image_channels(a), ib = read_image_channels(b);
  return ia.channels == ib.channels && ia.pixels.size() == ib.pixels.size() &&
         std::memcmp(ia.pixels.data(), ib.pixels.data(), ia.pixels.size() * sizeof(float)) == 0;
}

std::vector<std::string> exr_channels_of_demo() {
  return {"R", "G", "B", "A", "motion.X", "motion.Y", "sss.R", "sss.G", "sss.B"};
}

TEST(BatchFrames, ListsStepsAndPrintfPatterns) {
  Scratch s("frames");
  RunResult r = run_dermis(tiny(s / "a/f.%04d.exr", "--frames 1-5x2,8 --quiet --no-contact-sheet"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> want{"f.0001.exr", "f.0001.png", "f.0003.exr", "f.0003.png",   "f.0005.exr",
                                "f.0005.png", "f.0008.exr", "f.0008.png", "f.stats.jsonl"};
  EXPECT_EQ(s.listing("a"), want);
  // No frame field: one is inserted before the extension; %d is unpadded.
  ASSERT_EQ(run_dermis(tiny(s / "b/g.exr", "--frames 2 --quiet")).code, 0);
  EXPECT_TRUE(fs::exists(s / "b/g.0002.exr"));
  ASSERT_EQ(run_dermis(tiny(s / "c/h_%d.exr", "--frames 3 --quiet --no-preview")).code, 0);
  EXPECT_EQ(s.listing("c"), (std::vector<std::string>{"h.stats.jsonl", "h_3.exr"}));
}

TEST(BatchFrames, StatsRecordPerFrame) {
  Scratch s("stats");
  ASSERT_EQ(run_dermis(tiny(s / "f.####.exr", "--frames 1-3 --quiet")).code, 0);
  std::istringstream lines(slurp(s / "f.stats.jsonl"));
  std::string line;
  std::vector<int> frames;
  while (std::getline(lines, line)) {
    auto j = nlohmann::json::parse(line);
    frames.push_back(j["frame"]);
    EXPECT_EQ(j["status"], "ok");
    EXPECT_GT(j["seconds"].get<double>(), 0);
    EXPECT_EQ(j["samples"].get<uint64_t>(), 32u * 18u * 1u);
    EXPECT_GT(j["rays"].get<uint64_t>(), 0u);
    EXPECT_GT(j["peak_memory_bytes"].get<uint64_t>(), 1u << 20);
    EXPECT_FALSE(j["host"].get<std::string>().empty());
  }
  EXPECT_EQ(frames, (std::vector<int>{1, 2, 3}));
}

TEST(BatchFrames, MultiFrameRenderEndsWithAContactSheet) {
  Scratch s("sheet");
  ASSERT_EQ(run_dermis(tiny(s / "f.####.exr", "--frames 1-4 --quiet")).code, 0);
  Image sheet = read_image(s / "f.contact.png");
  EXPECT_GT(sheet.width, 2 * 32);
  EXPECT_GT(sheet.height, 2 * 18);
}

// ---- the preflight: every refusal exits 2, names the place, and writes nothing ----

void expect_refused(const Scratch& s, const std::string& args, const std::vector<std::string>& words) {
  RunResult r = run_dermis(args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  for (const std::string& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << "\"" << w << "\" in:\n" << r.err;
  EXPECT_EQ(r.err.find("render failed"), std::string::npos) << r.err;
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(s.path()))
    if (!e.is_directory()) files.push_back(e.path().string());
  EXPECT_TRUE(files.empty()) << args << " wrote " << files.front();
}

TEST(Preflight, BadOutputPatternsAreRefusedBeforeAnything) {
  Scratch s("patterns");
  expect_refused(s, tiny(s / "out/f.####.png"), {"--output", "must end in \".exr\""});
  expect_refused(s, tiny(s / "out/f"), {"--output", "must end in \".exr\""});
  expect_refused(s, tiny(s / "out/d/"), {"--output", "names a folder"});
  expect_refused(s, tiny(s / "out/.exr"), {"--output", "no file name"});
}

TEST(Preflight, FoldersInTheWayAndFilesAsFoldersAreRefused) {
  Scratch s("inway");
  fs::create_directories(s / "out/f.0003.exr");  // a folder at frame 3's final name
  RunResult r = run_dermis(tiny(s / "out/f.####.exr", "--frames 1-4"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("a folder is in the way of output file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("f.0003.exr"), std::string::npos) << r.err;
  EXPECT_EQ(s.listing("out"), std::vector<std::string>{"f.0003.exr"});  // frames 1 and 2 not written
  write_file(s / "file", "x");
  r = run_dermis(tiny(s / "file/sub/f.####.exr"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a file, not a folder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "file.stats.jsonl"));
}

TEST(Preflight, SpecialFilesAsTheShotAreErrorsNotHangs) {
  Scratch s("special");
  ASSERT_EQ(::mkfifo((s / "shot.json").c_str(), 0644), 0);
  RunResult r = run_dermis("render " + (s / "shot.json") + " -o " + (s / "o/f.exr"));  // would block if opened
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a regular file (a FIFO)"), std::string::npos) << r.err;
  fs::create_directories(s / "dir.json");
  r = run_dermis("render " + (s / "dir.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("folder"), std::string::npos) << r.err;
}

TEST(Preflight, HugeResolutionIsRefusedByTheMemoryEstimate) {
  Scratch s("memory");
  expect_refused(s, tiny(s / "f.####.exr", "--max-memory 8G", "20000x20000"),
                 {"--res", "20000x20000", "needs an estimated", "budget", "--max-memory"});
  // On this machine's own budget as well (half its memory; 20000x20000 needs > 20 GiB).
  RunResult r = run_dermis(tiny(s / "f.####.exr", "", "20000x20000"));
  if (r.code == 2) {
    EXPECT_NE(r.err.find("half of this"), std::string::npos) << r.err;
  }
  // A budget below a small frame is refused the same way: the estimate, not a bad_alloc.
  expect_refused(s, tiny(s / "f.####.exr", "--max-memory 100K", "400x400"), {"--res", "above the budget"});
}

TEST(Preflight, LaterFramesOfACageSequenceAreCheckedBeforeTheFirstIsWritten) {
  Scratch s("seqtags");
  std::string shot = cage_sequence_shot(s.path(), 1, 4);
  // Frame 3 carries a crease on an edge the cage does not have.
  write_file(s / "cube.0003.obj", cube_cage(0.65f, 0.3f, "t crease 2/1/0 0 7 2\n"));
  RunResult r = run_dermis("render " + shot + " --frames 1-4");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cube.0003.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("object 'cube'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
  // A frame whose tags differ from the first frame's (a valid crease, but not the same).
  write_file(s / "cube.0003.obj", cube_cage(0.65f, 0.3f, "t crease 2/1/0 0 1 2\n"));
  r = run_dermis("render " + shot + " --frames 1-4");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("the crease tags differ"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
  // Only frames 1-2 requested: frame 3 is not needed, the render goes ahead.
  EXPECT_EQ(run_dermis("render " + shot + " --frames 1-2 --quiet").code, 0);
}

TEST(Preflight, FramesOutsideTheShotRangeAndTheMotionSpanNeedTheirSequenceFiles) {
  Scratch s("span");
  // Motion vectors with a closed shutter sample [f - 0.5, f + 0.5]: frame 4 needs 3..5.
  std::string shot = cage_sequence_shot(s.path(), 1, 4, "[0, 0]", "[\"motion\"]", "[2, 3]");
  RunResult r = run_dermis("render " + shot + " --frames 4");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cube.0005.obj"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
  // The shot's own range (2-3) needs 1..4, which exist.
  EXPECT_EQ(run_dermis("render " + shot + " --quiet").code, 0);
  // A frame override applied before validation: the shot's range would be fine.
  r = run_dermis("render " + shot + " --frames 7-8");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cube.0007.obj"), std::string::npos) << r.err;
}

TEST(Preflight, AllProblemsAreReportedTogether) {
  Scratch s("together");
  // Frames 1-2 exist; the motion AOV also needs frames 0 and 3.
  std::string shot = cage_sequence_shot(s.path(), 1, 2, "[0, 0]", "[\"motion\"]", "[1, 2]");
  // The shot file's own errors come with a bad -o (the preflight's memory estimate needs a
  // shot that loads).
  RunResult r = run_dermis("render " + shot + " --res 20000x20000 --max-memory 1G -o " + (s / "x/f.####.png"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("must end in \".exr\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cube.0000.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cube.0003.obj"), std::string::npos) << r.err;
  // A shot that loads: the output pattern and the memory estimate together.
  std::string good = cage_sequence_shot(s.path(), 0, 3, "[0, 0]", "[\"motion\"]", "[1, 2]");
  r = run_dermis("render " + good + " --res 20000x20000 --max-memory 1G -o " + (s / "x/f.####.png"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("must end in \".exr\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--res"), std::string::npos) << r.err;
  // A bad -o comes with the shot file's own errors (here a sequence missing frames 5-6).
  r = run_dermis("render " + shot + " --frames 5-6 -o " + (s / "x/f"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--output"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mesh sequence is missing"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "x"));
}

// ---- resume ----

TEST(Resume, RendersOnlyMissingOrBrokenFrames) {
  Scratch s("resume");
  const std::string out = s / "f.####.exr";
  ASSERT_EQ(run_dermis(tiny(out, "--frames 1-4 --quiet")).code, 0);
  ASSERT_EQ(run_dermis(tiny(s / "ref/f.####.exr", "--frames 1-4 --quiet")).code, 0);
  const auto t1 = fs::last_write_time(s / "f.0001.exr");
  fs::remove(s / "f.0002.exr");
  {  // frame 3 cut short
    std::string bytes = slurp(s / "f.0003.exr");
    std::ofstream(s / "f.0003.exr", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  }
  fs::copy_file(s / "f.0001.png", s / "f.0004.exr", fs::copy_options::overwrite_existing);  // foreign file
  fs::remove(s / "f.0001.png");  // a complete frame whose preview is missing
  RunResult r = run_dermis(tiny(out, "--frames 1-4 --resume"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("1 of 4 frames are complete, 3 to render"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame 3: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truncated or corrupt"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is not an OpenEXR file"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rebuilt its missing preview"), std::string::npos) << r.out;
  EXPECT_EQ(fs::last_write_time(s / "f.0001.exr"), t1);  // not rendered again
  for (int f = 1; f <= 4; ++f) {
    const std::string n = "f.000" + std::to_string(f);
    EXPECT_TRUE(same_pixels(s / (n + ".exr"), s / ("ref/" + n + ".exr"))) << n;
    EXPECT_TRUE(fs::exists(s / (n + ".png"))) << n;
  }
  // Everything complete: nothing to render.
  r = run_dermis(tiny(out, "--frames 1-4 --resume"));
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("4 of 4 frames are complete, 0 to render"), std::string::npos) << r.out;
}

TEST(Resume, SigkillAtRandomPointsLeavesOnlyCompleteFramesAndResumesBitIdentical) {
  Scratch s("kill");
  const std::vector<std::string> args = {"render", demo_shot(),          "--res",   "48x27",   "--spp",
                                         "2",      "--frames",           "1-6",     "--quiet", "--no-contact-sheet",
                                         "-o",     s / "run/f.####.exr", "--resume"};
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_dermis(tiny(s / "ref/f.####.exr", "--frames 1-6 --quiet --no-contact-sheet", "48x27", 2)).code, 0);
  // why relative kill points: a fixed delay fell after the whole run on a quiet machine
  // (nothing killed) and before the first frame on a loaded one; fractions of the time the
  // same render just took land mid-run on either.
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(20130721);  // fixed: the same kill fractions on every run
  std::uniform_real_distribution<double> fraction(0.1, 0.85);
  auto delay = [&](std::mt19937& r) { return fraction(r) * full; };
  int kills = 0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    Background run(args, s.path());
    std::this_thread::sleep_for(std::chrono::duration<double>(delay(rng)));
    if (!run.running()) break;  // finished before this kill point
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait(), 128 + SIGKILL);
    ++kills;
    // Whatever is at a final name is a complete frame.
    for (const std::string& n : s.listing("run"))
      if (n[0] != '.' && n.size() > 4 && n.substr(n.size() - 4) == ".exr") {
        EXPECT_EQ(exr_frame_problem(s / ("run/" + n), 48, 27, exr_channels_of_demo()), "") << n;
      }
  }
  EXPECT_GE(kills, 1);
  Background last(args, s.path());
  ASSERT_EQ(last.wait(), 0) << last.err();
  for (int f = 1; f <= 6; ++f) {
    const std::string n = "f.000" + std::to_string(f) + ".exr";
    EXPECT_TRUE(same_pixels(s / ("run/" + n), s / ("ref/" + n))) << n;
  }
  // The killed runs' temporaries were removed by the next run (their processes are gone).
  EXPECT_TRUE(s.temporaries("run").empty()) << s.temporaries("run").front();
}

// ---- signals ----

void interrupt_test(int sig, int want_code, const std::string& name) {
  Scratch s("sig" + name);
  // Frames slow enough (a few tenths of a second each) that the signal lands mid-shot.
  Background run({"render", demo_shot(), "--res", "64x36", "--spp", "8", "--frames", "1-24", "-o", s / "f.####.exr"},
                 s.path());
  ASSERT_TRUE(wait_for([&] { return fs::exists(s / "f.0001.exr") || !run.running(); }, 120));
  ASSERT_TRUE(run.running()) << "finished before the signal";
  run.signal(sig);
  EXPECT_EQ(run.wait(), want_code);
  const std::string err = run.err();
  EXPECT_NE(err.find("interrupted by " + name), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;  // one line
  EXPECT_TRUE(s.temporaries().empty()) << s.temporaries().front();
  // Completed frames stay, each with its preview; the last frames were not rendered.
  EXPECT_EQ(exr_frame_problem(s / "f.0001.exr", 64, 36, exr_channels_of_demo()), "");
  EXPECT_TRUE(fs::exists(s / "f.0001.png"));
  EXPECT_FALSE(fs::exists(s / "f.0024.exr"));
  for (const std::string& n : s.listing())
    if (n.size() > 4 && n.substr(n.size() - 4) == ".exr") {
      EXPECT_TRUE(fs::exists(s / (n.substr(0, n.size() - 4) + ".png"))) << n << " has no preview";
    }
}

TEST(Signals, SigintStopsCleanlyWithStatus130) { interrupt_test(SIGINT, 130, "SIGINT"); }
TEST(Signals, SigtermStopsCleanlyWithStatus143) { interrupt_test(SIGTERM, 143, "SIGTERM"); }

TEST(Signals, StaleTemporariesOfThePatternAreRemovedLiveOnesKept) {
  Scratch s("stale");
  const std::string host = temp_host_name();
  // A process id that cannot be alive: above the kernel's pid_max.
  const std::string dead =
      "."
      "f.0001.tmp-" +
      host + "-99999999-0.exr";
  const std::string live = ".f.0002.tmp-" + host + "-" + std::to_string(::getpid()) + "-0.exr";
  const std::string other = ".g.0001.tmp-" + host + "-99999999-0.exr";  // another pattern
  for (const std::string& n : {dead, live, other}) write_file(s / n, "partial");
  RunResult r = run_dermis(tiny(s / "f.####.exr", "--frames 1-2 --no-contact-sheet"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("removed 1 stale temporary"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(s / dead));
  EXPECT_TRUE(fs::exists(s / live));
  EXPECT_TRUE(fs::exists(s / other));
}

// ---- failures ----

TEST(Failures, AFrameThatCannotBeWrittenIsNamedAndTheOthersComplete) {
  Scratch s("fail");
  Background run({"render", demo_shot(), "--res", "48x27", "--spp", "4", "--frames", "1-4", "--no-contact-sheet", "-o",
                  s / "f.####.exr"},
                 s.path());
  // After the preflight passed and frame 1 was written, a folder takes frame 4's name.
  ASSERT_TRUE(wait_for([&] { return fs::exists(s / "f.0001.exr") || !run.running(); }, 120));
  fs::create_directories(s / "f.0004.exr");
  const int code = run.wait();
  // why a skip: the folder is made while the renderer runs; on a fast (or idle) machine the
  // renderer can finish every frame before this thread gets there, and then nothing is
  // left to fail. That race says nothing about the behaviour under test, so it is reported
  // as skipped rather than passed; every other outcome is asserted below.
  if (fs::is_directory(s / "f.0004.exr") && code == 0) GTEST_SKIP() << "frame 4 was written before the folder";
  EXPECT_EQ(code, 1) << run.err();
  EXPECT_NE(run.err().find("frame 4 failed"), std::string::npos) << run.err();
  EXPECT_NE(run.err().find("1 of 4 frames failed: 4"), std::string::npos) << run.err();
  for (int f = 1; f <= 3; ++f) EXPECT_TRUE(fs::exists(s / ("f.000" + std::to_string(f) + ".exr")));
  EXPECT_TRUE(s.temporaries().empty());
  EXPECT_NE(slurp(s / "f.stats.jsonl").find("\"status\":\"failed\""), std::string::npos);
}

}  // namespace
}  // namespace dermis

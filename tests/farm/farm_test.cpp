// `dermis farm` against a real Slurm cluster: a single-node cluster on this machine
// (tests/farm/slurm_cluster.sh: munged, slurmctld and slurmd in the foreground, started and
// stopped by PID, configuration and state in a temporary folder). A 6-frame shot is
// submitted in chunks of 2 with one task made to fail once; the test polls squeue, then
// checks that the task was requeued and the shot completed, and that every frame equals
// the frame rendered locally. Skipped, saying why, only when the Slurm packages cannot be
// installed (or without root, which slurmd needs to launch jobs).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <regex>

#include "src/app/farm.h"
#include "src/io/image_input.h"
#include "tests/app/cli_util.h"

namespace dermis {
namespace {

using namespace test;

bool have(const std::string& tool) {
  std::string out, err;
  return run_capture({"sh", "-c", "command -v " + tool}, out, err) == 0;
}

bool slurm_installed() { return have("sbatch") && have("slurmctld") && have("slurmd") && have("munged"); }

bool same_pixels(const std::string& a, const std::string& b) {
  Image ia = read_image_channels(a), ib = read_image_channels(b);
  return ia.channels == ib.channels && ia.pixels.size() == ib.pixels.size() &&
         std::memcmp(ia.pixels.data(), ib.pixels.data(), ia.pixels.size() * sizeof(float)) == 0;
}

class LocalSlurm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (::geteuid() != 0) {
      skip_ = "needs root: slurmd launches jobs as their user";
      return;
    }
    if (!slurm_installed()) {
      // why: the suite may run on a machine without them; Debian's packages install in seconds.
      std::string out, err;
      run_capture({"sh", "-c",
                   "DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=120 install -y -qq "
                   "--no-install-recommends slurmctld slurmd slurm-client munge"},
                  out, err);
      if (!slurm_installed()) {
        skip_ =
            "the Slurm packages (slurmctld slurmd slurm-client munge) are not installed and apt-get could not "
            "install them: " +
            err.substr(0, 300);
        return;
      }
    }
    dir_ = new Scratch("slurm");
    std::string out, err;
    const int rc = run_capture(
        {source_dir() + "/tests/farm/slurm_cluster.sh", "start", (dir_->path() / "cluster").string()}, out, err);
    if (rc != 0) {
      start_error_ = "the local cluster did not start:\n" + out + err;
      return;
    }
    ::setenv("SLURM_CONF", (dir_->path() / "cluster/slurm.conf").c_str(), 1);
  }
  static void TearDownTestSuite() {
    if (dir_) {
      std::string out, err;
      run_capture({source_dir() + "/tests/farm/slurm_cluster.sh", "stop", (dir_->path() / "cluster").string()}, out,
                  err);
      delete dir_;
      dir_ = nullptr;
    }
  }
  void SetUp() override {
    // why a skip: without root or without installable Slurm packages no cluster can run
    // here (the reason is printed); a cluster that fails to start is an error, not a skip.
    if (!skip_.empty()) GTEST_SKIP() << skip_;
    ASSERT_TRUE(start_error_.empty()) << start_error_;
  }
  static std::string skip_, start_error_;
  static Scratch* dir_;
};
std::string LocalSlurm::skip_, LocalSlurm::start_error_;
Scratch* LocalSlurm::dir_ = nullptr;

/// Polls squeue until none of `jobs` (comma-separated) is listed; false on timeout.
bool wait_for_jobs(const std::string& jobs, double seconds) {
  return wait_for(
      [&] {
        std::string out, err;
        int rc = run_capture({"squeue", "-h", "-j", jobs, "-o", "%i"}, out, err);
        // why: squeue exits 1 once every listed job has left the queue (MinJobAge keeps
        // them for scontrol, not for squeue).
        return rc == 0 ? out.find_first_not_of(" \n") == std::string::npos
                       : err.find("Invalid job id") != std::string::npos;
      },
      seconds);
}

TEST_F(LocalSlurm, ShotInChunksWithOneRequeuedTaskCompletesWithFramesEqualToLocalOnes) {
  const fs::path d = dir_->path();
  const std::string res = "32x18", spp = "2";
  // The same frames rendered here, for reference (another thread count than the tasks').
  RunResult local = run_dermis("render " + demo_shot() + " --frames 1-6 --res " + res + " --spp " + spp +
                               " --threads 2 --quiet -o " + (d / "local/f.####.exr").string());
  ASSERT_EQ(local.code, 0) << local.err;
  // The task of frames 3-4 fails on its first attempt: a wrapper in front of dermis.
  const fs::path wrapper = d / "fail_once.sh", marker = d / "failed_once";
  write_file(wrapper,
             "#!/bin/sh\n# Fails the first attempt of the task of frames 3-4, then runs dermis.\n"
             "case \" $* \" in *\" --frames 3-4 \"*) if [ ! -e '" +
                 marker.string() + "' ]; then touch '" + marker.string() +
                 "'; echo 'injected failure' >&2; exit 1; fi;; esac\nexec '" + dermis_bin() + "' \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  const auto t0 = std::chrono::steady_clock::now();
  RunResult sub = run_dermis("farm submit " + demo_shot() + " --frames 1-6 --chunk 2 --res " + res + " --spp " + spp +
                             " -o " + (d / "farm/f.####.exr").string() + " --farm-dir " + (d / "job").string() +
                             " --dermis-bin " + wrapper.string());
  ASSERT_EQ(sub.code, 0) << sub.out << sub.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(sub.out, m, std::regex("array job ([0-9]+) \\(3 tasks\\) and finishing job ([0-9]+)")))
      << sub.out;
  const std::string array = m[1], finish = m[2];
  ASSERT_TRUE(wait_for_jobs(array + "," + finish, 300)) << "jobs still queued after 5 minutes";
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("farm: 6 frames through the local cluster in %.1f s (%.1f frames per minute, one requeue)\n", seconds,
              6 * 60 / seconds);

  // Every frame there, equal to the local frame.
  for (int f = 1; f <= 6; ++f) {
    const std::string n = "f.000" + std::to_string(f) + ".exr";
    ASSERT_TRUE(fs::exists(d / "farm" / n)) << n << "\n" << slurp(d / "job/logs/task-0.log");
    EXPECT_TRUE(same_pixels((d / "farm" / n).string(), (d / "local" / n).string())) << n;
  }
  // The failed task was requeued once and its second attempt rendered the frames.
  EXPECT_TRUE(fs::exists(marker));
  const std::string log = slurp(d / "job/logs/task-1.log");
  EXPECT_NE(log.find("injected failure"), std::string::npos) << log;
  EXPECT_NE(log.find("requeueing it once"), std::string::npos) << log;
  EXPECT_NE(log.find("attempt 2"), std::string::npos) << log;
  std::string out, err;
  ASSERT_EQ(run_capture({"scontrol", "-o", "show", "job", array + "_1"}, out, err), 0) << err;
  EXPECT_NE(out.find("Restarts=1"), std::string::npos) << out;
  EXPECT_NE(out.find("JobState=COMPLETED"), std::string::npos) << out;
  // The finishing job ran after the array and found every frame.
  EXPECT_NE(slurp(d / "job/logs/finish.log").find("finished, exit 0"), std::string::npos)
      << slurp(d / "job/logs/finish.log");
  EXPECT_TRUE(fs::exists(d / "farm/f.contact.png"));
  // farm status agrees.
  RunResult st = run_dermis("farm status " + array);
  EXPECT_EQ(st.code, 0) << st.out << st.err;
  EXPECT_NE(st.out.find("6 of 6 done"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("1 requeued"), std::string::npos) << st.out;
}

TEST_F(LocalSlurm, StatusOfAnUnknownJobNamesTheWayOut) {
  RunResult st = run_dermis("farm status 987654");
  EXPECT_EQ(st.code, 2);
  EXPECT_NE(st.err.find("--manifest"), std::string::npos) << st.err;
}

// ---- without a cluster ----

TEST(FarmSubmit, DryRunWritesTheScriptsAndSubmitsNothing) {
  Scratch s("farm_dry");
  RunResult r = run_dermis("farm submit " + demo_shot() + " --frames 1-10 --chunk 4 --partition render --time 0:30:00" +
                           " --res 32x18 -o " + (s / "out/f.####.exr") + " --farm-dir " + (s / "job") + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("dry run, nothing submitted"), std::string::npos) << r.out;
  const std::string tasks = slurp(s / "job/tasks.sh"), finish = slurp(s / "job/finish.sh");
  EXPECT_NE(tasks.find("#SBATCH --array=0-2"), std::string::npos) << tasks;
  EXPECT_NE(tasks.find("chunks=( 1-4 5-8 9-10 )"), std::string::npos) << tasks;
  EXPECT_NE(tasks.find("#SBATCH --partition=render"), std::string::npos);
  EXPECT_NE(tasks.find("#SBATCH --time=0:30:00"), std::string::npos);
  EXPECT_NE(tasks.find("--resume"), std::string::npos);
  EXPECT_NE(tasks.find("scontrol requeue"), std::string::npos);
  EXPECT_NE(finish.find("contact-sheet"), std::string::npos);
  EXPECT_NE(finish.find("--frames 1-10"), std::string::npos);
  EXPECT_TRUE(fs::exists(s / "job/manifest.json"));
  EXPECT_FALSE(fs::exists(s / "out"));  // nothing rendered
}

TEST(FarmSubmit, BadInputIsRefusedBeforeAnythingIsWrittenOrQueued) {
  Scratch s("farm_bad");
  RunResult r = run_dermis("farm submit " + demo_shot() + " --frames 1-30 -o " + (s / "out/f.####.png") +
                           " --farm-dir " + (s / "job") + " --dry-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("must end in \".exr\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mesh sequence is missing"), std::string::npos) << r.err;  // frames 26-31 do not exist
  EXPECT_TRUE(s.listing().empty());
}

TEST(FarmHelpers, QuotingAndTaskIds) {
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(parse_slurm_task_ids("3"), std::vector<int>{3});
  EXPECT_EQ(parse_slurm_task_ids("0-3%2"), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(parse_slurm_task_ids("[1,4-5]"), (std::vector<int>{1, 4, 5}));
  EXPECT_TRUE(parse_slurm_task_ids("x").empty());
  std::string out, err;
  EXPECT_EQ(run_capture({"sh", "-c", "echo out; echo err >&2; exit 3"}, out, err), 3);
  EXPECT_EQ(out, "out\n");
  EXPECT_EQ(err, "err\n");
  EXPECT_EQ(run_capture({"/nonexistent/tool"}, out, err), -1);
}

}  // namespace
}  // namespace dermis

#include "src/io/atomic_file.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "src/core/error.h"
#include "tests/io/io_test_util.h"

namespace dermis {
namespace {

using test::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), {}};
}

TEST(AtomicFile, TemporaryIsAHiddenSiblingWithTheSameExtension) {
  TempDir dir;
  AtomicFile f(dir / "out/frame.0007.exr");
  const std::filesystem::path t(f.temp_path());
  EXPECT_EQ(t.parent_path(), dir.path() / "out");
  EXPECT_EQ(t.extension(), ".exr");
  EXPECT_EQ(t.filename().string()[0], '.');
  EXPECT_TRUE(std::filesystem::is_directory(dir.path() / "out"));
}

TEST(AtomicFile, CommitReplacesAndUncommittedIsRemoved) {
  TempDir dir;
  const std::string path = dir / "a.txt";
  std::ofstream(path) << "old";
  {
    AtomicFile f(path);
    std::ofstream(f.temp_path()) << "abandoned";
  }
  EXPECT_EQ(slurp(path), "old");
  EXPECT_EQ(dir.listing(), std::vector<std::string>{"a.txt"});
  {
    AtomicFile f(path);
    std::ofstream(f.temp_path()) << "new";
    f.commit();
  }
  EXPECT_EQ(slurp(path), "new");
  EXPECT_EQ(dir.listing(), std::vector<std::string>{"a.txt"});
}

TEST(AtomicFile, TwoWritersOfOneFileGetDistinctTemporaries) {
  TempDir dir;
  AtomicFile a(dir / "f.png"), b(dir / "f.png");
  EXPECT_NE(a.temp_path(), b.temp_path());
}

TEST(AtomicFile, NameNearTheFileNameLimitStillWorks) {
  TempDir dir;
  const std::string path = dir / (std::string(246, 'x') + ".exr");  // 250 bytes
  AtomicFile f(path);
  EXPECT_LE(std::filesystem::path(f.temp_path()).filename().string().size(), 255u);
  std::ofstream(f.temp_path()) << "ok";
  f.commit();
  EXPECT_EQ(slurp(path), "ok");
}

TEST(AtomicFile, TemporaryNamesTheHostAndProcess) {
  TempDir dir;
  AtomicFile f(dir / "f.exr");
  const std::string name = std::filesystem::path(f.temp_path()).filename().string();
  // ".f.tmp-<host>-<pid>@<start ticks>-<n>.exr"
  const std::string head = ".f.tmp-" + temp_host_name() + "-" + std::to_string(::getpid()) + "@";
  ASSERT_EQ(name.rfind(head, 0), 0u) << name;
  const std::string rest = name.substr(head.size());
  const size_t dash = rest.find('-');
  ASSERT_NE(dash, std::string::npos) << name;
  EXPECT_GT(std::stoll(rest.substr(0, dash)), 0) << name;
  const std::string tail = rest.substr(dash + 1);  // "<n>.exr"
  EXPECT_EQ(tail.substr(tail.size() - 4), ".exr") << name;
  EXPECT_EQ(tail.substr(0, tail.size() - 4).find_first_not_of("0123456789"), std::string::npos) << name;
}

TEST(StaleTemporaries, AReusedPidDoesNotKeepADeadWritersFileAlive) {
  // The file of a process with this process's pid but another start time (its pid was
  // reused by this process) is stale; this process's own file is live.
  TempDir dir;
  AtomicFile mine(dir / "f.0001.exr");
  std::ofstream(mine.temp_path()) << "x";
  const std::string own = std::filesystem::path(mine.temp_path()).filename().string();
  const size_t at = own.find('@'), dash = own.find('-', at);
  ASSERT_NE(at, std::string::npos) << own;
  const long long start = std::stoll(own.substr(at + 1, dash - at - 1));
  const std::string reused =
      ".f.0002.tmp-" + temp_host_name() + "-" + std::to_string(::getpid()) + "@" + std::to_string(start + 1) + "-0.exr";
  std::ofstream(dir / reused) << "x";
  std::vector<std::string> stale = stale_temporaries({dir / "f.0001.exr", dir / "f.0002.exr"});
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(std::filesystem::path(stale[0]).filename().string(), reused);
}

TEST(AtomicCommitGroup, FilesAppearTogetherOrNotAtAll) {
  TempDir dir;
  {
    AtomicCommitGroup group;
    AtomicFile a(dir / "f.png"), b(dir / "f.exr");
    std::ofstream(a.temp_path()) << "png";
    std::ofstream(b.temp_path()) << "exr";
    a.commit();
    b.commit();
    EXPECT_FALSE(std::filesystem::exists(dir / "f.png"));  // deferred
    group.commit();
  }
  EXPECT_EQ(slurp(dir / "f.png"), "png");
  EXPECT_EQ(slurp(dir / "f.exr"), "exr");
  {
    AtomicCommitGroup group;  // abandoned: nothing appears, nothing is left
    AtomicFile a(dir / "g.png");
    std::ofstream(a.temp_path()) << "png";
    a.commit();
  }
  EXPECT_EQ(dir.listing(), (std::vector<std::string>{"f.exr", "f.png"}));
}

TEST(AtomicFile, LiveTemporariesCanBeRemovedFromASignalHandler) {
  TempDir dir;
  AtomicFile a(dir / "a.exr");
  std::ofstream(a.temp_path()) << "partial";
  {
    AtomicFile done(dir / "b.exr");
    std::ofstream(done.temp_path()) << "complete";
    done.commit();
  }
  remove_live_temporaries();
  EXPECT_EQ(dir.listing(), std::vector<std::string>{"b.exr"});  // committed files stay
}

TEST(StaleTemporaries, OnlyThoseOfGoneProcessesAndOldForeignOnes) {
  TempDir dir;
  const std::string host = temp_host_name();
  auto touch = [&](const std::string& n) { std::ofstream(dir / n) << "x"; };
  touch(".f.0001.tmp-" + host + "-99999999-0.exr");                            // gone: stale
  touch(".f.0002.tmp-" + host + "-" + std::to_string(::getpid()) + "-0.exr");  // this process: live
  touch(".f.0003.tmp-otherhost-12-0.exr");                                     // another host, fresh
  touch(".f.0001.tmp-" + host + "-99999999-1.png");                            // a PNG not asked for
  touch(".g.0001.tmp-" + host + "-99999999-0.exr");                            // another pattern
  touch("f.0004.exr");                                                         // not a temporary
  const std::vector<std::string> finals = {dir / "f.0001.exr", dir / "f.0002.exr", dir / "f.0003.exr"};
  std::vector<std::string> stale = stale_temporaries(finals);
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(std::filesystem::path(stale[0]).filename().string(), ".f.0001.tmp-" + host + "-99999999-0.exr");
  // Another host's temporary counts once it is older than the limit.
  EXPECT_EQ(stale_temporaries(finals, -1.0).size(), 2u);
}

}  // namespace
}  // namespace dermis

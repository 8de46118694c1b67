// writeFileAtomically and AtomicFile (issue 30, items 9 and 10): a planted symbolic link is
// replaced, never followed; a failure leaves no temporary; two writers never share a
// temporary name.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "test_paths.h"
#include "tourgen/base/safe_write.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::slurp;

class SafeWrite : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_safe_write_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "out");
    fs::create_directories(dir_ / "victim");
    std::ofstream(dir_ / "victim" / "thesis.txt") << "four years of work\n";
  }
  void TearDown() override {
    fs::permissions(dir_ / "out", fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  /// Names in `dir` other than `keep`.
  static std::vector<std::string> others(const fs::path& dir, const std::set<std::string>& keep) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir))
      if (!keep.count(e.path().filename().string())) names.push_back(e.path().filename().string());
    return names;
  }
  fs::path dir_;
};

TEST_F(SafeWrite, APlantedSymlinkIsReplacedAndItsTargetIsUntouched) {
  const fs::path link = dir_ / "out" / "frames.csv";
  fs::create_symlink("../victim/thesis.txt", link);
  std::string why;
  ASSERT_TRUE(writeFileAtomically(link.string(), "frame,t,visible_fraction\n", why)) << why;
  EXPECT_EQ(slurp(dir_ / "victim" / "thesis.txt"), "four years of work\n");
  EXPECT_FALSE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(link)));
  EXPECT_EQ(slurp(link), "frame,t,visible_fraction\n");
  EXPECT_EQ(others(dir_ / "out", {"frames.csv"}), std::vector<std::string>{});
}

TEST_F(SafeWrite, AStreamedFileIsReplacedWholeOnCommitOnly) {
  const fs::path p = dir_ / "out" / "guide.csv";
  std::ofstream(p) << "old\n";
  AtomicFile f;
  std::string why;
  ASSERT_TRUE(f.open(p.string(), why)) << why;
  std::fputs("new\n", f.file());
  EXPECT_EQ(slurp(p), "old\n");  // not yet
  ASSERT_TRUE(f.commit(why)) << why;
  EXPECT_EQ(slurp(p), "new\n");
  EXPECT_EQ(others(dir_ / "out", {"guide.csv"}), std::vector<std::string>{});
  {
    AtomicFile g;  // abandoned: the old file stays, no temporary is left
    ASSERT_TRUE(g.open(p.string(), why)) << why;
    std::fputs("half", g.file());
  }
  EXPECT_EQ(slurp(p), "new\n");
  EXPECT_EQ(others(dir_ / "out", {"guide.csv"}), std::vector<std::string>{});
}

TEST_F(SafeWrite, TheProcPathReachesTheTemporaryEvenIfItsNameIsReplaced) {
  const fs::path p = dir_ / "out" / "objects.json";
  AtomicFile f;
  std::string why;
  ASSERT_TRUE(f.open(p.string(), why)) << why;
  if (f.procPath().empty()) GTEST_SKIP() << "no /proc";
  // Someone swaps the temporary's name for a link to the victim: the library that opens
  // by name still writes our file.
  const std::string temp = f.tempPath();
  fs::rename(temp, dir_ / "moved-away");
  fs::create_symlink(dir_ / "victim" / "thesis.txt", temp);
  std::ofstream(f.procPath(), std::ios::binary | std::ios::trunc) << "{}\n";
  EXPECT_EQ(slurp(dir_ / "victim" / "thesis.txt"), "four years of work\n");
  EXPECT_EQ(slurp(dir_ / "moved-away"), "{}\n");
  fs::remove(temp);
  f.abandon();
}

TEST_F(SafeWrite, AReadOnlyFolderFailsWithAReasonAndLeavesNothing) {
  const fs::path out = dir_ / "out";
  std::ofstream(out / "report.json") << "old\n";
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
  const pid_t child = ::fork();
  if (child == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);  // root writes anywhere
    std::string why;
    const bool ok = writeFileAtomically((out / "report.json").string(), "new\n", why);
    ::_exit(ok ? 1 : why.find("report.json") == std::string::npos || why.find("ermission") == std::string::npos ? 2 : 0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  fs::permissions(out, fs::perms::owner_all);
  EXPECT_EQ(slurp(out / "report.json"), "old\n");
  EXPECT_EQ(others(out, {"report.json"}), std::vector<std::string>{});
}

TEST_F(SafeWrite, AWriteThatFailsAtTheFlushFailsTheCommitAndLeavesNoTemporary) {
  // A file-size limit (as a full disk) refuses the bytes only when stdio flushes them.
  const fs::path p = dir_ / "out" / "tour.wrl";
  std::ofstream(p) << "old\n";
  const pid_t child = ::fork();
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{1024, 1024};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::string why;
    const bool ok = writeFileAtomically(p.string(), std::string(64 * 1024, 'x'), why);
    ::_exit(ok ? 1 : why.find("tour.wrl") == std::string::npos ? 2 : 0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_EQ(slurp(p), "old\n");
  EXPECT_EQ(others(dir_ / "out", {"tour.wrl"}), std::vector<std::string>{});
}

TEST_F(SafeWrite, TempNamesDifferPerCallAndAreRecognised) {
  const std::string a = uniqueTempPath("out/frames/frame_000781.png"), b = uniqueTempPath("out/frames/frame_000781.png");
  EXPECT_NE(a, b);
  std::string final_name;
  ASSERT_TRUE(isUniqueTempPath(a, final_name)) << a;
  EXPECT_EQ(final_name, "out/frames/frame_000781.png");
  EXPECT_NE(a.find("-" + std::to_string(::getpid()) + "-"), std::string::npos) << a;
  EXPECT_FALSE(isUniqueTempPath("out/frames/frame_000781.png.part", final_name));
  EXPECT_FALSE(isUniqueTempPath("out/notes.part-1-2-3", final_name));
  EXPECT_FALSE(isUniqueTempPath("out/.part-1-2-0123456789abcdef", final_name));
}

TEST_F(SafeWrite, ThreadsAndProcessesWritingOnePathNeverCollide) {
  const fs::path p = dir_ / "out" / "frame_000781.png";
  const std::string body(64 * 1024, 'x');
  // A second process (its counter starts where ours does) and eight threads, at once.
  const pid_t child = ::fork();
  if (child == 0) {
    std::string why;
    int bad = 0;
    for (int n = 0; n < 200; ++n) bad += !writeFileAtomically(p.string(), body, why);
    ::_exit(bad ? 1 : 0);
  }
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int k = 0; k < 8; ++k)
    threads.emplace_back([&] {
      std::string why;
      for (int n = 0; n < 50; ++n)
        if (!writeFileAtomically(p.string(), body, why)) ++failures;
    });
  for (std::thread& t : threads) t.join();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(slurp(p), body);
  EXPECT_EQ(others(dir_ / "out", {"frame_000781.png"}), std::vector<std::string>{});
}

}  // namespace
}  // namespace tourgen

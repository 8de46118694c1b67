// OutputFolder removes only what tourgen wrote (issue 30, item 8): a file added to the
// previous result after the last check survives the swap, kept aside with a warning; stale
// staging folders of dead runs are removed by what they are, never a foreign file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_paths.h"
#include "tourgen/base/output_folder.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::slurp;

std::string allWarnings(const Diagnostics& diag) {
  std::string s;
  for (const Diagnostic& d : diag.warnings()) s += formatDiagnostic(d) + "\n";
  return s;
}

/// A process id that is certainly not running: a child's, after it exited and was reaped.
long deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

class OutputFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_output_folder_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    target_ = (dir_ / "out").string();
  }
  void TearDown() override {
    setBeforeSwapHookForTests(nullptr);
    fs::remove_all(dir_);
  }
  /// One finished output in target_: `csv` in guide.csv, a frame and a part.
  void writeOutput(const std::string& csv) {
    OutputFolder f;
    Diagnostics diag;
    ASSERT_TRUE(f.begin(target_, {}, diag)) << allWarnings(diag);
    std::ofstream(f.file("guide.csv")) << csv;
    fs::create_directories(f.file("frames"));
    std::ofstream(f.file("frames/frame_000000.png")) << "png";
    Diagnostics commit_diag;
    ASSERT_TRUE(f.commit(commit_diag));
    EXPECT_EQ(commit_diag.warnings().size(), 0u) << allWarnings(commit_diag);
  }
  /// Names beside the target (the output, kept folders, staging folders).
  std::vector<std::string> besideTarget() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
  std::string target_;
};

/// Plays the user who saves a file into the old output right before tourgen swaps.
void addUsersFiles(const std::string& target) {
  std::ofstream(target + "/thesis.txt") << "four years of work\n";
  std::ofstream(target + "/frames/notes.md") << "# notes\n";
}

TEST_F(OutputFolderTest, AFileAddedToTheOldOutputBeforeTheSwapIsKeptAndNamed) {
  writeOutput("old\n");
  OutputFolder f;
  Diagnostics diag;
  ASSERT_TRUE(f.begin(target_, {}, diag));
  std::ofstream(f.file("guide.csv")) << "new\n";
  setBeforeSwapHookForTests(addUsersFiles);
  ASSERT_TRUE(f.commit(diag));
  EXPECT_EQ(slurp(dir_ / "out" / "guide.csv"), "new\n");
  const std::string kept = "out.kept-" + std::to_string(::getpid());
  EXPECT_EQ(besideTarget(), (std::vector<std::string>{"out", kept}));
  // The user's files, where they were in the old tree; none of tourgen's old files.
  EXPECT_EQ(slurp(dir_ / kept / "thesis.txt"), "four years of work\n");
  EXPECT_EQ(slurp(dir_ / kept / "frames" / "notes.md"), "# notes\n");
  EXPECT_FALSE(fs::exists(dir_ / kept / "guide.csv"));
  EXPECT_FALSE(fs::exists(dir_ / kept / "frames" / "frame_000000.png"));
  EXPECT_FALSE(fs::exists(dir_ / kept / kMarkerName));
  const std::string w = allWarnings(diag);
  EXPECT_NE(w.find(kept), std::string::npos) << w;
  EXPECT_NE(w.find("thesis.txt"), std::string::npos) << w;
  EXPECT_NE(w.find("frames/notes.md"), std::string::npos) << w;
}

TEST_F(OutputFolderTest, WithoutForeignFilesTheOldOutputIsGoneWholeAndNothingIsKept) {
  writeOutput("old\n");
  writeOutput("new\n");
  EXPECT_EQ(slurp(dir_ / "out" / "guide.csv"), "new\n");
  EXPECT_EQ(besideTarget(), std::vector<std::string>{"out"});
}

TEST_F(OutputFolderTest, AKilledRunsPrivateStagingFolderIsRemovedByTheNextRun) {
  writeOutput("old\n");
  const pid_t child = ::fork();
  if (child == 0) {  // begins, writes, and dies without cleaning up
    OutputFolder f;
    Diagnostics diag;
    if (!f.begin(target_, {}, diag)) ::_exit(1);
    fs::create_directories(f.file("frames"));
    std::ofstream(f.file("frames/frame_000000.png")) << "half";
    std::ofstream(f.file("camera.csv")) << "half";
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string stale = ".out.partial-" + std::to_string(child);
  ASSERT_TRUE(fs::is_directory(dir_ / stale));
  EXPECT_EQ(fs::status(dir_ / stale).permissions() & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
  writeOutput("new\n");
  EXPECT_EQ(besideTarget(), std::vector<std::string>{"out"});
}

TEST_F(OutputFolderTest, ADeadRunsSwappedOutResultLosesOnlyWhatTourgenListed) {
  // A run that swapped and died before removing the previous result leaves it at its
  // staging name, public and listed; a user may have added a file to it.
  writeOutput("old\n");
  const std::string stale = ".out.partial-" + std::to_string(deadPid());
  fs::rename(dir_ / "out", dir_ / stale);
  std::ofstream(dir_ / stale / "thesis.txt") << "four years of work\n";
  std::ofstream(dir_ / stale / "frames" / "frame_000001.png.part-1-2-0123456789abcdef") << "a killed render's";
  OutputFolder f;
  Diagnostics diag;
  ASSERT_TRUE(f.begin(target_, {}, diag));
  const std::string kept = "out.kept-" + std::to_string(::getpid());
  EXPECT_EQ(slurp(dir_ / kept / "thesis.txt"), "four years of work\n");
  EXPECT_FALSE(fs::exists(dir_ / kept / "guide.csv"));
  EXPECT_FALSE(fs::exists(dir_ / kept / "frames"));
  EXPECT_FALSE(fs::exists(dir_ / stale));
  const std::string w = allWarnings(diag);
  EXPECT_NE(w.find("thesis.txt"), std::string::npos) << w;
  EXPECT_NE(w.find(kept), std::string::npos) << w;
}

TEST_F(OutputFolderTest, AStagingFolderSomeoneOpenedIsNotRemovedWhole) {
  // Not private (someone else could write in it): only the files of its manifest go.
  const pid_t child = ::fork();
  if (child == 0) {
    OutputFolder f;
    Diagnostics diag;
    if (!f.begin(target_, {}, diag)) ::_exit(1);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const fs::path left = dir_ / (".out.partial-" + std::to_string(child));
  ASSERT_TRUE(fs::is_directory(left));
  fs::permissions(left, fs::perms::group_all | fs::perms::others_all, fs::perm_options::add);
  std::ofstream(left / "someone-elses.txt") << "theirs\n";
  OutputFolder f;
  Diagnostics diag;
  ASSERT_TRUE(f.begin(target_, {}, diag));
  EXPECT_EQ(slurp(dir_ / ("out.kept-" + std::to_string(::getpid())) / "someone-elses.txt"), "theirs\n");
}

}  // namespace
}  // namespace tourgen

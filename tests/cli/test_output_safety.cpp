// Output folders never swallow a user's files: every command that writes a folder
// refuses one tourgen did not write, a file, ".", "..", "/", a folder holding its inputs
// or the current folder; tour names are plain file names; tourgen's own folders are
// replaced atomically, and a run killed half-way leaves the previous result whole.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::shellQuote;
using test::slurp;

/// Every file under `dir` (relative path -> bytes), folders as "<rel>/".
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = e.path().lexically_relative(dir).generic_string();
    files[e.is_directory() ? rel + "/" : rel] = e.is_directory() ? "" : slurp(e.path());
  }
  return files;
}

class OutputSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tourgen_safety_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A short tour of two_rooms.wrl with small frames; `extra` adds top-level keys.
  std::string tour(const std::string& extra = "", const std::string& model = "") {
    const std::string p = (dir_ / ("tour" + std::to_string(n_++) + ".yaml")).string();
    std::ofstream(p) << extra << "model: " << (model.empty() ? test::sourcePath("tests/data/good/two_rooms.wrl") : model)
                     << "\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                     << "render: {size: [64, 48], fps: 10, samples: 1}\n";
    return p;
  }
  /// A folder of the user's: a thesis and a sub-folder with notes.
  fs::path precious(const std::string& name = "precious") {
    const fs::path p = dir_ / name;
    fs::create_directories(p / "notes");
    std::ofstream(p / "thesis.txt") << "four years of work\n";
    std::ofstream(p / "notes" / "ideas.md") << "# ideas\n";
    return p;
  }
  /// In `cwd` (the shell's current folder for the run).
  static std::string in(const fs::path& cwd) { return "cd " + shellQuote(cwd.string()) + " && "; }
  fs::path dir_;
  int n_ = 0;
};

TEST_F(OutputSafety, AUsersFolderSurvivesEveryCommandThatTakesOut) {
  const fs::path p = precious();
  const auto before = snapshot(p);
  const std::string t = tour(), model = test::sourcePath("tests/data/good/two_rooms.wrl");
  const std::vector<std::vector<std::string>> commands = {
      {"slice", model, "--out", p.string()},
      {"plan", t, "--out", p.string()},
      {"render", t, "--out", p.string(), "--quiet"},
      {"run", t, "--out", p.string(), "--quiet"},
      {"encode", p.string(), "--quiet"},
      {"bench", "paper", "--tour", test::sourcePath("tours/paper-scenario.yaml"), "--runs", "1", "--maps", p.string()},
      {"bench", "online", "--tour", test::sourcePath("tours/paper-scenario.yaml"), "--runs", "1", "--maps", p.string()},
      {"plan", t, "--out", p.string(), "--commands", test::sourcePath("tours/factory-demo-drag.csv")},
  };
  for (const auto& args : commands) {
    const auto r = runTourgen(args);
    EXPECT_EQ(r.status, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(p.string()), std::string::npos) << args[0] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args[0] << ": " << r.err;
    EXPECT_EQ(snapshot(p), before) << args[0] << " changed the user's folder";
  }
  // Nothing beside it either (no staging folder left behind).
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) entries += e.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0u);
}

TEST_F(OutputSafety, AFileAFolderHoldingTheInputsAndDotDotDotSlashAreRefused) {
  // A file named as the output.
  const fs::path file = dir_ / "results";
  std::ofstream(file) << "not a folder\n";
  const std::string t = tour();
  auto r = runTourgen({"plan", t, "--out", file.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a file"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file), "not a folder\n");

  // The folder holding the tour and its model, and its parent.
  const fs::path project = dir_ / "project" / "tours";
  fs::create_directories(project);
  fs::copy_file(test::sourcePath("tests/data/good/two_rooms.wrl"), project / "hall.wrl");
  std::ofstream(project / "hall.yaml") << "model: hall.wrl\nguide:\n  start: {position: [2, 2], heading: 0}\n"
                                       << "  stops:\n    - {position: [3, 5], dwell: 0.5}\n";
  const auto before = snapshot(dir_ / "project");
  for (const fs::path& out : {project, project.parent_path()}) {
    r = runTourgen({"plan", (project / "hall.yaml").string(), "--out", out.string()});
    EXPECT_EQ(r.status, 2) << out;
    EXPECT_NE(r.err.find("an input of this run"), std::string::npos) << r.err;
  }
  // The model's folder, through slice.
  r = runTourgen({"slice", (project / "hall.wrl").string(), "--out", project.string()});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(snapshot(dir_ / "project"), before);

  // ".", "..", "/" and a folder holding the current one, from inside the project.
  const auto project_before = snapshot(dir_);
  for (const std::string& out : std::vector<std::string>{".", "./", "..", "/", "tours/..", dir_.string()}) {
    r = runTourgen({"plan", t, "--out", out}, in(project));
    EXPECT_EQ(r.status, 2) << out << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_EQ(snapshot(dir_), project_before);
}

TEST_F(OutputSafety, ATourNameIsAPlainFileNameOrATourErrorAtItsLine) {
  // Another tour's results, and a folder beside output/ that a bad name would replace.
  const fs::path work = dir_ / "work";
  fs::create_directories(work / "output" / "other-tour");
  std::ofstream(work / "output" / "other-tour" / "guide.csv") << "t,x,y,z,heading\n";
  const fs::path victim = precious("work/victim");
  const auto before = snapshot(work);
  for (const std::string& name : std::vector<std::string>{"\"../victim\"", "\"\"", "\".\"", "\"..\"", "\".hidden\"", "\"a/b\"", "\"x y\""}) {
    const std::string t = tour("name: " + name + "\n");
    const auto r = runTourgen({"plan", t}, in(work));
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(t + ":1: error: name"), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(snapshot(work), before) << name;
  }
  // A plain one is used as the folder's name.
  const auto r = runTourgen({"plan", tour("name: hall-tour_2.v1\n")}, in(work));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(work / "output" / "hall-tour_2.v1" / "guide.csv"));
  EXPECT_EQ(slurp(victim / "thesis.txt"), "four years of work\n");
}

TEST_F(OutputSafety, TourgensOwnFolderIsReplacedWholeAndOnlyWhileItHoldsOnlyItsFiles) {
  const fs::path out = dir_ / "out";
  const std::string t = tour();
  auto r = runTourgen({"plan", t, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string marker = slurp(out / ".tourgen-output");
  EXPECT_NE(marker.find("version: "), std::string::npos) << marker;
  EXPECT_NE(marker.find("command: "), std::string::npos) << marker;
  EXPECT_NE(marker.find(" plan "), std::string::npos) << marker;
  EXPECT_NE(marker.find("file: guide.csv\n"), std::string::npos) << marker;
  // Replaced by the next plan (a stale file of ours is gone), then by render's frames.
  std::ofstream(out / "frames.csv") << "stale\n";  // a name render writes: tourgen's
  r = runTourgen({"plan", t, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "frames.csv"));
  r = runTourgen({"render", t, "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  r = runTourgen({"run", t, "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(out / "tour.mp4"));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_NE(e.path().filename().string().rfind(".out.", 0), 0u) << "left behind: " << e.path();
  // A file of the user's put into it: the folder is not replaced any more.
  std::ofstream(out / "my-notes.txt") << "mine\n";
  const auto before = snapshot(out);
  r = runTourgen({"plan", t, "--out", out.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("my-notes.txt"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(out), before);
  // An empty folder is fine to use.
  fs::create_directories(dir_ / "empty");
  r = runTourgen({"plan", t, "--out", (dir_ / "empty").string()});
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(OutputSafety, SigkillDuringARunLeavesThePreviousResultWholeAndTheNextRunCleansUp) {
  const fs::path out = dir_ / "out";
  // A longer walk, so the run is still rendering when it is killed.
  const std::string p = (dir_ / "long.yaml").string();
  std::ofstream(p) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                   << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: 1}\n"
                   << "    - {position: [2, 8], dwell: 1}\n    - {position: [2, 2], dwell: 1}\n"
                   << "render: {size: [320, 240], fps: 30, samples: 4}\n";
  auto r = runTourgen({"plan", p, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto before = snapshot(out);
  // Start a run in the background; once its staging folder exists, SIGKILL it.
  const std::string script = shellQuote(TOURGEN_EXE) + " run " + shellQuote(p) + " --out " + shellQuote(out.string()) +
                             " --quiet >/dev/null 2>&1 & pid=$!; i=0; while [ ! -d " + shellQuote((dir_ / ".out.partial-").string()) +
                             "$pid ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done; sleep 0.3; kill -9 $pid; wait $pid; "
                             "echo $? > " + shellQuote((dir_ / "status").string());
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(slurp(dir_ / "status"), "137\n") << "the run ended before it was killed; the test did not test";
  EXPECT_EQ(snapshot(out), before);
  std::size_t stale = 0;
  for (const auto& e : fs::directory_iterator(dir_)) stale += e.path().filename().string().rfind(".out.partial-", 0) == 0;
  EXPECT_EQ(stale, 1u);
  // The next run into the same target removes the dead run's staging folder.
  r = runTourgen({"plan", p, "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_NE(e.path().filename().string().rfind(".out.partial-", 0), 0u) << "left behind: " << e.path();
}

/// A walk long enough (about 25 s at 30 fps) that a render or an encode is still running
/// while the test plants links into its folder.
std::string longTour(const fs::path& dir) {
  const std::string p = (dir / "long.yaml").string();
  std::ofstream(p) << "model: " << test::sourcePath("tests/data/good/two_rooms.wrl") << "\n"
                   << "guide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n    - {position: [8, 8], dwell: 1}\n"
                   << "    - {position: [2, 8], dwell: 1}\n    - {position: [2, 2], dwell: 1}\n"
                   << "render: {size: [64, 48], fps: 30, samples: 1}\n";
  return p;
}

/// The part files of a whole render in `frames` ("part_000000_000NNN"), by its .done.
std::string wholePart(const fs::path& frames) {
  for (const auto& e : fs::directory_iterator(frames)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("part_000000_", 0) == 0 && n.size() > 5 && n.substr(n.size() - 5) == ".done") return n.substr(0, n.size() - 5);
  }
  return "";
}

/// A shell line that waits (up to 30 s) until `test` holds, then replaces each of `names`
/// (under `dir`) with a link to `victim`, and records "planted" in `status` if the command
/// `$pid` was still running by then, and then its exit status.
std::string plantLinksWhen(const std::string& test, const fs::path& dir, const std::vector<std::string>& names,
                           const fs::path& victim, const fs::path& status) {
  std::string s = "i=0; while ! " + test + " && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done; ";
  for (const std::string& n : names)
    s += "rm -f " + shellQuote((dir / n).string()) + "; ln -s " + shellQuote(victim.string()) + " " + shellQuote((dir / n).string()) + "; ";
  return s + "kill -0 $pid 2>/dev/null && echo planted > " + shellQuote(status.string()) + "; wait $pid; echo $? >> " +
         shellQuote(status.string());
}

TEST_F(OutputSafety, LinksPlantedIntoARenderFolderWhileRenderAndEncodeRunAreReplacedNotFollowed) {
  const fs::path victim = precious("victim"), out = dir_ / "out", status = dir_ / "status";
  const std::string p = longTour(dir_);
  auto r = runTourgen({"render", p, "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string part = wholePart(out / "frames");
  ASSERT_FALSE(part.empty());
  const int frames = std::stoi(part.substr(12));
  char last_frame[64];
  std::snprintf(last_frame, sizeof last_frame, "frames/frame_%06d.png.part", frames - 1);
  // Render again; once its first frame is there, someone who can write into the folder
  // replaces frames.csv, the part's files and the last frame's old temporary name with links
  // to the user's thesis.
  std::string script = shellQuote(TOURGEN_EXE) + " render " + shellQuote(p) + " --out " + shellQuote(out.string()) +
                       " --quiet >/dev/null 2>&1 & pid=$!; " +
                       plantLinksWhen("[ -e " + shellQuote((out / "frames" / "frame_000001.png").string()) + " ]", out,
                                      {"frames.csv", "frames/" + part + ".csv", "frames/" + part + ".json",
                                       "frames/" + part + ".done", last_frame},
                                      victim / "thesis.txt", status);
  fs::remove(out / "frames" / "frame_000001.png");
  ASSERT_EQ(std::system(script.c_str()), 0);
  ASSERT_EQ(slurp(status), "planted\n0\n") << "the render ended before the links were planted; the test did not test";
  EXPECT_EQ(slurp(victim / "thesis.txt"), "four years of work\n");
  for (const std::string& n : {std::string("frames.csv"), "frames/" + part + ".csv", "frames/" + part + ".json", "frames/" + part + ".done"})
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out / n))) << n << " is not a file tourgen wrote";
  EXPECT_EQ(slurp(out / "frames.csv").rfind("frame,t,visible_fraction,camera_h,sight_exact\n", 0), 0u);
  // The planted link at the old temporary name is not tourgen's: the folder is refused until
  // it goes.
  fs::remove(out / last_frame);

  // Encode; once its video's temporary is there, frames.csv is replaced with a link.
  fs::remove(status);
  script = shellQuote(TOURGEN_EXE) + " encode " + shellQuote(out.string()) + " --quiet >/dev/null 2>&1 & pid=$!; " +
           plantLinksWhen("ls " + shellQuote(out.string()) + " | grep -q '^tour\\.mp4\\.part'", out, {"frames.csv"},
                          victim / "thesis.txt", status);
  ASSERT_EQ(std::system(script.c_str()), 0);
  ASSERT_EQ(slurp(status), "planted\n0\n") << "the encode ended before the link was planted; the test did not test";
  EXPECT_EQ(slurp(victim / "thesis.txt"), "four years of work\n");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out / "frames.csv")));
  EXPECT_EQ(slurp(out / "frames.csv").rfind("frame,t,visible_fraction,camera_h,sight_exact\n", 0), 0u);
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out / "tour.mp4")));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".part"), std::string::npos) << "left behind: " << e.path();
}

TEST_F(OutputSafety, TwoRendersOfTheSameFramesIntoOneFolderNeverShareATemporary) {
  const fs::path out = dir_ / "out";
  const std::string p = longTour(dir_);
  auto r = runTourgen({"render", p, "--out", out.string(), "--frames", "0:20", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  // Another render of the same range is half-way through frame 5 (the temporary name
  // tourgen used for every process): this render must not take its file.
  const fs::path theirs = out / "frames" / "frame_000005.png.part";
  std::ofstream(theirs) << "another render's frame, half written";
  r = runTourgen({"render", p, "--out", out.string(), "--frames", "0:20", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(theirs), "another render's frame, half written");
  fs::remove(theirs);
  // And two render-farm jobs given the same range at once (a retried shard) both succeed.
  const std::string one = shellQuote(TOURGEN_EXE) + " render " + shellQuote(p) + " --out " + shellQuote(out.string()) +
                          " --frames 0:200 --quiet";
  const std::string script = one + " 2>" + shellQuote((dir_ / "a.err").string()) + " & a=$!; " + one + " 2>" +
                             shellQuote((dir_ / "b.err").string()) + " & b=$!; wait $a; echo $? > " +
                             shellQuote((dir_ / "status").string()) + "; wait $b; echo $? >> " +
                             shellQuote((dir_ / "status").string());
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(slurp(dir_ / "status"), "0\n0\n") << slurp(dir_ / "a.err") << slurp(dir_ / "b.err");
  for (const auto& e : fs::directory_iterator(out / "frames"))
    EXPECT_EQ(e.path().filename().string().find(".part"), std::string::npos) << "left behind: " << e.path();
  EXPECT_TRUE(fs::is_regular_file(out / "frames" / "frame_000199.png"));
}

TEST_F(OutputSafety, AnEmptyOutIsRefusedByEveryCommandThatTakesIt) {
  const fs::path work = dir_ / "work";
  fs::create_directories(work);
  const std::string t = tour(), model = test::sourcePath("tests/data/good/two_rooms.wrl"),
                    png = test::sourcePath("tests/data/good/checker.png");
  const std::vector<std::vector<std::string>> commands = {
      {"slice", model}, {"plan", t}, {"render", t, "--quiet"}, {"run", t, "--quiet"}, {"diff", png, png}, {"serve", t, "--port", "0"},
  };
  for (const std::vector<std::string>& args : commands) {
    for (const std::string form : {"--out", "--out="}) {
      std::vector<std::string> a = args;
      if (form == "--out") a.insert(a.end(), {"--out", ""});
      else a.push_back("--out=");
      const auto r = runTourgen(a, in(work) + "timeout 30 ");
      EXPECT_EQ(r.status, 2) << args[0] << " " << form << ": " << r.err;
      EXPECT_NE(r.err.find("--out"), std::string::npos) << args[0] << ": " << r.err;
      // (CLI11 itself refuses "--out=" with a hint on a second line.)
      if (form == "--out") {
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args[0] << ": " << r.err;
      }
    }
  }
  EXPECT_TRUE(fs::is_empty(work)) << "a command wrote into the default folder";
}

}  // namespace
}  // namespace tourgen

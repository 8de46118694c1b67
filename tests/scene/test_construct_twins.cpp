// Twins of the construct files (tests/data/constructs): Castle's tovrmlx3d, an independent
// reader, rewrites every .x3d in the classic encoding, every .x3dv in XML and every .wrl as
// X3D XML; the original and its twin must give loadScene the same triangles and bounds (for
// a .wrl: the VRML97 path against the X3D one). Works on whatever files the folder holds;
// a pair may differ only when it is listed below with what the converter writes otherwise.
// Skips when tovrmlx3d is not installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "test_paths.h"
#include "twins.h"
#include "tourgen/scene/load.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// A construct file whose twin is another scene because of what Castle's converter does.
struct ConverterDiffers {
  const char* file;      ///< its name in tests/data/constructs
  const char* behaviour; ///< what tovrmlx3d writes instead, seen in its output
  const char* evidence;  ///< a regular expression its stderr (or the twin) matches when it does so
};

// Each entry was checked by reading the twin tovrmlx3d 4.2.0 (Castle 7.0-alpha.2) writes.
// An entry may name a file that is not in the folder yet (the construct files come from
// several branches): it is named in the output and otherwise ignored.
const ConverterDiffers kConverterDiffers[] = {
    {"use-of-def-in-skipped.x3dv",
     "Castle's classic reader stops at a USE whose DEF lay inside an unknown node (BrepShape) and writes "
     "nothing after it: the twin holds only the empty BrepShape (tourgen skips the USE and reads the rest)",
     "will skip the rest of X3D file: .*Incorrect USE clause"},
    {"use-of-def-in-skipped.wrl",
     "as for the .x3dv: Castle's classic reader stops at the USE of a DEF inside the unknown BrepShape, so the "
     "XML twin holds only the empty BrepShape",
     "will skip the rest of X3D file: .*Incorrect USE clause"},
    {"proto-fieldvalue-undeclared.x3dv",
     "Castle's classic reader stops at the instance's value of a field its prototype does not declare "
     "(Press { size ... }): the twin holds the PROTO and no instance, so no triangles",
     "will skip the rest of X3D file: .*inside \"Press\": got \"size\""},
    {"proto-is-field-node-lacks.x3dv",
     "Castle's classic reader stops at the IS of a field the node lacks (DirectionalLight { range IS reach }) "
     "inside the PROTO: the twin's scene is empty",
     "will skip the rest of X3D file: .*inside \"DirectionalLight\": got \"range"},
    {"proto-in-children-list.x3dv",
     "Castle's classic reader does not take a PROTO in a node's list of children and stops there: the twin holds "
     "the top-level PROTO Crate and the one instance before the Collision",
     "will skip the rest of X3D file: .*got keyword \"PROTO\""},
    {"shape-visible-false.x3dv",
     "Castle's classic reader does not know X3D 4's Shape.visible and stops at the first one: the twin's scene is "
     "empty",
     "will skip the rest of X3D file: .*inside \"Shape\": got \"visible\""},
    {"shape-visible-false.x3d",
     "Castle's XML reader does not know X3D 4's Shape.visible and drops the attribute: the classic twin draws the "
     "hidden shapes",
     "unhandled X3D XML attribute\\) \"visible\" in node \"Shape\""},
};

const ConverterDiffers* converterDiffers(const std::string& name) {
  for (const ConverterDiffers& c : kConverterDiffers)
    if (name == c.file) return &c;
  return nullptr;
}

using test::readTwinSide;
using test::sameGeometry;
using test::TwinSide;

std::string describe(const TwinSide& t) {
  if (!t.loaded) return "refused: " + t.error;
  if (t.triangles == 0) return "no triangles";
  char buf[256];
  std::snprintf(buf, sizeof buf, "%zu triangles, bounds (%g, %g, %g) .. (%g, %g, %g)", t.triangles, t.bounds.min.x,
                t.bounds.min.y, t.bounds.min.z, t.bounds.max.x, t.bounds.max.y, t.bounds.max.z);
  return buf;
}

/// The deepest folder that holds both `a` and `b` (absolute paths).
fs::path commonFolder(const fs::path& a, const fs::path& b) {
  const fs::path ca = fs::weakly_canonical(a), cb = fs::weakly_canonical(b);
  fs::path out;
  for (auto i = ca.begin(), k = cb.begin(); i != ca.end() && k != cb.end() && *i == *k; ++i, ++k) out /= *i;
  return out;
}

/// A construct file and the twin tovrmlx3d writes of it.
struct Job {
  fs::path original, twin;
  std::string options;  ///< tovrmlx3d's
  int status = -1;      ///< of the conversion (std::system's)
};

/// Runs tovrmlx3d for every job, one at a time (test::writeTwin), each within 60 s.
void convertAll(std::vector<Job>& jobs) {
  for (Job& j : jobs) j.status = test::writeTwin(j.original, j.options, j.twin, 60);
}

/// The construct files with their twins' names in `scratch`, where every file of the
/// construct folder is linked too (an Inline or EXTERNPROTO of a twin finds its file).
std::vector<Job> twinJobs(const fs::path& constructs, const fs::path& scratch) {
  std::vector<Job> jobs;
  for (const auto& entry : fs::directory_iterator(constructs)) {
    fs::create_symlink(entry.path(), scratch / entry.path().filename());
    const std::string e = entry.path().extension().string();
    if (!entry.is_regular_file() || (e != ".x3d" && e != ".x3dv" && e != ".wrl")) continue;
    Job j;
    j.original = entry.path();
    const std::string name = entry.path().filename().string();
    if (e == ".x3d") {
      j.options = "--encoding classic --no-x3d-extensions";
      j.twin = scratch / (name + ".twin.x3dv");
    } else {
      j.options = std::string(e == ".wrl" ? "--force-x3d " : "") + "--encoding xml --no-x3d-extensions";
      j.twin = scratch / (name + ".twin.x3d");
    }
    jobs.push_back(j);
  }
  std::sort(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) { return a.original < b.original; });
  return jobs;
}

TEST(ConstructTwins, EveryConstructFileAndItsTwinInTheOtherEncodingGiveTheSameTriangles) {
  if (std::system("command -v tovrmlx3d >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "tovrmlx3d is not installed (Debian package view3dscene; make deps installs it)";
  const fs::path constructs = test::sourcePath("tests/data/constructs");
  const test::ScratchDir scratch("construct_twins");
  std::vector<Job> jobs = twinJobs(constructs, scratch.dir);
  for (const Job& j : jobs) ASSERT_EQ(j.original.string().find('\''), std::string::npos) << j.original;
  ASSERT_GE(jobs.size(), 3u) << "the folder holds at least use-of-def-in-skipped.{x3d,x3dv,wrl}";
  convertAll(jobs);

  std::size_t equal = 0, listed = 0;
  for (const Job& j : jobs) {
    const std::string name = j.original.filename().string();
    SCOPED_TRACE(name + " and its twin " + j.twin.filename().string());
    const ConverterDiffers* known = converterDiffers(name);
    const std::string err = test::slurp(j.twin.string() + ".err");
    if (j.status != 0) {
      ADD_FAILURE() << "tovrmlx3d " << j.options << " failed (status " << j.status << "): " << err;
      continue;
    }
    // The twin's asset root holds both folders: its links resolve into the construct folder, and
    // a file it names that exists nowhere is as missing for it as for the original.
    const fs::path both = commonFolder(constructs, scratch.dir);
    const TwinSide a = readTwinSide(j.original, constructs), b = readTwinSide(j.twin, both);
    EXPECT_TRUE(a.loaded) << "a construct file loads: " << a.error;
    if (known) {
      ++listed;
      EXPECT_FALSE(sameGeometry(a, b)) << "listed as a converter difference but now equal: take it off the list";
      const std::regex evidence(known->evidence);
      EXPECT_TRUE(std::regex_search(err, evidence) || std::regex_search(test::slurp(j.twin), evidence))
          << "listed because " << known->behaviour << ", but tovrmlx3d no longer says so; it said: " << err;
      continue;
    }
    if (sameGeometry(a, b)) {
      ++equal;
      continue;
    }
    ADD_FAILURE() << "original: " << describe(a) << "\n   twin: " << describe(b) << "\n tovrmlx3d said: " << err;
  }
  for (const ConverterDiffers& c : kConverterDiffers)
    if (!fs::is_regular_file(constructs / c.file)) std::printf("  listed, not in the folder: %s\n", c.file);
  std::printf("  %zu construct files, %zu twins equal, %zu listed as converter differences\n", jobs.size(), equal,
              listed);
}

}  // namespace
}  // namespace tourgen

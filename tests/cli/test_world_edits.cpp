// Obstacles that appear during the tour (online.edits, issue 19), through the command line:
// a box across the guide's way — the new walk keeps clear of it (exact segment-to-box
// distances, computed here), the camera keeps the guide in view from then on (lines of sight
// checked against the box here, and audited by tourgen against the layout in force), the
// frames show it from then on (its value in the ID pass) and not before, the map draws it;
// bad edits are named at their line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/run_tourgen.h"
#include "test_paths.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

struct Box {
  double x0, z0, x1, z1;
};
const Box kForklift{4.6, 6.1, 5.6, 7.3};

double cross(double ax, double az, double bx, double bz) { return ax * bz - az * bx; }

/// Exact distance between segments p0p1 and q0q1 (0 when they cross).
double segmentDistance(double p0x, double p0z, double p1x, double p1z, double q0x, double q0z, double q1x, double q1z) {
  const double d1 = cross(q1x - q0x, q1z - q0z, p0x - q0x, p0z - q0z), d2 = cross(q1x - q0x, q1z - q0z, p1x - q0x, p1z - q0z);
  const double d3 = cross(p1x - p0x, p1z - p0z, q0x - p0x, q0z - p0z), d4 = cross(p1x - p0x, p1z - p0z, q1x - p0x, q1z - p0z);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0;
  auto pointSeg = [](double px, double pz, double ax, double az, double bx, double bz) {
    const double ex = bx - ax, ez = bz - az, len2 = ex * ex + ez * ez;
    const double t = len2 > 0 ? std::clamp(((px - ax) * ex + (pz - az) * ez) / len2, 0.0, 1.0) : 0.0;
    return std::hypot(px - ax - t * ex, pz - az - t * ez);
  };
  return std::min({pointSeg(p0x, p0z, q0x, q0z, q1x, q1z), pointSeg(p1x, p1z, q0x, q0z, q1x, q1z),
                   pointSeg(q0x, q0z, p0x, p0z, p1x, p1z), pointSeg(q1x, q1z, p0x, p0z, p1x, p1z)});
}

/// Exact distance from segment ab to the box (0 when it touches or is inside it).
double segmentToBox(double ax, double az, double bx, double bz, const Box& b) {
  auto inside = [&](double x, double z) { return x >= b.x0 && x <= b.x1 && z >= b.z0 && z <= b.z1; };
  if (inside(ax, az) || inside(bx, bz)) return 0;
  const double c[4][2] = {{b.x0, b.z0}, {b.x1, b.z0}, {b.x1, b.z1}, {b.x0, b.z1}};
  double d = 1e300;
  for (int e = 0; e < 4; ++e)
    d = std::min(d, segmentDistance(ax, az, bx, bz, c[e][0], c[e][1], c[(e + 1) % 4][0], c[(e + 1) % 4][1]));
  return d;
}

struct Row {
  double t, x, z;
};
std::vector<Row> rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<Row> out;
  while (std::getline(in, line)) {
    double t, x, y, z;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &y, &z) == 4) out.push_back({t, x, z});
  }
  return out;
}

std::string tour(const test::ScratchDir& dir, const std::string& name, const std::string& edits, const std::string& extra = "") {
  dir.write("rooms.wrl", slurp(test::sourcePath("tests/data/good/two_rooms.wrl")));
  return dir.write(name, "model: rooms.wrl\ntime_step: 0.1\nguide:\n  start: {position: [2, 2], heading: 0}\n  stops:\n"
                         "    - {position: [3, 5], dwell: 0.5}\n    - {position: [7, 8], dwell: 0.5}\n"
                         "render: {size: [96, 64], fps: 10, samples: 2}\n" + extra + "online:\n  edits:\n" + edits);
}

TEST(CliWorldEdits, ABoxAcrossTheWayIsWalkedRoundSeenRoundAndShownFromItsTimeOn) {
  const test::ScratchDir dir("edits_run");
  const std::string t = tour(dir, "t.yaml", "    - {at: 5, box: [4.6, 6.1, 5.6, 7.3], height: 2, label: forklift}\n");
  // Without the box the walk crosses its place (so the box is really in the way).
  const std::string plain = dir.write("plain.yaml", slurp(t).substr(0, slurp(t).find("online:")));
  ASSERT_EQ(runTourgen({"plan", plain, "--out", (dir.dir / "plain").string()}).status, 0);
  double crossing = 1e300;
  const std::vector<Row> pw = rows(dir.dir / "plain" / "guide.csv");
  for (std::size_t k = 1; k < pw.size(); ++k)
    if (pw[k].t >= 5) crossing = std::min(crossing, segmentToBox(pw[k - 1].x, pw[k - 1].z, pw[k].x, pw[k].z, kForklift));
  ASSERT_LT(crossing, 0.3);
  const fs::path out = dir.dir / "out";
  const auto r = runTourgen({"run", t, "--out", out.string(), "--quiet", "--ids"});
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("box appears  forklift at 5.0 s (step 50), blocking sight"), std::string::npos) << r.out;
  const std::vector<Row> g = rows(out / "guide.csv"), c = rows(out / "camera.csv");
  ASSERT_EQ(g.size(), c.size());
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (g[k].t < 5.0 - 1e-9) {
      EXPECT_NEAR(g[k].x, pw[k].x, 1e-9) << "the walk before the box is the planned one";
      continue;
    }
    if (k > 0) {
      EXPECT_GE(segmentToBox(g[k - 1].x, g[k - 1].z, g[k].x, g[k].z, kForklift), 0.3) << "t = " << g[k].t;
    }
    EXPECT_GT(segmentToBox(c[k].x, c[k].z, c[k].x, c[k].z, kForklift), 0.0) << "camera in the box at t = " << c[k].t;
    EXPECT_GT(segmentToBox(c[k].x, c[k].z, g[k].x, g[k].z, kForklift), 0.0) << "the box hides the guide at t = " << c[k].t;
  }
  const auto j = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(j["camera"]["occluded_steps"], 0);
  EXPECT_EQ(j["camera"]["vmax_violations"], 0);
  EXPECT_EQ(j["online_edits"]["boxes"][0]["step"], 50);
  EXPECT_LT(j["online_edits"]["replan_total_s"].get<double>(), 1.0);
  // The map draws the box (its orange, which no other map element uses).
  EXPECT_NE(slurp(out / "map.svg").find("fill:rgb(95%,55%,10%)"), std::string::npos);
  EXPECT_EQ(slurp(dir.dir / "plain" / "map.svg").find("fill:rgb(95%,55%,10%)"), std::string::npos);
  // The frames: the crate's value in the ID pass from 5 s on (frame 50 at 10 frames/s), never before.
  const auto objects = nlohmann::json::parse(slurp(out / "frames" / "objects.json"));
  int crate = 0;
  for (const auto& o : objects["objects"])
    if (o["name"] == "forklift") crate = o["value"];
  ASSERT_GT(crate, 0) << objects.dump();
  int before = 0, after = 0;
  for (int f = 0;; ++f) {
    char name[40];
    std::snprintf(name, sizeof name, "frame_%06d.ids.png", f);
    if (!fs::exists(out / "frames" / name)) break;
    std::vector<uint16_t> ids;
    int w = 0, h = 0;
    std::string why;
    ASSERT_TRUE(readPngGrey16((out / "frames" / name).string(), ids, w, h, why)) << why;
    const long n = std::count(ids.begin(), ids.end(), static_cast<uint16_t>(crate));
    (f < 50 ? before : after) += n > 0;
  }
  EXPECT_EQ(before, 0);
  EXPECT_GT(after, 10);
  // The receding camera sees the box appear: never in it, never over v_max.
  const auto rec = runTourgen({"plan", t, "--planner", "receding", "--out", (dir.dir / "rec").string()});
  ASSERT_EQ(rec.status, 0) << rec.err;
  const auto rj = nlohmann::json::parse(slurp(dir.dir / "rec" / "report.json"));
  EXPECT_EQ(rj["camera"]["vmax_violations"], 0);
  const std::vector<Row> rc = rows(dir.dir / "rec" / "camera.csv"), rg = rows(dir.dir / "rec" / "guide.csv");
  for (std::size_t k = 0; k < rc.size(); ++k)
    if (rc[k].t >= 5) {
      EXPECT_GT(segmentToBox(rc[k].x, rc[k].z, rc[k].x, rc[k].z, kForklift), 0.0);
    }
}

TEST(CliWorldEdits, ABoxThatAppearsOverTheRecedingCameraIsLeftAtVmaxAndNamedNeverAnInternalError) {
  // Issue 31 item 10: the box appears where the receding camera stands at t = 5 s (learnt from
  // the same tour without it: the camera is the same up to then), centred on it and with a
  // corner exactly at it. The old code left the camera inside ("internal error: the receding
  // camera failed its audit", exit 1); now it leaves at v_max and the plan says so.
  const test::ScratchDir dir("edits_receding");
  const std::string plain = tour(dir, "plain.yaml", "    []\n", "planner: receding\n");
  ASSERT_EQ(runTourgen({"plan", plain, "--out", (dir.dir / "plain").string()}).status, 0);
  const std::vector<Row> pc = rows(dir.dir / "plain" / "camera_raw.csv").empty() ? rows(dir.dir / "plain" / "camera.csv")
                                                                               : rows(dir.dir / "plain" / "camera_raw.csv");
  const auto at = std::find_if(pc.begin(), pc.end(), [](const Row& r) { return std::fabs(r.t - 5.0) < 1e-6; });
  ASSERT_NE(at, pc.end());
  const double x = at->x, z = at->z;
  char centred[160], corner[160];
  std::snprintf(centred, sizeof centred, "    - {at: 5, box: [%.6f, %.6f, %.6f, %.6f], height: 2, label: crate}\n", x - 0.35,
                z - 0.35, x + 0.35, z + 0.35);
  std::snprintf(corner, sizeof corner, "    - {at: 5, box: [%.6f, %.6f, %.6f, %.6f], height: 2, label: crate}\n", x, z, x + 0.7,
                z + 0.7);
  int n = 0;
  for (const char* edit : {centred, corner}) {
    SCOPED_TRACE(edit);
    const std::string t = tour(dir, "t" + std::to_string(n) + ".yaml", edit, "planner: receding\n");
    const fs::path out = dir.dir / ("out" + std::to_string(n++));
    const auto r = runTourgen({"plan", t, "--out", out.string()});
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_NE((r.out + r.err).find("warning: online.edits[0] (\"crate\") appears over the receding camera at t = 5.0 s"),
              std::string::npos)
        << r.out << r.err;
    EXPECT_NE((r.out + r.err).find("it leaves the box at v_max in "), std::string::npos) << r.out << r.err;
    const auto j = nlohmann::json::parse(slurp(out / "report.json"));
    EXPECT_EQ(j["camera"]["vmax_violations"], 0);
    // The raw camera: in the box from 5 s for a few steps only, never after it is out.
    const fs::path raw = fs::exists(out / "camera_raw.csv") ? out / "camera_raw.csv" : out / "camera.csv";
    const std::vector<Row> c = rows(raw);
    ASSERT_FALSE(c.empty());
    const double x0 = centred == edit ? x - 0.35 : x, z0 = centred == edit ? z - 0.35 : z;
    const Box box{x0, z0, x0 + 0.7, z0 + 0.7};
    int inside = 0;
    bool out_of_it = false;
    for (const Row& row : c) {
      if (row.t < 5 - 1e-9) continue;
      const bool in = segmentToBox(row.x, row.z, row.x, row.z, box) < 0.2;  // the camera's radius 0.2 m
      if (!in) out_of_it = true;
      EXPECT_FALSE(in && out_of_it) << "back in the box at t = " << row.t;
      inside += in;
    }
    EXPECT_GE(inside, 1) << "the box was over the camera";
    EXPECT_LE(inside, 4) << "out of a 0.7 m box within 4 steps at v_max";
  }
}

TEST(CliWorldEdits, ABoxThatShutsTheRecedingCameraInIsExitThreeNamingTheBoxAndTheTime) {
  // A west closet joined to the east hall by a slit 0.36 m wide, too narrow for the camera
  // (radius 0.2 m) and the guide, wide enough to see through: the guide starts east of it, the
  // receding camera behind it in the closet; a box fills the closet at 0.3 s. No way out
  // crosses no wall: exit 3 naming the box, the time and where the camera is.
  const test::ScratchDir dir("edits_shut_in");
  dir.write("slit.wrl",
            "#VRML V2.0 utf8\n"
            "Transform { translation 6 -0.05 5 children Shape { geometry Box { size 12 0.1 10 } } }\n"
            "Transform { translation 6 1.5 0.15 children Shape { geometry Box { size 12 3 0.3 } } }\n"
            "Transform { translation 6 1.5 9.85 children Shape { geometry Box { size 12 3 0.3 } } }\n"
            "Transform { translation 0.15 1.5 5 children Shape { geometry Box { size 0.3 3 10 } } }\n"
            "Transform { translation 11.85 1.5 5 children Shape { geometry Box { size 0.3 3 10 } } }\n"
            "Transform { translation 4.15 1.5 2.41 children Shape { geometry Box { size 0.3 3 4.82 } } }\n"
            "Transform { translation 4.15 1.5 7.59 children Shape { geometry Box { size 0.3 3 4.82 } } }\n");
  const std::string t = dir.write(
      "t.yaml",
      "model: slit.wrl\ntime_step: 0.1\nguide:\n  start: {position: [5.5, 5], heading: 0}\n  stops:\n"
      "    - {position: [8, 5], dwell: 1}\ncamera: {radius: 0.2, start: {distance: 3, angle: 0}}\nplanner: receding\n"
      "online:\n  edits:\n    - {at: 0.3, box: [0.3, 0.3, 4.0, 9.7], height: 3, label: flood}\n");
  const auto r = runTourgen({"plan", t, "--out", (dir.dir / "o").string()});
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("t.yaml:11: error: online.edits[0] (\"flood\") appears over the receding camera at t = 0.3 s (the "
                       "camera at ("),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("and shuts it in"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.dir / "o" / "camera.csv"));
}

TEST(CliWorldEdits, BadEditsAreNamedAtTheirLine) {
  const test::ScratchDir dir("edits_bad");
  struct Case {
    std::string edit, says;
    int status;
  } cases[] = {
      {"    - {at: 5, box: [18, 2, 30, 4]}\n", "t.yaml:11: error: online.edits[0].box [18, 2, 30, 4] is not inside the model's map", 2},
      {"    - {at: 500, box: [4, 6, 5, 7]}\n", "t.yaml:11: error: online.edits[0].at 500 s is after the tour's end", 2},
      {"    - {at: -1, box: [4, 6, 5, 7]}\n", "t.yaml:11: error: online.edits[0].at must be >= 0", 2},
      {"    - {at: 1, box: [4, 6, 4, 7]}\n", "online.edits[0].box must be [min_x, min_z, max_x, max_z] with min < max", 2},
      {"    - {box: [4, 6, 5, 7]}\n", "online.edits[0].at is missing", 2},
      {"    - {at: 0, box: [1.5, 1.5, 2.5, 2.5], label: trap}\n", "t.yaml:11: error: online.edits[0] appears on the guide: at t = 0.0 s", 3},
      // Both stops left under boxes: the first is skipped (a warning), then none is left.
      {"    - {at: 1, box: [2.5, 4.5, 3.5, 5.5]}\n    - {at: 1, box: [6.5, 7.5, 7.5, 8.5]}\n",
       "none of the stops left can be reached round the box; the tour ends there", 3},
  };
  int n = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.says);
    const std::string t = tour(dir, "t.yaml", c.edit);
    const auto r = runTourgen({"plan", t, "--out", (dir.dir / ("o" + std::to_string(n++))).string()});
    EXPECT_EQ(r.status, c.status) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
  // A stop under the box is skipped with a warning naming it; the tour goes on.
  const std::string t = tour(dir, "s.yaml", "    - {at: 1, box: [6.5, 7.5, 7.5, 8.5], label: pallet}\n");
  const auto r = runTourgen({"plan", t, "--out", (dir.dir / "skip").string()});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("s.yaml:11: warning: online.edits[0]: stop \"Stop 2\" at (7.00, 8.00) cannot be reached once the box "
                       "is there; the guide skips it"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace tourgen

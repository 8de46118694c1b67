// Writing tour files (tour_write.h): what is written reads back to the same Tour, and a file
// tourgen did not write is never replaced.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "test_paths.h"
#include "tour/tour_compare.h"
#include "tourgen/tour/tour.h"
#include "tourgen/tour/tour_write.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::compareTours;
using test::TourDiff;

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The files in `dir` (names), to see that no ".part" is left.
std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Writes `t` to `path`, reads it back; fails the test when either does not work.
std::optional<Tour> roundTrip(const Tour& t, const fs::path& path) {
  std::string why;
  EXPECT_TRUE(writeTourFile(t, path.string(), why)) << why;
  Diagnostics diag;
  auto back = readTourFile(path.string(), diag);
  EXPECT_TRUE(back) << (diag.firstError() ? formatDiagnostic(*diag.firstError()) : "") << "\n" << readText(path);
  EXPECT_FALSE(fs::exists(fs::symlink_status(path.string() + ".part")));
  return back;
}

/// A folder with a model (models/m.wrl) and an avatar model (avatars/guide.wrl).
struct TourFolder : test::ScratchDir {
  TourFolder() : test::ScratchDir("tour_write") {
    fs::create_directories(dir / "models");
    fs::create_directories(dir / "avatars");
    fs::create_directories(dir / "out");
    fs::create_directories(dir / "src" / "deep");  // where the hand-made tour's file would be
    fs::copy_file(test::sourcePath("tests/data/good/one_box.wrl"), dir / "models" / "m.wrl");
    fs::copy_file(test::sourcePath("tests/data/good/one_box.wrl"), dir / "avatars" / "guide.wrl");
  }
};

/// A Tour with every field away from its default (except camera.smoothing, which is on by
/// default and must be on to keep its limits), valid for readTourFile; numbers chosen to
/// have no short decimal form.
Tour handMade(const TourFolder& f) {
  Tour t;
  t.file = (f.dir / "src" / "deep" / "hand.yaml").string();  // not there: only its folder, the avatar's base
  t.name = "hand_made.tour-1";
  t.model = (f.dir / "models" / "m.wrl").string();
  t.units_m = 1.0 / 3.0;
  t.up = "z";
  t.time_step_s = 0.1 + 0.2;
  t.floor_y_m = -0.25 / 3;
  t.cell_m = 0.7 / 9;
  t.margin_m = 12.000000000000002;
  t.walk_band_m[0] = 0.2 / 3, t.walk_band_m[1] = 2.5;
  t.sight_band_m[0] = 1.1, t.sight_band_m[1] = 1.9000000000000001;
  GuideSpec& g = t.guide;
  g.radius_m = 0.31, g.height_m = 1.8, g.speed_mps = 1.7, g.acceleration_mps2 = 0.85;
  g.turning_radius_m = 0.55, g.turn_rate_degps = 77.7;
  g.start_x_m = -3.14159265358979, g.start_z_m = 1e-300, g.start_heading_deg = -179.99999999999997;
  g.stops.push_back({10.1, -3.3, 12.5, "Entrance", std::make_pair(0.1, -0.2), 0});
  g.stops.push_back({1e300, -2.2250738585072014e-308, 3600, "Press line", std::nullopt, 0});
  g.stops.push_back({std::nextafter(5.0, 6.0), 4.9406564584124654e-324, 0.001, "Office", std::make_pair(-7.0, 7.5), 0});
  g.perturb.line = 1;  // given
  g.perturb.seed = 4294967295u, g.perturb.speed = 0.9, g.perturb.every_s = 3.3, g.perturb.pauses = 1000;
  g.perturb.pause_s = 600, g.perturb.detour = true, g.perturb.via_x_m = 2.5, g.perturb.via_z_m = -1.0 / 7;
  g.perturb.before_stop = 2;
  CameraSpec& c = t.camera;
  c.height_m = 1.65, c.look_at_height_m = 1.2, c.fov_deg = 179.99999999999997, c.framing_deg = -12.5;
  c.radius_m = 0.25, c.v_max_mps = 2.5;
  c.l_min_m = 0.9, c.l_neutral_m = 2.9, c.l_max_m = 7.7;
  c.angle_range_deg = 95, c.angle_step_deg = 2.5;
  c.start_l_m = 3.3, c.start_alpha_deg = -94.99999999999999;
  c.f4 = "world";
  c.smooth_max_accel_mps2 = 2.5, c.smooth_max_jerk_mps3 = 1e4, c.smooth_time_scale_s = 0.05;
  c.window = 100000, c.budget_us = 1e7;
  PreferenceWindow p1;
  p1.from_s = 0.5, p1.to_s = 40, p1.l0_m = 2.75, p1.alpha0_deg = 180, p1.w[0] = 0, p1.w[1] = 1e6, p1.w[2] = 2.5, p1.w[3] = 1.0 / 3;
  PreferenceWindow p2;
  p2.from_s = 40, p2.to_s = 1e9, p2.l0_m = 1000, p2.alpha0_deg = -180, p2.w[0] = 3, p2.w[1] = 0.5, p2.w[2] = 0, p2.w[3] = 7;
  t.preferences = {p1, p2};
  t.planner = "receding";
  t.online_mode = "viability";
  t.online_edits.push_back({50.5, 1.0, -9.8, 3.5, -7.6, 2.2, "forklift", 0});
  t.online_edits.push_back({0.1 + 0.7, -1e-3, -0.5, 1e-3, 2.0 / 3, 100, "pallet", 0});
  t.online_commands.push_back({1, 2.5, -0.1, 3.25, 0, 0.4});
  t.online_commands.push_back({2.5, 1e6, 10, -180, 0, -10});
  t.render.width_px = 8192, t.render.height_px = 1;
  t.render.fps = 23.976, t.render.samples = 8;
  t.render.avatar = "../../avatars/guide.wrl";
  t.world.time_offset_s = -1.0 / 7;
  MoverSpec agv;  // every field away from MoverSpec's defaults
  agv.label = "AGV \"1\"", agv.shape = MoverSpec::Shape::Cylinder, agv.size_m[0] = 0.4 / 3, agv.size_m[1] = 50;
  agv.size_m[2] = 0;
  agv.path_xz_m = {{-20.000000000000004, 1.0 / 3}, {1000.5, -1000.25}, {-1e-300, 7.7}};
  agv.speed_mps = 20, agv.loop = true, agv.start_s = -86400, agv.has_colour = true;
  agv.colour[0] = 0, agv.colour[1] = 1.0 / 3, agv.colour[2] = 1;
  MoverSpec cart = agv;
  cart.label = "cart", cart.shape = MoverSpec::Shape::Box;
  cart.size_m[0] = 1.2, cart.size_m[1] = 0.5000000000000001, cart.size_m[2] = 0.8;
  cart.path_xz_m = {{0.1 + 0.2, 0}, {0.1 + 0.2, 5}};
  cart.speed_mps = 0.1 + 0.7, cart.start_s = 86400, cart.colour[0] = 0.25;
  t.world.movers = {agv, cart};
  return t;
}

TEST(TourWrite, EveryTourFileOfTheRepositoryRoundTrips) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(test::sourcePath("tours")))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  for (const auto& e : fs::recursive_directory_iterator(test::sourcePath("tests/data")))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  const test::ScratchDir scratch("tour_write_repo");
  fs::create_directories(scratch.dir / "a" / "b");
  const int bare_fields = compareTours(Tour{}, Tour{}).fields;  // no stops, no windows
  int read = 0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    Diagnostics d0;
    const auto t = readTourFile(file.string(), d0);
    if (!t) continue;  // a tour that is meant to be refused
    ++read;
    // In another folder than the original: the model must be re-based to name the same file.
    const fs::path out = scratch.dir / "a" / "b" / file.filename();
    const auto back = roundTrip(*t, out);
    ASSERT_TRUE(back);
    const TourDiff diff = compareTours(*t, *back);
    EXPECT_TRUE(diff.differ.empty()) << "differ:" << diff.list() << "\n" << readText(out);
    // Every stop and window compared too: more fields than a tour without them has (the
    // paper scenario's three stops and one window: 86; tests/data/serve/short.yaml's one stop).
    EXPECT_GT(diff.fields, bare_fields + 4 * static_cast<int>(t->guide.stops.size() + t->preferences.size()));
    const std::string text = readText(out);
    EXPECT_EQ(text.rfind(std::string(kTourFileHeader) + "\n", 0), 0u) << text;
    EXPECT_NE(text.find("model: \"../../"), std::string::npos) << "the model is written relative to the file:\n" << text;
    // Written again from what was read back: the same text (nothing drifts).
    const auto again = roundTrip(*back, scratch.dir / "a" / "again.yaml");
    ASSERT_TRUE(again);
    EXPECT_TRUE(compareTours(*t, *again).differ.empty()) << compareTours(*t, *again).list();
  }
  EXPECT_GE(read, 4) << "tours/*.yaml: the demo, forklift, unknown-guide and paper tours";
}

TEST(TourWrite, AHandMadeTourWithEveryFieldSetRoundTrips) {
  const TourFolder f;
  const Tour t = handMade(f);
  // Every field is away from its default (the vectors' elements against default elements).
  Tour defaults;
  defaults.guide.stops.resize(t.guide.stops.size());
  for (auto& s : defaults.guide.stops) s.face_xz_m.reset();
  defaults.preferences.resize(t.preferences.size());
  defaults.online_edits.resize(t.online_edits.size());
  defaults.online_commands.resize(t.online_commands.size());
  defaults.world.movers.resize(t.world.movers.size());
  const TourDiff away = compareTours(t, defaults);
  // A mover is a box or a cylinder: the box one's shape is the default's.
  EXPECT_EQ(away.same, (std::vector<std::string>{"guide.stops.size", "guide.stops[1].face given", "camera.smoothing",
                                                 "preferences.size", "online.edits.size", "online.commands.size",
                                                 "world.movers.size", "world.movers[1].shape"}));
  EXPECT_GT(away.differ.size(), 100u);

  const auto back = roundTrip(t, f.dir / "out" / "hand.yaml");
  ASSERT_TRUE(back);
  const TourDiff diff = compareTours(t, *back);
  EXPECT_TRUE(diff.differ.empty()) << "differ:" << diff.list() << "\n" << readText(f.dir / "out" / "hand.yaml");
  EXPECT_GT(diff.fields, 110);
  // The model and the avatar re-based to the file's folder.
  const std::string text = readText(f.dir / "out" / "hand.yaml");
  EXPECT_NE(text.find("\nmodel: \"../models/m.wrl\"\n"), std::string::npos) << text;
  EXPECT_EQ(back->render.avatar, "../avatars/guide.wrl");
  EXPECT_NE(text.find("0.30000000000000004"), std::string::npos) << "time_step 0.1 + 0.2, exactly:\n" << text;
  EXPECT_EQ(filesIn(f.dir / "out"), std::vector<std::string>{"hand.yaml"});
}

TEST(TourWrite, TheSchemaVariantsRoundTrip) {
  const TourFolder f;
  struct Variant {
    const char* what;
    std::function<void(Tour&)> change;
  };
  const std::vector<Variant> variants = {
      // Off keeps no limits (the schema has no place for them): at their defaults here.
      {"smoothing off", [](Tour& t) {
         const CameraSpec d;
         t.camera.smoothing = false, t.camera.smooth_max_accel_mps2 = d.smooth_max_accel_mps2;
         t.camera.smooth_max_jerk_mps3 = d.smooth_max_jerk_mps3, t.camera.smooth_time_scale_s = d.smooth_time_scale_s;
       }},
      {"smoothing on, default limits", [](Tour& t) {
         const CameraSpec d;
         t.camera.smooth_max_accel_mps2 = d.smooth_max_accel_mps2, t.camera.smooth_max_jerk_mps3 = d.smooth_max_jerk_mps3;
         t.camera.smooth_time_scale_s = d.smooth_time_scale_s;
       }},
      {"window whole", [](Tour& t) { t.camera.window = 0; }},
      {"floor auto", [](Tour& t) { t.floor_y_m.reset(); }},
      {"floor -0", [](Tour& t) { t.floor_y_m = -0.0; }},
      {"no perturbation", [](Tour& t) { t.guide.perturb = GuidePerturbSpec{}; }},
      {"perturbation given, at its defaults", [](Tour& t) { t.guide.perturb = GuidePerturbSpec{}, t.guide.perturb.line = 3; }},
      {"no detour", [](Tour& t) { t.guide.perturb.detour = false, t.guide.perturb.via_x_m = 0, t.guide.perturb.via_z_m = 0, t.guide.perturb.before_stop = 0; }},
      {"no faces", [](Tour& t) { for (auto& s : t.guide.stops) s.face_xz_m.reset(); }},
      {"no lists", [](Tour& t) { t.preferences.clear(), t.online_edits.clear(), t.online_commands.clear(), t.world.movers.clear(); }},
      {"movers once, no colour, no time offset", [](Tour& t) {
         t.world.time_offset_s = 0;
         for (MoverSpec& m : t.world.movers) m.loop = false, m.has_colour = false, m.colour[0] = 0.9, m.colour[1] = 0.6, m.colour[2] = 0.1;
       }},
      {"defaults", [](Tour& t) {
         Tour d;
         d.file = t.file, d.name = t.name, d.model = t.model, d.guide.stops = {TourStop{}};
         d.guide.stops[0].label = "Stop 1";
         t = d;
       }},
      {"absolute avatar", [&f](Tour& t) { t.render.avatar = (f.dir / "avatars" / "guide.wrl").string(); }},
      {"a tour file of its own", [&f](Tour& t) { t.file = (f.dir / "avatars" / "x.yaml").string(), t.render.avatar = "guide.wrl"; }},
  };
  int k = 0;
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.what);
    Tour t = handMade(f);
    v.change(t);
    const fs::path out = f.dir / "out" / ("v" + std::to_string(k++) + ".yaml");
    const auto back = roundTrip(t, out);
    ASSERT_TRUE(back);
    EXPECT_TRUE(compareTours(t, *back).differ.empty()) << "differ:" << compareTours(t, *back).list() << "\n" << readText(out);
  }
  // No name: the reader takes the file's name.
  Tour t = handMade(f);
  t.name.clear();
  const auto back = roundTrip(t, f.dir / "out" / "unnamed.yaml");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->name, "unnamed");
}

TEST(TourWrite, HostileLabelsAndPathsReadBackAsTheyWere) {
  const TourFolder f;
  const std::vector<std::string> labels = {
      "", " ", "\"quoted\"", "it's", "a: b", "key: value # not a comment", "# a comment?", "  leading and trailing  ",
      "Presse – Halle 2 ✓ 工厂 😀", "back\\slash\\", "\\n is not a newline", "\\x41", "yes", "no", "on", "off", "true",
      "1.5", "0x10", "1e3", ".inf", ".nan", "null", "~", "- dash", "[a, b]", "{a: b}", "&anchor", "*alias", "!tag",
      "!!str", "%directive", "@at", "`tick`", "|", ">", "'single'", "---", "...", "a\xc2\x85" "b (NEL)",
      "a\xe2\x80\xa8" "b (LS)", "a\xe2\x80\xa9" "b (PS)", "\xef\xbb\xbf" "BOM", "C1 \xc2\x9b", "\xc2\xa0nbsp",
      std::string(300, 'x') + " long",
  };
  Tour t = handMade(f);
  t.guide.stops.clear();
  t.online_edits.clear();
  for (std::size_t k = 0; k < labels.size(); ++k) {
    t.guide.stops.push_back({static_cast<double>(k), 1, 0, labels[k], std::nullopt, 0});
    if (t.online_edits.size() < kMaxOnlineEdits) t.online_edits.push_back({1, 0, 0, 1, 1, 2, labels[labels.size() - 1 - k], 0});
  }
  t.guide.perturb.before_stop = 0;
  // A model and an avatar whose names need quoting too.
  const std::string odd = "m #1: \"odd\" 'name' \\ ✓ yes.wrl";
  fs::copy_file(f.dir / "models" / "m.wrl", f.dir / "models" / odd);
  t.model = (f.dir / "models" / odd).string();
  t.render.avatar = (f.dir / "avatars" / odd).string();
  fs::copy_file(f.dir / "avatars" / "guide.wrl", t.render.avatar);
  const auto back = roundTrip(t, f.dir / "out" / "hostile.yaml");
  ASSERT_TRUE(back);
  const TourDiff diff = compareTours(t, *back);
  EXPECT_TRUE(diff.differ.empty()) << "differ:" << diff.list() << "\n" << readText(f.dir / "out" / "hostile.yaml");
  ASSERT_EQ(back->guide.stops.size(), labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) EXPECT_EQ(back->guide.stops[k].label, labels[k]);
  EXPECT_EQ(fs::path(back->model).filename().string(), odd);
  // The YAML stays on one line per stop: no raw line break in the text.
  const std::string text = readText(f.dir / "out" / "hostile.yaml");
  EXPECT_EQ(text.find("\xc2\x85"), std::string::npos);
  EXPECT_EQ(text.find("\xe2\x80\xa8"), std::string::npos);
}

TEST(TourWrite, LabelsTheReaderRefusesAreNotWritten) {
  // readTourFile takes no control characters and no invalid UTF-8 in text (labels go into
  // JSON, XML and VRML): such a tour is not written, the reader's error says why.
  const TourFolder f;
  struct Case {
    std::string label;
    const char* words;
  } cases[] = {{"line\nbreak", "must not hold control characters (byte 10"},
               {"tab\there", "must not hold control characters (byte 9"},
               {"cr\r", "must not hold control characters (byte 13"},
               {std::string("nul\0byte", 8), "must not hold control characters (byte 0"},
               {"bell\x07", "must not hold control characters (byte 7"},
               {"del\x7f", "must not hold control characters (byte 127"},
               {"bad\xff\xfe utf-8", "is not valid UTF-8"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.words);
    Tour t = handMade(f);
    t.guide.stops[1].label = c.label;
    const fs::path out = f.dir / "out" / "refused.yaml";
    std::string why;
    EXPECT_FALSE(writeTourFile(t, out.string(), why));
    EXPECT_NE(why.find("guide.stops[1].label " + std::string(c.words)), std::string::npos) << why;
    EXPECT_NE(why.find("would not read back"), std::string::npos) << why;
    EXPECT_TRUE(filesIn(f.dir / "out").empty());
  }
  // The same for a model that is not there.
  Tour t = handMade(f);
  t.model = (f.dir / "models" / "gone.wrl").string();
  std::string why;
  EXPECT_FALSE(writeTourFile(t, (f.dir / "out" / "x.yaml").string(), why));
  EXPECT_NE(why.find("not found"), std::string::npos) << why;
  EXPECT_TRUE(filesIn(f.dir / "out").empty());
}

TEST(TourWrite, AFileTourgenDidNotWriteIsNeverReplaced) {
  const TourFolder f;
  const Tour t = handMade(f);
  const std::vector<std::string> foreign = {
      "name: mine\nmodel: m.wrl\n",
      "",                                                  // empty: not ours either
      std::string(kTourFileHeader) + " by hand\n",         // near misses of the first line
      std::string("#") + kTourFileHeader + "\n",
      std::string(kTourFileHeader).substr(0, 20) + "\n",
      std::string(kTourFileHeader) + "\r\n",
      "model: m.wrl\n" + std::string(kTourFileHeader) + "\n",  // the line, but not the first
  };
  int k = 0;
  for (const std::string& content : foreign) {
    SCOPED_TRACE(content);
    const std::string path = f.write("out/foreign" + std::to_string(k++) + ".yaml", content);
    std::string why;
    EXPECT_FALSE(writeTourFile(t, path, why));
    EXPECT_NE(why.find(path), std::string::npos) << why;
    EXPECT_NE(why.find("was not written by tourgen"), std::string::npos) << why;
    EXPECT_NE(why.find("choose another file name"), std::string::npos) << why;
    EXPECT_EQ(readText(path), content);
    EXPECT_FALSE(fs::exists(path + ".part"));
  }
}

TEST(TourWrite, ASymbolicLinkOrAFolderAtThePathIsRefused) {
  const TourFolder f;
  const Tour t = handMade(f);
  // A link to a tour file tourgen wrote: the link is still not replaced, nor its target.
  const fs::path own = f.dir / "out" / "own.yaml";
  std::string why;
  ASSERT_TRUE(writeTourFile(t, own.string(), why)) << why;
  const std::string before = readText(own);
  const fs::path link = f.dir / "out" / "link.yaml";
  fs::create_symlink(own, link);
  Tour changed = t;
  changed.guide.stops[0].label = "changed";
  EXPECT_FALSE(writeTourFile(changed, link.string(), why));
  EXPECT_NE(why.find(link.string()), std::string::npos) << why;
  EXPECT_NE(why.find("symbolic link"), std::string::npos) << why;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(readText(own), before);
  // A dangling link, a folder.
  const fs::path dangling = f.dir / "out" / "dangling.yaml";
  fs::create_symlink(f.dir / "nowhere.yaml", dangling);
  EXPECT_FALSE(writeTourFile(t, dangling.string(), why));
  EXPECT_NE(why.find("symbolic link"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(f.dir / "nowhere.yaml"));
  const fs::path folder = f.dir / "out" / "folder.yaml";
  fs::create_directory(folder);
  EXPECT_FALSE(writeTourFile(t, folder.string(), why));
  EXPECT_NE(why.find("is a folder"), std::string::npos) << why;
  EXPECT_TRUE(fs::is_empty(folder));
  EXPECT_EQ(filesIn(f.dir / "out"), (std::vector<std::string>{"dangling.yaml", "folder.yaml", "link.yaml", "own.yaml"}));
}

TEST(TourWrite, ItsOwnEarlierFileIsReplaced) {
  const TourFolder f;
  Tour t = handMade(f);
  const fs::path out = f.dir / "out" / "tour.yaml";
  std::string why;
  ASSERT_TRUE(writeTourFile(t, out.string(), why)) << why;
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_write);
  t.guide.stops[0].label = "Second version";
  t.camera.fov_deg = 45;
  const auto back = roundTrip(t, out);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->guide.stops[0].label, "Second version");
  EXPECT_EQ(back->camera.fov_deg, 45);
  EXPECT_EQ(fs::status(out).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(filesIn(f.dir / "out"), std::vector<std::string>{"tour.yaml"});
}

TEST(TourWrite, AnUnfinishedPartOfItsOwnIsReplacedAForeignOneIsNot) {
  const TourFolder f;
  const Tour t = handMade(f);
  const fs::path out = f.dir / "out" / "tour.yaml";
  // What an interrupted write leaves: the header and half a tour.
  f.write("out/tour.yaml.part", std::string(kTourFileHeader) + "\nname: \"half");
  std::string why;
  EXPECT_TRUE(writeTourFile(t, out.string(), why)) << why;
  EXPECT_EQ(filesIn(f.dir / "out"), std::vector<std::string>{"tour.yaml"});
  const fs::path other = f.dir / "out" / "other.yaml";
  const std::string part = f.write("out/other.yaml.part", "my notes\n");
  EXPECT_FALSE(writeTourFile(t, other.string(), why));
  EXPECT_NE(why.find(part), std::string::npos) << why;
  EXPECT_NE(why.find("was not written by tourgen"), std::string::npos) << why;
  EXPECT_EQ(readText(part), "my notes\n");
  EXPECT_FALSE(fs::exists(other));
}

TEST(TourWrite, IOErrorsAreReported) {
  const TourFolder f;
  const Tour t = handMade(f);
  std::string why;
  EXPECT_FALSE(writeTourFile(t, (f.dir / "no_such_folder" / "tour.yaml").string(), why));
  EXPECT_NE(why.find("no_such_folder/tour.yaml.part"), std::string::npos) << why;
  EXPECT_NE(why.find("does the folder exist?"), std::string::npos) << why;
  EXPECT_FALSE(writeTourFile(t, "", why));
  EXPECT_FALSE(why.empty());
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directory(f.dir / "locked");
    fs::permissions(f.dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_FALSE(writeTourFile(t, (f.dir / "locked" / "tour.yaml").string(), why));
    EXPECT_NE(why.find("Permission denied"), std::string::npos) << why;
    fs::permissions(f.dir / "locked", fs::perms::owner_all);
  }
}

/// Changes the current folder for the scope (the reader resolves relative paths from it).
struct InFolder {
  explicit InFolder(const fs::path& dir) : old(fs::current_path()) { fs::current_path(dir); }
  ~InFolder() { fs::current_path(old); }
  fs::path old;
};

TEST(TourWrite, RelativePathsAndFoldersBehindLinksNameTheSameModel) {
  const TourFolder f;
  {
    // Relative to the current folder, as readTourFile gives the model for a relative tour path.
    const InFolder in(f.dir);
    Tour t = handMade(f);
    t.model = "models/m.wrl";
    t.file = "src/deep/hand.yaml";
    fs::create_directories("out/rel");
    const auto back = roundTrip(t, "out/rel/tour.yaml");
    ASSERT_TRUE(back);
    EXPECT_EQ(back->model, "models/m.wrl");
    EXPECT_NE(readText("out/rel/tour.yaml").find("\nmodel: \"../../models/m.wrl\"\n"), std::string::npos);
    EXPECT_TRUE(compareTours(t, *back).differ.empty()) << compareTours(t, *back).list();
    const auto beside = roundTrip(t, "beside.yaml");  // no folder part
    ASSERT_TRUE(beside);
    EXPECT_EQ(beside->model, "models/m.wrl");
  }
  // Written through a link to a folder two levels down: "../../models/m.wrl" from the
  // link's target would read, joined to the link's name and normalised as the reader does,
  // as a file beside the scratch folder. The model is written absolute then.
  fs::create_directories(f.dir / "deep" / "down");
  fs::create_directory_symlink(f.dir / "deep" / "down", f.dir / "link");
  const Tour t = handMade(f);
  const auto back = roundTrip(t, f.dir / "link" / "tour.yaml");
  ASSERT_TRUE(back);
  EXPECT_TRUE(compareTours(t, *back).differ.empty()) << compareTours(t, *back).list();
  const std::string text = readText(f.dir / "link" / "tour.yaml");
  EXPECT_NE(text.find("\nmodel: \"/"), std::string::npos) << text;
  // A link to a folder one level down: the relative path reads the same both ways.
  fs::create_directory_symlink(f.dir / "deep", f.dir / "link1");
  const auto back1 = roundTrip(t, f.dir / "link1" / "tour.yaml");
  ASSERT_TRUE(back1);
  EXPECT_TRUE(compareTours(t, *back1).differ.empty()) << compareTours(t, *back1).list();
  EXPECT_NE(readText(f.dir / "link1" / "tour.yaml").find("\nmodel: \"../models/m.wrl\""), std::string::npos);
}

TEST(TourWrite, TheTextStartsWithTheHeaderAndNamesEveryKey) {
  const TourFolder f;
  const std::string text = tourYaml(handMade(f), "x.wrl");
  EXPECT_EQ(text.rfind(std::string(kTourFileHeader) + "\n", 0), 0u);
  for (const char* key : {"name:", "model: \"x.wrl\"", "units:", "up: \"z\"", "time_step:", "floor:", "cell:", "margin:",
                          "walk_band:", "sight_band:", "radius:", "height:", "speed:", "acceleration:", "turning_radius:",
                          "turn_rate:", "start: {position:", "stops:", "face:", "perturb:", "seed: 4294967295", "every:",
                          "pauses: 1000", "pause:", "detour: {via:", "look_at_height:", "fov:", "framing:", "v_max:",
                          "distance: {min:", "angle: {range:", "start: {distance:", "f4: \"world\"",
                          "smoothing: {max_accel: 2.5, max_jerk: 10000, time_scale: 0.05}", "window: 100000",
                          "budget_us: 1e+07", "preferences:", "alpha0:", "planner: \"receding\"", "mode: \"viability\"",
                          "edits:", "commands:", "size: [8192, 1]", "fps: 23.976", "samples: 8", "avatar:"})
    EXPECT_NE(text.find(key), std::string::npos) << key << "\n" << text;
}

}  // namespace
}  // namespace tourgen

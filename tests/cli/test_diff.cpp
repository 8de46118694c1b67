// tourgen diff through the real binary (issue 18): exit codes, limits, bad input, output.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <regex>
#include <nlohmann/json.hpp>
#include <vector>
#include <zlib.h>

#include "cli/run_tourgen.h"
#include "test_paths.h"
#include "tourgen/video/encoder.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

using test::runTourgen;
using test::slurp;

/// A grey w x h PNG with a w_sq x h_sq blue square at (x, y) when w_sq > 0.
std::string png(const fs::path& path, int w, int h, int x = 0, int y = 0, int w_sq = 0, int h_sq = 0) {
  std::vector<uint8_t> rgb(3 * w * h, 128);
  for (int j = y; j < y + h_sq; ++j)
    for (int i = x; i < x + w_sq; ++i) {
      uint8_t* p = &rgb[3 * (j * w + i)];
      p[0] = 20, p[1] = 60, p[2] = 220;
    }
  std::string why;
  EXPECT_TRUE(writePng(path.string(), rgb.data(), w, h, 3 * w, why)) << why;
  return path.string();
}

TEST(CliDiff, IdenticalFramesExitZeroAndAChangedSquareOneWithItsRegion) {
  const test::ScratchDir dir("diff");
  const std::string a = png(dir.dir / "a.png", 80, 60), same = png(dir.dir / "same.png", 80, 60),
                    b = png(dir.dir / "b.png", 80, 60, 33, 20, 10, 10);
  const auto r0 = runTourgen({"diff", a, same});
  EXPECT_EQ(r0.status, 0) << r0.out << r0.err;
  EXPECT_NE(r0.out.find("0 changed, 0 over the limits"), std::string::npos) << r0.out;
  const fs::path out = dir.dir / "out";
  const auto r1 = runTourgen({"diff", a, b, "--out", out.string()});
  EXPECT_EQ(r1.status, 1) << r1.out << r1.err;
  EXPECT_NE(r1.out.find("b.png: 100 pixels changed"), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find("largest 10 x 10 at (33, 20)"), std::string::npos) << r1.out;
  const auto j = nlohmann::json::parse(slurp(out / "diff.json"));
  EXPECT_EQ(j["changed_pixels"], 100);
  EXPECT_EQ(j["per_frame"][0]["largest_regions"][0]["x"], 33);
  EXPECT_EQ(j["per_frame"][0]["largest_regions"][0]["width"], 10);
  EXPECT_TRUE(fs::is_regular_file(out / "report.html"));
  // The summary strip: one changed frame, A | B | difference at half size (120 x 30).
  std::vector<uint8_t> strip;
  int sw = 0, sh = 0;
  std::string strip_why;
  ASSERT_TRUE(readPng((out / "summary.png").string(), strip, sw, sh, strip_why)) << strip_why;
  EXPECT_EQ(sw, 120);
  EXPECT_EQ(sh, 30);
  EXPECT_EQ(j["most_changed_frames"][0], "b.png");
  std::vector<uint8_t> picture;
  int w = 0, h = 0;
  std::string why;
  ASSERT_TRUE(readPng((out / "diff_b.png").string(), picture, w, h, why)) << why;
  EXPECT_EQ(picture[3 * (25 * 80 + 38)], 255);  // a changed pixel is red
  EXPECT_EQ(picture[3 * (25 * 80 + 38) + 1], 0);
  // Limits: 100 pixels allowed, or 0.5 % of them, is within them; 99 is not.
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-pixels", "100"}).status, 0);
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-fraction", "0.05"}).status, 0);
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-pixels", "99"}).status, 1);
  EXPECT_EQ(runTourgen({"diff", a, b, "--fail-pixels", "100", "--hard-fail", "0.2"}).status, 1);
  const auto js = runTourgen({"diff", a, b, "--json"});
  EXPECT_EQ(nlohmann::json::parse(js.out)["frames_over_limits"], 1) << js.out;
}

TEST(CliDiff, BadInputIsExitTwoNamingTheFile) {
  const test::ScratchDir dir("diff_bad");
  const std::string a = png(dir.dir / "a.png", 80, 60), small = png(dir.dir / "small.png", 40, 30);
  const auto sizes = runTourgen({"diff", a, small});
  EXPECT_EQ(sizes.status, 2);
  EXPECT_NE(sizes.err.find("small.png: error: is 40 x 30 pixels but"), std::string::npos) << sizes.err;
  const auto missing = runTourgen({"diff", a, (dir.dir / "nope.png").string()});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nope.png: error: does not exist"), std::string::npos) << missing.err;
  dir.write("text.png", "not a picture");
  EXPECT_EQ(runTourgen({"diff", a, (dir.dir / "text.png").string()}).status, 2);
  dir.write("tour.mp4", "x");
  const auto mp4 = runTourgen({"diff", (dir.dir / "tour.mp4").string(), (dir.dir / "tour.mp4").string()});
  EXPECT_EQ(mp4.status, 2);
  EXPECT_NE(mp4.err.find("tour.mp4: error: cannot read"), std::string::npos) << mp4.err;
  EXPECT_NE(mp4.err.find("not a video file"), std::string::npos) << mp4.err;
  EXPECT_EQ(runTourgen({"diff", (dir.dir / "tour.mp4").string(), a}).status, 2);  // a video against one PNG
  // Folders: frames matched by name; one missing on a side is named.
  fs::create_directories(dir.dir / "A");
  fs::create_directories(dir.dir / "B");
  for (const char* f : {"frame_000000.png", "frame_000001.png"}) png(dir.dir / "A" / f, 16, 16);
  png(dir.dir / "B" / "frame_000000.png", 16, 16);
  const auto gap = runTourgen({"diff", (dir.dir / "A").string(), (dir.dir / "B").string()});
  EXPECT_EQ(gap.status, 2);
  EXPECT_NE(gap.err.find("frame_000001.png: error: is missing"), std::string::npos) << gap.err;
  png(dir.dir / "B" / "frame_000001.png", 16, 16, 2, 2, 3, 3);
  const auto both = runTourgen({"diff", (dir.dir / "A").string(), (dir.dir / "B").string()});
  EXPECT_EQ(both.status, 1);
  EXPECT_NE(both.out.find("2 frames compared"), std::string::npos) << both.out;
  EXPECT_NE(both.out.find("1 changed"), std::string::npos) << both.out;
  EXPECT_EQ(runTourgen({"diff", a, (dir.dir / "A").string()}).status, 2);  // a file against a folder
}

/// A w x h grey PNG written row by row (zlib streaming, level 1): a 16,384^2 frame without
/// holding its 805 MB of pixels.
std::string bigPng(const fs::path& path, int w, int h) {
  std::string idat;
  z_stream z{};
  EXPECT_EQ(deflateInit(&z, 1), Z_OK);
  std::vector<unsigned char> row(1 + 3 * static_cast<std::size_t>(w), 128), out(1 << 16);
  row[0] = 0;  // filter: none
  for (int y = 0; y <= h; ++y) {
    z.next_in = y < h ? row.data() : nullptr;
    z.avail_in = y < h ? static_cast<uInt>(row.size()) : 0;
    int status;
    do {
      z.next_out = out.data(), z.avail_out = static_cast<uInt>(out.size());
      status = deflate(&z, y < h ? Z_NO_FLUSH : Z_FINISH);
      idat.append(reinterpret_cast<const char*>(out.data()), out.size() - z.avail_out);
    } while (z.avail_out == 0 || (y == h && status != Z_STREAM_END));
  }
  deflateEnd(&z);
  std::string file("\x89PNG\r\n\x1a\n", 8);
  auto chunk = [&](const char* type, const std::string& data) {
    const auto be = [&](uint32_t v) { for (int k = 3; k >= 0; --k) file.push_back(static_cast<char>(v >> (8 * k))); };
    be(static_cast<uint32_t>(data.size()));
    const std::string body = std::string(type, 4) + data;
    file += body;
    be(static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
  };
  std::string ihdr;
  for (uint32_t v : {static_cast<uint32_t>(w), static_cast<uint32_t>(h)})
    for (int k = 3; k >= 0; --k) ihdr.push_back(static_cast<char>(v >> (8 * k)));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, no interlace
  chunk("IHDR", ihdr);
  chunk("IDAT", idat);
  chunk("IEND", "");
  std::ofstream(path, std::ios::binary) << file;
  return path.string();
}

TEST(CliDiff, FramesBeyondTheMemoryBudgetAreRefusedFromTheirHeadersBeforeDecoding) {
  // Two 16,384^2 PNGs under --max-memory 1G ended in exit 1 (an internal error) after 21 s,
  // folders of them took 98 s and 7 GB: a pair now costs 15 bytes a pixel (A, B, the mask,
  // the regions) and is estimated from the PNG headers before any pixel is decoded.
  const test::ScratchDir dir("diff_big");
  const std::string a = bigPng(dir.dir / "a.png", 16384, 16384), b = (dir.dir / "b.png").string();
  fs::copy_file(a, b);
  int w = 0, h = 0;
  std::string why;
  ASSERT_TRUE(readPngSize(a, w, h, why)) << why;
  ASSERT_EQ(w, 16384);
  const auto files = runTourgen({"--max-memory", "1G", "diff", a, b});
  EXPECT_EQ(files.status, 2) << files.out << files.err;
  EXPECT_NE(files.err.find("b.png: error: holds frames of 16384 x 16384 pixels: comparing one pair needs about 4.03 GB, "
                           "more than the memory budget of 1.07 GB (--max-memory)"),
            std::string::npos)
      << files.err;
  EXPECT_EQ(std::count(files.err.begin(), files.err.end(), '\n'), 1) << files.err;
  // Folders: a first frame that fits sets the workers; a later one beyond them is refused
  // before it is decoded, named with its size.
  for (const char* side : {"A", "B"}) {
    fs::create_directories(dir.dir / side);
    png(dir.dir / side / "frame_000000.png", 64, 48);
    fs::copy_file(a, dir.dir / side / "frame_000001.png");
  }
  const auto folders = runTourgen({"--max-memory", "1G", "diff", (dir.dir / "A").string(), (dir.dir / "B").string()});
  EXPECT_EQ(folders.status, 2) << folders.out << folders.err;
  EXPECT_NE(folders.err.find("frame_000001.png: error: is 16384 x 16384 pixels: comparing it with frames of 64 x 48 pixels "
                             "before it on "),
            std::string::npos)
      << folders.err;
  EXPECT_NE(folders.err.find("needs more than the memory budget of 1.07 GB (--max-memory)"), std::string::npos) << folders.err;
  // Under a budget that holds them the same frames compare (identical: exit 0).
  const std::string c = bigPng(dir.dir / "c.png", 2048, 2048);
  const auto fits = runTourgen({"--max-memory", "1G", "diff", c, c});
  EXPECT_EQ(fits.status, 0) << fits.out << fits.err;
}

TEST(CliDiff, AFileAgainstAFolderNamesEachSideForWhatItIs) {
  // `diff file folder` said the file "is a folder but <folder> is a file".
  const test::ScratchDir dir("diff_kinds");
  const std::string a = png(dir.dir / "a.png", 16, 16);
  fs::create_directories(dir.dir / "F");
  png(dir.dir / "F" / "frame_000000.png", 16, 16);
  const std::string folder = (dir.dir / "F").string();
  for (const auto& args : {std::vector<std::string>{"diff", a, folder}, std::vector<std::string>{"diff", folder, a}}) {
    const auto r = runTourgen(args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("a.png: error: is a file but " + folder + " is a folder"), std::string::npos) << r.err;
  }
}

TEST(CliDiff, AFifoOrADeviceIsRefusedAtOnceNeverWaitedOn) {
  // A FIFO blocked `tourgen diff` for ever (open() waits for a writer): refused by its kind.
  const test::ScratchDir dir("diff_fifo");
  const std::string a = png(dir.dir / "a.png", 16, 16);
  const std::string fifo_png = (dir.dir / "fifo.png").string(), fifo_mp4 = (dir.dir / "fifo.mp4").string();
  ASSERT_EQ(::mkfifo(fifo_png.c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(fifo_mp4.c_str(), 0600), 0);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"diff", fifo_png, a}, {"diff", a, fifo_png}, {"diff", fifo_mp4, fifo_mp4}, {"diff", "/dev/zero", a}}) {
    const auto r = runTourgen(args, "timeout 20 ");
    EXPECT_EQ(r.status, 2) << args[1] << " " << args[2] << ": " << r.err;
    EXPECT_NE(r.err.find("is not a regular file"), std::string::npos) << r.err;
  }
}

/// Frame k of a small moving picture: a gradient with a square that moves 2 px a frame.
std::vector<uint8_t> movingFrame(int w, int h, int k) {
  std::vector<uint8_t> rgb(3 * static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * w + x)];
      const bool square = x >= 4 + 2 * k && x < 20 + 2 * k && y >= 12 && y < 28;
      p[0] = square ? 230 : static_cast<uint8_t>(40 + 2 * x), p[1] = square ? 40 : static_cast<uint8_t>(60 + 2 * y),
      p[2] = square ? 30 : 120;
    }
  return rgb;
}

/// An MP4 of frames 0..n-1 of movingFrame at `fps`; with `folder`, the same frames as PNGs.
void movingVideo(const fs::path& mp4, int w, int h, int n, double fps, const fs::path& folder = {}) {
  quietVideoLibraries();
  VideoEncoder video;
  std::string why;
  ASSERT_TRUE(video.open(mp4.string(), w, h, fps, why)) << why;
  if (!folder.empty()) fs::create_directories(folder);
  for (int k = 0; k < n; ++k) {
    const std::vector<uint8_t> rgb = movingFrame(w, h, k);
    ASSERT_TRUE(video.addFrame(rgb.data(), 3 * static_cast<std::size_t>(w), why)) << why;
    if (!folder.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", k);
      ASSERT_TRUE(writePng((folder / name).string(), rgb.data(), w, h, 3 * static_cast<std::size_t>(w), why)) << why;
    }
  }
  ASSERT_TRUE(video.finish(why)) << why;
}

TEST(CliDiff, VideosFrameByFrameAndAVideoAgainstItsOwnFramesWithinTheCodecsLoss) {
  // Two MP4s decoded (in a child process) and compared frame k with frame k; an MP4 against
  // the folder of the frames it was encoded from differs by the codec's loss only: H.264
  // at crf 20 (the encoder's default) keeps every frame of this picture above 30 dB PSNR
  // and under 1 % of its pixels over the perceptual threshold 0.1.
  const test::ScratchDir dir("diff_video");
  const int w = 96, h = 64, n = 12;
  movingVideo(dir.dir / "a.mp4", w, h, n, 10, dir.dir / "frames");
  movingVideo(dir.dir / "again.mp4", w, h, n, 10);
  const std::string a = (dir.dir / "a.mp4").string();
  const auto same = runTourgen({"diff", a, (dir.dir / "again.mp4").string()});
  EXPECT_EQ(same.status, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("12 frames compared"), std::string::npos) << same.out;
  const auto own = runTourgen({"diff", a, (dir.dir / "frames").string(), "--json", "--fail-fraction", "0.01"});
  EXPECT_EQ(own.status, 0) << own.out << own.err;
  const auto j = nlohmann::json::parse(own.out);
  ASSERT_EQ(j["frames"], n);
  double min_psnr = 1e9;
  for (const auto& f : j["per_frame"]) {
    ASSERT_FALSE(f["psnr_db"].is_null());
    min_psnr = std::min(min_psnr, f["psnr_db"].get<double>());
    EXPECT_LT(f["changed_fraction"].get<double>(), 0.01) << f["frame"];
  }
  EXPECT_GT(min_psnr, 30.0);
  std::printf("MP4 (crf 20) against its own frames: lowest PSNR %.1f dB over %d frames\n", min_psnr, n);
  // Frame k against frame k: a video that starts one frame later differs in every frame.
  {
    VideoEncoder video;
    std::string why;
    ASSERT_TRUE(video.open((dir.dir / "later.mp4").string(), w, h, 10, why)) << why;
    for (int k = 1; k <= n; ++k) {
      const std::vector<uint8_t> rgb = movingFrame(w, h, k);
      ASSERT_TRUE(video.addFrame(rgb.data(), 3 * static_cast<std::size_t>(w), why)) << why;
    }
    ASSERT_TRUE(video.finish(why)) << why;
  }
  const fs::path out = dir.dir / "out";
  const auto later = runTourgen({"diff", a, (dir.dir / "later.mp4").string(), "--out", out.string(), "--json"});
  EXPECT_EQ(later.status, 1) << later.err;
  EXPECT_EQ(nlohmann::json::parse(later.out)["changed_frames"], n);
  EXPECT_TRUE(fs::is_regular_file(out / "a_frame_000003.png"));  // a video's frames are kept for the report
  EXPECT_TRUE(fs::is_regular_file(out / "b_frame_000003.png"));
  EXPECT_TRUE(fs::is_regular_file(out / "diff_frame_000003.png"));
  // Bad input: another frame rate, another size, one frame fewer, a frame missing from the folder.
  movingVideo(dir.dir / "fast.mp4", w, h, n, 25);
  const auto rate = runTourgen({"diff", a, (dir.dir / "fast.mp4").string()});
  EXPECT_EQ(rate.status, 2);
  EXPECT_NE(rate.err.find("fast.mp4: error: runs at 25/1 frames/s but"), std::string::npos) << rate.err;
  movingVideo(dir.dir / "wide.mp4", w + 16, h, n, 10);
  const auto size = runTourgen({"diff", a, (dir.dir / "wide.mp4").string()});
  EXPECT_EQ(size.status, 2);
  EXPECT_NE(size.err.find("wide.mp4: error: is 112 x 64 pixels but"), std::string::npos) << size.err;
  movingVideo(dir.dir / "short.mp4", w, h, n - 1, 10);
  const auto shorter = runTourgen({"diff", a, (dir.dir / "short.mp4").string()});
  EXPECT_EQ(shorter.status, 2);
  EXPECT_NE(shorter.err.find("short.mp4: error: ends after 11 frames but"), std::string::npos) << shorter.err;
  fs::remove(dir.dir / "frames" / "frame_000005.png");
  const auto gap = runTourgen({"diff", a, (dir.dir / "frames").string()});
  EXPECT_EQ(gap.status, 2);
  EXPECT_NE(gap.err.find("frame_000005.png: error: is missing"), std::string::npos) << gap.err;
}

TEST(CliDiff, WithIdPassesTheChangedPixelsAreAttributedToTheObjectThatChangedAndNothingElse) {
  // two_rooms.wrl with a bin beside the stop, in view as the guide arrives, rendered with
  // --ids from one plan's camera; then the bin moved 0.3 m, recoloured, or gone with a
  // pallet in its place.
  const test::ScratchDir dir("diff_objects");
  const std::string rooms = slurp(test::sourcePath("tests/data/good/two_rooms.wrl"));
  auto model = [&](const std::string& name, const std::string& extra) {
    dir.write(name, rooms + "\n" + extra + "\n");
    dir.write(name + ".yaml", "model: " + name + "\ntime_step: 0.1\nguide:\n  start: {position: [2, 2], heading: 0}\n"
                                         "  stops:\n    - {position: [3, 5], dwell: 0.5}\n"
                                         "render: {size: [160, 120], fps: 10, samples: 4}\n");
    return (dir.dir / (name + ".yaml")).string();
  };
  auto bin = [](double x, const char* colour) {
    return std::string("DEF Bin Transform { translation ") + std::to_string(x) +
           " 0.4 6.2 children Shape { appearance Appearance { material Material { diffuseColor " + colour +
           " } } geometry Box { size 0.4 0.8 0.4 } } }";
  };
  const std::string a = model("a.wrl", bin(2.2, "0.8 0.5 0.1"));
  const std::string moved = model("moved.wrl", bin(2.5, "0.8 0.5 0.1"));
  const std::string recoloured = model("recoloured.wrl", bin(2.2, "0.1 0.3 0.9"));
  const std::string swapped = model("swapped.wrl", "DEF Pallet Transform { translation 3.8 0.15 6.4 children Shape { "
                                                   "appearance Appearance { material Material { diffuseColor 0.6 0.4 0.2 } } "
                                                   "geometry Box { size 1.0 0.3 0.8 } } }");
  const fs::path plan = dir.dir / "plan";
  ASSERT_EQ(runTourgen({"plan", a, "--out", plan.string()}).status, 0);
  auto render = [&](const std::string& tour, const std::string& out) {
    const auto r = runTourgen({"render", tour, "--out", (dir.dir / out).string(), "--quiet", "--ids", "--camera", plan.string()});
    EXPECT_EQ(r.status, 0) << r.err;
    return (dir.dir / out / "frames").string();
  };
  const std::string fa = render(a, "ra"), fm = render(moved, "rm"), fc = render(recoloured, "rc"), fs_ = render(swapped, "rs");
  // The ID pass's files: an ID and an edge image per frame, objects.json naming the bin.
  EXPECT_TRUE(fs::is_regular_file(fs::path(fa) / "frame_000000.ids.png"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(fa) / "frame_000000.edges.ids.png"));
  const auto objects = nlohmann::json::parse(slurp(fs::path(fa) / "objects.json"));
  bool named = false;
  for (const auto& o : objects["objects"]) named |= o["name"] == "Bin";
  EXPECT_TRUE(named) << objects.dump();
  auto diff = [&](const std::string& b) {
    const auto r = runTourgen({"diff", fa, b, "--json"});
    EXPECT_EQ(r.status, 1) << r.err;
    return nlohmann::json::parse(r.out)["objects"];
  };
  const auto m = diff(fm);
  ASSERT_EQ(m["changed"].size(), 1u) << m.dump(1);
  EXPECT_EQ(m["changed"][0]["object"], "Bin");
  EXPECT_GT(m["changed"][0]["silhouette_pixels"].get<long>(), 50);
  EXPECT_EQ(m["changed"][0]["in_model"], "moved by (0.30, 0.00, 0.00) m");
  EXPECT_TRUE(m["appeared"].empty() && m["gone"].empty());
  const auto c = diff(fc);
  ASSERT_EQ(c["changed"].size(), 1u) << c.dump(1);
  EXPECT_EQ(c["changed"][0]["object"], "Bin");
  EXPECT_EQ(c["changed"][0]["in_image"], "colour changed only");
  EXPECT_EQ(c["changed"][0]["in_model"], "material changed");
  const auto s2 = diff(fs_);
  std::set<std::string> names;
  for (const auto& o : s2["changed"]) names.insert(o["object"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"Bin", "Pallet"})) << s2.dump(1);
  EXPECT_EQ(s2["appeared"], nlohmann::json::array({"Pallet"}));
  EXPECT_EQ(s2["gone"], nlohmann::json::array({"Bin"}));
  // Rendered again into the same folder (the ID files are render's own): the same frames.
  const auto in_place = runTourgen({"render", a, "--out", (dir.dir / "ra").string(), "--quiet", "--ids", "--camera", plan.string()});
  EXPECT_EQ(in_place.status, 0) << in_place.err;
  // The same scene rendered again: nothing changed, nothing named.
  const std::string again = render(a, "again");
  const auto same = runTourgen({"diff", fa, again, "--json"});
  EXPECT_EQ(same.status, 0) << same.err;
  EXPECT_TRUE(nlohmann::json::parse(same.out)["objects"]["changed"].empty());
  // Bad ID passes: a missing edge image, a damaged objects.json: exit 2 naming the file.
  fs::remove(fs::path(again) / "frame_000003.edges.ids.png");
  const auto missing = runTourgen({"diff", fa, again});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("frame_000003.edges.ids.png: error: cannot be read"), std::string::npos) << missing.err;
  dir.write("again/frames/objects.json", "{\"format\": \"tourgen object ids 1\", \"objects\": [{\"value\": 0}]}");
  const auto bad = runTourgen({"diff", fa, again});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("objects.json: error: "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("objects[0].value is not a whole number in 1..65534"), std::string::npos) << bad.err;
  // One side without ID passes: compared, attribution skipped with the reason.
  const auto plain = runTourgen({"render", a, "--out", (dir.dir / "plain").string(), "--quiet", "--camera", plan.string()});
  ASSERT_EQ(plain.status, 0);
  const auto note = runTourgen({"diff", fa, (dir.dir / "plain" / "frames").string()});
  EXPECT_EQ(note.status, 0) << note.out << note.err;
  EXPECT_NE(note.out.find("object attribution needs ID passes on both sides"), std::string::npos) << note.out;
}

TEST(CliDiff, TheDemoWorkflowNamesTheRepaintedPressAndNothingElse) {
  // Issue 18's "Done when", as make demo runs it (tools/diff/changed_machine_demo.sh), at a
  // small size: plan the demo tour, repaint Press_2 in a copy of the factory, render both
  // from the plan's camera at the press line with --ids, diff: Press_2 alone is named.
  const test::ScratchDir dir("diff_demo");
  const fs::path plan = dir.dir / "plan";
  ASSERT_EQ(runTourgen({"plan", test::sourcePath("tours/factory-demo.yaml"), "--out", plan.string()}).status, 0);
  const fs::path log = dir.dir / "log.txt";
  const std::string cmd = test::shellQuote(test::sourcePath("tools/diff/changed_machine_demo.sh")) + " " +
                          test::shellQuote(TOURGEN_EXE) + " " + test::shellQuote(plan.string()) + " " +
                          test::shellQuote((dir.dir / "out").string()) + " 192x108 2700:2760 > " +
                          test::shellQuote(log.string()) + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(log);
  const std::string text = slurp(log);
  const std::size_t at = text.find("objects that changed in the frames:\n");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string rest = text.substr(at);
  EXPECT_NE(rest.find("\n  Press_2: "), std::string::npos) << rest;
  EXPECT_NE(rest.find("in 60 frames"), std::string::npos) << rest;
  EXPECT_NE(rest.find("model: material changed\nappeared: none; gone: none\n"), std::string::npos) << rest;
  EXPECT_EQ(std::count(rest.begin(), rest.end(), '\n'), 4) << "one object line only:\n" << rest;
  const auto j = nlohmann::json::parse(slurp(dir.dir / "out" / "report" / "diff.json"));
  ASSERT_EQ(j["objects"]["changed"].size(), 1u);
  EXPECT_EQ(j["objects"]["changed"][0]["object"], "Press_2");
  const std::string html = slurp(dir.dir / "out" / "report" / "report.html");
  EXPECT_NE(html.find("<li>Press_2: "), std::string::npos);
}

TEST(CliDiff, PixelsOverAnAbsoluteThresholdAndPsnrAgreeWithIdiff) {
  // An independent check: OpenImageIO's idiff counts the pixels with a channel differing
  // by more than its -fail threshold, and its PSNR; tourgen diff's pixels_over_absolute and
  // psnr_db must say the same for the same pair (400 pixels changed by 5..80 levels in one
  // channel, fixed seed; some just under and just over 0.1 of 255).
  if (std::system("command -v idiff >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "idiff is not installed (Debian package openimageio-tools; make deps installs it)";
  const test::ScratchDir dir("diff_idiff");
  const int w = 64, h = 48;
  std::vector<uint8_t> a(3 * w * h, 128), b = a;
  std::mt19937 rng(20261217);
  const int deltas[] = {5, 20, 25, 26, 27, 40, 80};
  for (int k = 0; k < 400; ++k) b[3 * (rng() % (w * h)) + rng() % 3] = static_cast<uint8_t>(128 + deltas[rng() % 7]);
  std::string why;
  ASSERT_TRUE(writePng((dir.dir / "a.png").string(), a.data(), w, h, 3 * w, why));
  ASSERT_TRUE(writePng((dir.dir / "b.png").string(), b.data(), w, h, 3 * w, why));
  for (const char* threshold : {"0.1", "0.05", "0.2"}) {
    SCOPED_TRACE(threshold);
    const std::string log = (dir.dir / "idiff.txt").string();
    const std::string cmd = std::string("idiff -fail ") + threshold + " -failpercent 100 " +
                            test::shellQuote((dir.dir / "a.png").string()) + " " +
                            test::shellQuote((dir.dir / "b.png").string()) + " > " + test::shellQuote(log) + " 2>&1";
    (void)std::system(cmd.c_str());  // its exit status says pass or fail; the counts are in its output
    const std::string text = slurp(log);
    // Its -warn line (threshold 1e-6 by default) comes first; the -fail line names our threshold.
    const std::regex over(std::string("([0-9]+) pixels \\([^)]*\\) over ") + threshold + "\n"),
        psnr("Peak SNR = ([0-9.]+)");
    std::smatch m, p;
    ASSERT_TRUE(std::regex_search(text, m, over)) << text;
    ASSERT_TRUE(std::regex_search(text, p, psnr)) << text;
    const auto ours = runTourgen({"diff", (dir.dir / "a.png").string(), (dir.dir / "b.png").string(), "--json",
                                  "--absolute", threshold});
    const auto j = nlohmann::json::parse(ours.out);
    EXPECT_EQ(j["per_frame"][0]["pixels_over_absolute"].get<long>(), std::stol(m[1].str())) << text;
    EXPECT_NEAR(j["per_frame"][0]["psnr_db"].get<double>(), std::stod(p[1].str()), 0.01) << text;
  }
}

}  // namespace
}  // namespace tourgen

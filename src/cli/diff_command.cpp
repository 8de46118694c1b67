// tourgen diff A B: compares two PNG frames or two folders of frames (matched by name)
// with the perceptual comparison of tourgen/imagediff, prints what changed and where, and
// exits 0 (every frame within the limits), 1 (some frame is not) or 2 (bad input).
// With --out DIR: a difference picture per changed frame, diff.json and report.html.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "commands.h"
#include "model_args.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/xml_text.h"
#include "tourgen/imagediff/image_diff.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen::cli {
namespace {

struct DiffCommandOptions {
  std::string a, b, out;
  double threshold = 0.1;
  double fail_fraction = 0;  ///< a frame fails above this fraction of changed pixels ...
  long fail_pixels = 0;      ///< ... and above this many
  double hard_fail = 1.0;    ///< any pixel farther than this fails its frame
  bool aa = true;
  double absolute = 0.1;  ///< for pixels_over_absolute (idiff's -fail)
  bool json = false;
  bool quiet = false;
};

/// The frames to compare: (name, path in A, path in B). False with one error.
bool framePairs(const DiffCommandOptions& o, std::vector<std::array<std::string, 3>>& pairs, Diagnostics& diag) {
  std::error_code ec;
  const bool dir_a = fs::is_directory(o.a, ec), dir_b = fs::is_directory(o.b, ec);
  for (const std::string* p : {&o.a, &o.b}) {
    if (!fs::exists(*p, ec)) {
      diag.error(*p, 0, "does not exist; give two PNG files or two folders of PNG frames");
      return false;
    }
    const std::string ext = fs::path(*p).extension().string();
    if (!fs::is_directory(*p, ec) && (ext == ".mp4" || ext == ".MP4")) {
      diag.error(*p, 0, "comparing MP4 files is not built yet; compare the frame folders (render's frames/) instead");
      return false;
    }
  }
  if (dir_a != dir_b) {
    diag.error(dir_a ? o.b : o.a, 0, std::string("is ") + (dir_a ? "a file" : "a folder") + " but " +
                                         (dir_a ? o.a : o.b) + " is " + (dir_a ? "a folder" : "a file") +
                                         "; compare two PNG files or two folders");
    return false;
  }
  if (!dir_a) {
    pairs.push_back({fs::path(o.b).filename().string(), o.a, o.b});  // named by the new one
    return true;
  }
  auto pngs = [&](const std::string& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file(ec) && e.path().extension() == ".png") names.insert(e.path().filename().string());
    return names;
  };
  const std::set<std::string> in_a = pngs(o.a), in_b = pngs(o.b);
  if (in_a.empty()) {
    diag.error(o.a, 0, "holds no .png frames");
    return false;
  }
  for (const std::string& n : in_a)
    if (!in_b.count(n)) {
      diag.error((fs::path(o.b) / n).string(), 0, "is missing: " + o.a + " has this frame and " + o.b + " has not");
      return false;
    }
  for (const std::string& n : in_b)
    if (!in_a.count(n)) {
      diag.error((fs::path(o.a) / n).string(), 0, "is missing: " + o.b + " has this frame and " + o.a + " has not");
      return false;
    }
  for (const std::string& n : in_a) pairs.push_back({n, (fs::path(o.a) / n).string(), (fs::path(o.b) / n).string()});
  return true;
}

nlohmann::json regionsJson(const FrameDiff& d, std::size_t max_regions) {
  nlohmann::json r = nlohmann::json::array();
  for (std::size_t k = 0; k < d.regions.size() && k < max_regions; ++k) {
    const DiffRegion& g = d.regions[k];
    r.push_back({{"x", g.x0}, {"y", g.y0}, {"width", g.x1 - g.x0}, {"height", g.y1 - g.y0}, {"pixels", g.pixels}});
  }
  return r;
}


int runDiff(const DiffCommandOptions& o) {
  Diagnostics diag;
  std::vector<std::array<std::string, 3>> pairs;
  if (!framePairs(o, pairs, diag)) {
    printError(diag, "");
    return kExitBadInput;
  }
  OutputFolder folder;
  if (!o.out.empty() && !folder.begin(o.out, {o.a, o.b}, diag)) {
    printError(diag, "");
    return kExitBadInput;
  }
  DiffOptions options;
  options.threshold = o.threshold;
  options.detect_aa = o.aa;
  options.absolute_threshold = o.absolute;
  // Compared on every core (PNG decoding is most of the work), reported in frame order.
  struct Result {
    std::string error_file, error;  ///< bad input: the file and what is wrong
    FrameDiff d;                    ///< without its mask, once the picture is written
    int width = 0, height = 0;
    std::string picture_error;
  };
  std::vector<Result> results(pairs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  auto work = [&] {
    for (std::size_t k; !stop && (k = next++) < pairs.size();) {
      const auto& [name, pa, pb] = pairs[k];
      Result& r = results[k];
      std::vector<uint8_t> a, b;
      int wa = 0, ha = 0, wb = 0, hb = 0;
      std::string why;
      if (!readPng(pa, a, wa, ha, why)) {
        r.error_file = pa, r.error = "is not a PNG tourgen can read (" + why + ")";
      } else if (!readPng(pb, b, wb, hb, why)) {
        r.error_file = pb, r.error = "is not a PNG tourgen can read (" + why + ")";
      } else if (wa != wb || ha != hb) {
        r.error_file = pb, r.error = "is " + std::to_string(wb) + " x " + std::to_string(hb) + " pixels but " + pa + " is " +
                                     std::to_string(wa) + " x " + std::to_string(ha) +
                                     "; frames of different sizes cannot be compared";
      }
      if (!r.error.empty()) {
        stop = true;
        break;
      }
      r.d = diffImages(a.data(), b.data(), wa, ha, options);
      r.width = wa, r.height = ha;
      if (r.d.changed_px > 0 && !o.out.empty()) {
        const std::vector<uint8_t> picture = differenceImage(a.data(), r.d);
        if (!writePng(folder.file("diff_" + name), picture.data(), wa, ha, 3 * static_cast<std::size_t>(wa), why))
          r.picture_error = why;
      }
      r.d.mask = {};
      ++done;
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::vector<std::thread> workers;
    const unsigned n = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
    for (unsigned i = 1; i < n; ++i) workers.emplace_back(work);
    auto last_progress = t0;
    std::thread progress([&] {
      while (!o.quiet && pairs.size() > 50 && done < pairs.size() && !stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_progress).count() > 5) {
          last_progress = now;
          std::fprintf(stderr, "diff: %zu/%zu frames\n", done.load(), pairs.size());
        }
      }
    });
    work();
    for (std::thread& w : workers) w.join();
    stop = true;
    progress.join();
  }
  for (const Result& r : results)
    if (!r.error.empty()) {
      diag.error(r.error_file, 0, r.error);
      printError(diag, "");
      return kExitBadInput;
    }
  nlohmann::json frames = nlohmann::json::array();
  long failed = 0, changed_frames = 0, total_changed = 0;
  std::string html_rows;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& [name, pa, pb] = pairs[k];
    const FrameDiff& d = results[k].d;
    if (!results[k].picture_error.empty()) {
      diag.error(o.out, 0, "cannot write diff_" + name + " (" + results[k].picture_error + ")");
      printError(diag, "");
      return kExitBadInput;
    }
    const bool over = (d.changed_px > o.fail_pixels && d.changed_fraction > o.fail_fraction) || d.max_distance > o.hard_fail;
    failed += over;
    total_changed += d.changed_px;
    nlohmann::json f = {{"frame", name},
                        {"changed_pixels", d.changed_px},
                        {"changed_fraction", d.changed_fraction},
                        {"anti_aliased_pixels", d.anti_aliased_px},
                        {"pixels_over_absolute", d.over_absolute_px},
                        {"max_difference", d.max_distance},
                        {"psnr_db", std::isfinite(d.psnr_db) ? nlohmann::json(d.psnr_db) : nlohmann::json(nullptr)},
                        {"regions", d.regions.size()},
                        {"largest_regions", regionsJson(d, 20)},
                        {"within_limits", !over}};
    if (d.changed_px > 0) {
      ++changed_frames;
      if (!o.json && !o.quiet) {
        std::printf("%s: %ld pixels changed (%.4f %%), %zu region%s, largest %d x %d at (%d, %d), max difference %.3f, "
                    "PSNR %.1f dB%s\n",
                    name.c_str(), d.changed_px, 100.0 * d.changed_fraction, d.regions.size(), d.regions.size() == 1 ? "" : "s",
                    d.regions[0].x1 - d.regions[0].x0, d.regions[0].y1 - d.regions[0].y0, d.regions[0].x0,
                    d.regions[0].y0, d.max_distance, d.psnr_db, over ? "" : " (within the limits)");
      }
      if (!o.out.empty()) {
        const std::string diff_name = "diff_" + name;
        f["difference_image"] = diff_name;
        const std::string abs_a = fs::absolute(pa).string(), abs_b = fs::absolute(pb).string();
        html_rows += "<tr><td>" + xmlEscape(name) + "<br>" + std::to_string(d.changed_px) + " px</td><td><img src=\"file://" +
                     xmlEscape(abs_a) + "\"></td><td><img src=\"file://" + xmlEscape(abs_b) + "\"></td><td><img src=\"" +
                     xmlEscape(diff_name) + "\"></td></tr>\n";
      }
    }
    frames.push_back(f);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = {{"a", o.a},
                            {"b", o.b},
                            {"frames", pairs.size()},
                            {"changed_frames", changed_frames},
                            {"frames_over_limits", failed},
                            {"changed_pixels", total_changed},
                            {"limits",
                             {{"threshold", o.threshold},
                              {"fail_fraction", o.fail_fraction},
                              {"fail_pixels", o.fail_pixels},
                              {"hard_fail", o.hard_fail},
                              {"anti_aliasing_ignored", o.aa},
                              {"absolute_threshold", o.absolute}}},
                            {"seconds", seconds},
                            {"per_frame", frames}};
  if (!o.out.empty()) {
    std::string why;
    // The summary strip: the most changed frames (at most six), A | B | difference at half size.
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (results[k].d.changed_px > 0) order.push_back(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return results[x].d.changed_px > results[y].d.changed_px; });
    if (order.size() > 6) order.resize(6);
    std::string strip_html;
    if (!order.empty()) {
      const int w = results[order[0]].width, h = results[order[0]].height, hw = std::max(1, w / 2), hh = std::max(1, h / 2);
      std::vector<uint8_t> strip(3 * static_cast<std::size_t>(3 * hw) * hh * order.size(), 255);
      for (std::size_t row = 0; row < order.size(); ++row) {
        const auto& [name, pa, pb] = pairs[order[row]];
        std::vector<uint8_t> a, b;
        int wa = 0, ha = 0;
        if (!readPng(pa, a, wa, ha, why) || !readPng(pb, b, wa, ha, why)) continue;  // read once already
        const FrameDiff d = diffImages(a.data(), b.data(), wa, ha, options);
        const std::vector<uint8_t> diff_rgb = differenceImage(a.data(), d);
        const uint8_t* panels[3] = {a.data(), b.data(), diff_rgb.data()};
        for (int p = 0; p < 3; ++p)
          for (int y = 0; y < hh; ++y)
            for (int x = 0; x < hw; ++x)
              for (int c = 0; c < 3; ++c) {  // a 2 x 2 box's mean
                const auto at = [&](int dx, int dy) {
                  return panels[p][3 * (static_cast<std::size_t>(std::min(2 * y + dy, ha - 1)) * wa + std::min(2 * x + dx, wa - 1)) + c];
                };
                strip[3 * ((row * hh + y) * static_cast<std::size_t>(3 * hw) + p * hw + x) + c] =
                    static_cast<uint8_t>((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4);
              }
      }
      if (!writePng(folder.file("summary.png"), strip.data(), 3 * hw, hh * static_cast<int>(order.size()),
                    3 * static_cast<std::size_t>(3 * hw), why)) {
        diag.error(o.out, 0, "cannot write summary.png (" + why + ")");
        printError(diag, "");
        return kExitBadInput;
      }
      strip_html = "<h2>The most changed frames</h2>\n<p>A | B | difference, half size</p>\n<img src=\"summary.png\">\n";
      summary["summary_image"] = "summary.png";
      nlohmann::json most = nlohmann::json::array();
      for (std::size_t k : order) most.push_back(pairs[k][0]);
      summary["most_changed_frames"] = most;
    }
    const std::string html =
        "<!doctype html><meta charset=\"utf-8\"><title>tourgen diff</title>\n<h1>tourgen diff</h1>\n<p>A: " + xmlEscape(o.a) +
        "<br>B: " + xmlEscape(o.b) + "</p>\n<p>" + std::to_string(pairs.size()) + " frames, " + std::to_string(changed_frames) +
        " changed, " + std::to_string(failed) + " over the limits (threshold " + std::to_string(o.threshold) +
        ").</p>\n" + strip_html + "<h2>Every changed frame</h2>\n"
        "<table border=\"1\"><tr><th>frame</th><th>A</th><th>B</th><th>difference</th></tr>\n" + html_rows +
        "</table>\n";
    std::ofstream(folder.file("report.html")) << html;
    std::ofstream(folder.file("diff.json")) << jsonText(summary, 2) << "\n";
    if (!folder.commit(diag)) {
      printError(diag, "");
      return kExitBadInput;
    }
  }
  if (o.json) {
    std::printf("%s\n", jsonText(summary, 2).c_str());
  } else if (!o.quiet) {
    std::printf("%zu frame%s compared in %.2f s: %ld changed, %ld over the limits%s\n", pairs.size(),
                pairs.size() == 1 ? "" : "s", seconds, changed_frames, failed,
                o.out.empty() ? "" : (" (see " + o.out + "/report.html)").c_str());
  }
  return failed > 0 ? 1 : kExitOk;
}

}  // namespace

Run addDiffCommand(CLI::App& app) {
  auto opts = std::make_shared<DiffCommandOptions>();
  CLI::App* cmd = app.add_subcommand("diff", "Compare two frames or two frame folders: what changed, and where");
  cmd->add_option("A", opts->a, "A PNG file, or a folder of PNG frames")->required();
  cmd->add_option("B", opts->b, "The PNG file or frame folder to compare with A (frames matched by name)")->required();
  cmd->add_option("--out", opts->out, "Write a difference picture per changed frame, diff.json and report.html here");
  cmd->add_option("--threshold", opts->threshold,
                  "Colour difference (0..1, perceptual YIQ) over which a pixel counts as changed (default 0.1)")
      ->check(finiteIn(0.0, 1.0));
  cmd->add_option("--fail-fraction", opts->fail_fraction,
                  "A frame fails when more than this fraction of its pixels changed (default 0)")
      ->check(finiteIn(0.0, 1.0));
  cmd->add_option("--fail-pixels", opts->fail_pixels, "... and more than this many (default 0)")
      ->check(CLI::Range(0L, 1L << 40));
  cmd->add_option("--hard-fail", opts->hard_fail,
                  "A frame fails when any pixel differs by more than this (0..1), whatever the counts (default: never)")
      ->check(finiteIn(0.0, 1.0));
  cmd->add_option("--absolute", opts->absolute,
                  "Also count the pixels with a channel differing by more than this (0..1), as idiff -fail does "
                  "(diff.json's pixels_over_absolute; default 0.1)")
      ->check(finiteIn(0.0, 1.0));
  cmd->add_flag("--aa,!--no-aa", opts->aa, "Ignore anti-aliased edge pixels (the default) or count them");
  cmd->add_flag("--json", opts->json, "Print diff.json's content instead of the summary");
  cmd->add_flag("--quiet", opts->quiet, "Print nothing but errors; the exit status says it");
  cmd->footer("Exit status: 0 every frame within the limits, 1 some frame over them, 2 bad input.");
  return [opts] { return runDiff(*opts); };
}

}  // namespace tourgen::cli

// tourgen diff A B: compares two PNG frames, two folders of frames (matched by name), two
// MP4s or an MP4 and its frames (tourgen/imagediff/frame_pairs.h) with the perceptual
// comparison of tourgen/imagediff, prints what changed and where — and, with ID passes on
// both sides, which objects — and exits 0 (every frame within the limits), 1 (some frame
// is not) or 2 (bad input). With --out DIR: a difference picture per changed frame, the
// summary strip, diff.json and report.html.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "commands.h"
#include "model_args.h"
#include "tourgen/base/json_text.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/base/xml_text.h"
#include "tourgen/imagediff/frame_pairs.h"
#include "tourgen/imagediff/image_diff.h"
#include "tourgen/imagediff/object_ids.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen::cli {
namespace {

/// A picture into the output folder through a unique temporary renamed into place
/// (safe_write.h); same bytes as writePng.
bool writePngFile(const std::string& path, const uint8_t* rgb, int width, int height, std::size_t stride, std::string& why) {
  AtomicFile file;
  return file.open(path, why) && writePng(file.file(), path, rgb, width, height, stride, why) && file.commit(why);
}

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

nlohmann::json regionsJson(const FrameDiff& d, std::size_t max_regions) {
  nlohmann::json r = nlohmann::json::array();
  for (std::size_t k = 0; k < d.regions.size() && k < max_regions; ++k) {
    const DiffRegion& g = d.regions[k];
    r.push_back({{"x", g.x0}, {"y", g.y0}, {"width", g.x1 - g.x0}, {"height", g.y1 - g.y0}, {"pixels", g.pixels}});
  }
  return r;
}

/// "3,412"
std::string thousands(long v) {
  std::string s = std::to_string(v < 0 ? -v : v);
  for (int k = static_cast<int>(s.size()) - 3; k > 0; k -= 3) s.insert(static_cast<std::size_t>(k), ",");
  return v < 0 ? "-" + s : s;
}

/// A half-size row of the summary strip: A | B | difference, each a 2 x 2 box's mean.
std::vector<uint8_t> stripRow(const FramePair& p, const std::vector<uint8_t>& diff_rgb, int& hw, int& hh) {
  const int w = p.width, h = p.height;
  hw = std::max(1, w / 2), hh = std::max(1, h / 2);
  std::vector<uint8_t> row(3 * static_cast<std::size_t>(3 * hw) * hh, 255);
  const uint8_t* panels[3] = {p.a.data(), p.b.data(), diff_rgb.data()};
  for (int q = 0; q < 3; ++q)
    for (int y = 0; y < hh; ++y)
      for (int x = 0; x < hw; ++x)
        for (int c = 0; c < 3; ++c) {
          const auto at = [&](int dx, int dy) {
            return panels[q][3 * (static_cast<std::size_t>(std::min(2 * y + dy, h - 1)) * w + std::min(2 * x + dx, w - 1)) + c];
          };
          row[3 * (static_cast<std::size_t>(y) * (3 * hw) + q * hw + x) + c] =
              static_cast<uint8_t>((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4);
        }
  return row;
}

/// One frame's comparison, kept for the report (the pixels are not).
struct FrameResult {
  std::string name, file_a, file_b;  ///< files "" for a video's frame (then a_/b_ pictures in --out)
  FrameDiff d;                       ///< without its mask, its 20 largest regions
  std::size_t regions = 0;           ///< how many regions it had
  std::vector<std::pair<int, ChangeAttribution::Counts>> objects;  ///< attributed pixels, by entry
  std::string picture_error;
  bool pictures = false;  ///< a_<name> and b_<name> written (video frames)
};

/// An object's changed pixels across the sequence.
struct ObjectTally {
  long silhouette_px = 0, colour_px = 0, frames = 0;
  std::size_t first = 0, last = 0;
};

/// What one worker holds per pixel of a pair [bytes]: A and B (RGB, 3 + 3), the mask (1),
/// the regions' labels and their worst-case stack (4 + 4); the difference picture (3) with
/// --out; both sides' ID and edge images (4 x 2) with ID passes.
double diffBytesPerPixel(bool pictures, bool ids) { return 15.0 + (pictures ? 3 : 0) + (ids ? 8 : 0); }

constexpr long kMaxVideoPictures = 500;  ///< video frames whose A and B go into --out as PNGs

int runDiff(const DiffCommandOptions& o) {
  Diagnostics diag;
  auto badInput = [&](const FrameError& e) {
    diag.error(e.file, 0, e.message);
    printError(diag, "");
    return kExitBadInput;
  };
  FramePairs source;
  FrameError error;
  if (!source.open(o.a, o.b, error)) return badInput(error);
  // What a pair costs, from the first pair's headers before any pixel is decoded: the
  // workers are as many as the budget holds (at most four), later frames bounded by it.
  int first_w = 0, first_h = 0;
  if (!source.firstPairSize(first_w, first_h, error)) return badInput(error);
  const double pair_bytes = diffBytesPerPixel(!o.out.empty(), source.hasIds()) * first_w * first_h;
  const double budget_bytes = static_cast<double>(memoryBudgetBytes());
  const unsigned max_workers = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  const unsigned workers_n =
      pair_bytes > 0 ? static_cast<unsigned>(std::min<double>(max_workers, std::floor(budget_bytes / pair_bytes))) : max_workers;
  if (workers_n == 0) {
    std::string why;
    fitsMemoryBudget(pair_bytes, why);
    return badInput({source.count() == 1 ? o.b : o.a,
                     "holds frames of " + std::to_string(first_w) + " x " + std::to_string(first_h) +
                         " pixels: comparing one pair " + why + "; give tourgen more memory or compare smaller frames"});
  }
  source.limitFramePixels(static_cast<unsigned long long>(budget_bytes / (workers_n * diffBytesPerPixel(!o.out.empty(), source.hasIds()))),
                          "with frames of " + std::to_string(first_w) + " x " + std::to_string(first_h) + " pixels before it on " +
                              std::to_string(workers_n) + " worker" + (workers_n == 1 ? "" : "s") +
                              " needs more than the memory budget of " + describeBytes(budget_bytes) + " (--max-memory)");
  // The output folder after the estimate: a refused diff leaves nothing behind.
  OutputFolder folder;
  if (!o.out.empty() && !folder.begin(o.out, {o.a, o.b}, diag)) {
    printError(diag, "");
    return kExitBadInput;
  }
  DiffOptions options;
  options.threshold = o.threshold;
  options.detect_aa = o.aa;
  options.absolute_threshold = o.absolute;
  std::unique_ptr<ChangeAttribution> attribution;
  if (source.hasIds()) attribution = std::make_unique<ChangeAttribution>(source.objectsA(), source.objectsB());
  // Compared on up to four threads (decoding is most of the work), reported in frame order.
  std::deque<FrameResult> results;  // grows at the end: references to results stay valid
  struct StripEntry {
    long changed = 0;
    std::size_t index = 0;
    std::vector<uint8_t> row;
  };
  std::vector<StripEntry> strip;  // the six most changed frames so far
  int strip_hw = 0, strip_hh = 0;
  long video_pictures = 0;
  std::mutex m;
  std::atomic<std::size_t> done{0};
  std::atomic<bool> stop{false};
  FrameError first_error;
  auto work = [&] {
    FramePair p;
    FrameError e;
    while (!stop) {
      const FramePairs::Got got = source.next(p, e);
      if (got == FramePairs::Got::End) break;
      if (got == FramePairs::Got::Error) {
        std::lock_guard<std::mutex> lock(m);
        if (first_error.empty()) first_error = e;
        stop = true;
        break;
      }
      FrameResult* r;
      {
        std::lock_guard<std::mutex> lock(m);
        if (results.size() <= p.index) results.resize(p.index + 1);
        r = &results[p.index];
      }
      r->name = p.name, r->file_a = p.file_a, r->file_b = p.file_b;
      r->d = diffImages(p.a.data(), p.b.data(), p.width, p.height, options);
      if (attribution && r->d.changed_px > 0) {
        const std::vector<ChangeAttribution::Counts> counts = attribution->attribute(r->d, p.ids_a.data(), p.ids_b.data(), p.edges_a.data(), p.edges_b.data());
        for (std::size_t k = 0; k < counts.size(); ++k)
          if (counts[k].silhouette_px + counts[k].colour_px > 0) r->objects.push_back({static_cast<int>(k), counts[k]});
      }
      if (r->d.changed_px > 0 && !o.out.empty()) {
        std::string why;
        const std::vector<uint8_t> picture = differenceImage(p.a.data(), r->d);
        const std::size_t stride = 3 * static_cast<std::size_t>(p.width);
        if (!writePngFile(folder.file("diff_" + p.name), picture.data(), p.width, p.height, stride, why)) r->picture_error = why;
        bool pictures = false;
        {
          std::lock_guard<std::mutex> lock(m);
          pictures = (p.file_a.empty() || p.file_b.empty()) && video_pictures < kMaxVideoPictures;
          video_pictures += pictures;
        }
        if (pictures && r->picture_error.empty()) {
          r->pictures = writePngFile(folder.file("a_" + p.name), p.a.data(), p.width, p.height, stride, why) &&
                        writePngFile(folder.file("b_" + p.name), p.b.data(), p.width, p.height, stride, why);
          if (!r->pictures) r->picture_error = why;
        }
        bool wanted;
        {
          std::lock_guard<std::mutex> lock(m);
          wanted = strip.size() < 6 || r->d.changed_px > strip.back().changed;
        }
        if (wanted) {
          int hw = 0, hh = 0;
          std::vector<uint8_t> row = stripRow(p, picture, hw, hh);
          std::lock_guard<std::mutex> lock(m);
          strip_hw = hw, strip_hh = hh;
          strip.push_back({r->d.changed_px, p.index, std::move(row)});
          std::stable_sort(strip.begin(), strip.end(), [](const StripEntry& x, const StripEntry& y) {
            return x.changed != y.changed ? x.changed > y.changed : x.index < y.index;
          });
          if (strip.size() > 6) strip.pop_back();
        }
      }
      r->d.mask = {};
      r->regions = r->d.regions.size();
      if (r->d.regions.size() > 20) r->d.regions.resize(20);  // a long sequence keeps little per frame
      ++done;
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::vector<std::thread> workers;
    for (unsigned i = 1; i < workers_n; ++i) workers.emplace_back(work);
    auto last_progress = t0;
    const long known = source.count();
    std::atomic<bool> finished{false};
    std::thread progress([&] {
      while (!o.quiet && !finished && (known < 0 || known > 50)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_progress).count() > 5) {
          last_progress = now;
          if (known >= 0) std::fprintf(stderr, "diff: %zu/%ld frames\n", done.load(), known);
          else std::fprintf(stderr, "diff: %zu frames\n", done.load());
        }
      }
    });
    work();
    for (std::thread& w : workers) w.join();
    finished = true;
    progress.join();
  }
  if (!first_error.empty()) return badInput(first_error);
  nlohmann::json frames = nlohmann::json::array();
  long failed = 0, changed_frames = 0, total_changed = 0, printed = 0;
  std::string html_rows;
  const std::vector<ChangeAttribution::Entry> no_entries;
  const std::vector<ChangeAttribution::Entry>& entries = attribution ? attribution->entries() : no_entries;
  std::vector<ObjectTally> tally(entries.size());
  for (std::size_t k = 0; k < results.size(); ++k) {
    const FrameResult& r = results[k];
    const FrameDiff& d = r.d;
    if (!r.picture_error.empty()) return badInput({o.out, "cannot write the pictures of " + r.name + " (" + r.picture_error + ")"});
    const bool over = (d.changed_px > o.fail_pixels && d.changed_fraction > o.fail_fraction) || d.max_distance > o.hard_fail;
    failed += over;
    total_changed += d.changed_px;
    nlohmann::json f = {{"frame", r.name},
                        {"changed_pixels", d.changed_px},
                        {"changed_fraction", d.changed_fraction},
                        {"anti_aliased_pixels", d.anti_aliased_px},
                        {"pixels_over_absolute", d.over_absolute_px},
                        {"max_difference", d.max_distance},
                        {"psnr_db", std::isfinite(d.psnr_db) ? nlohmann::json(d.psnr_db) : nlohmann::json(nullptr)},
                        {"regions", r.regions},
                        {"largest_regions", regionsJson(d, 20)},
                        {"within_limits", !over}};
    std::string frame_objects;
    if (attribution) {
      nlohmann::json objs = nlohmann::json::array();
      for (const auto& [e, c] : r.objects) {
        ObjectTally& t = tally[static_cast<std::size_t>(e)];
        if (t.frames++ == 0) t.first = k;
        t.last = k, t.silhouette_px += c.silhouette_px, t.colour_px += c.colour_px;
        objs.push_back({{"object", entries[static_cast<std::size_t>(e)].key},
                        {"silhouette_pixels", c.silhouette_px},
                        {"colour_pixels", c.colour_px}});
        frame_objects += (frame_objects.empty() ? "" : ", ") + entries[static_cast<std::size_t>(e)].key + " " +
                         thousands(c.silhouette_px + c.colour_px) + " px";
      }
      f["objects"] = objs;
    }
    if (d.changed_px > 0) {
      ++changed_frames;
      if (!o.json && !o.quiet && printed++ < 20) {
        std::printf("%s: %ld pixels changed (%.4f %%), %zu region%s, largest %d x %d at (%d, %d), max difference %.3f, "
                    "PSNR %.1f dB%s%s%s\n",
                    r.name.c_str(), d.changed_px, 100.0 * d.changed_fraction, r.regions, r.regions == 1 ? "" : "s",
                    d.regions[0].x1 - d.regions[0].x0, d.regions[0].y1 - d.regions[0].y0, d.regions[0].x0,
                    d.regions[0].y0, d.max_distance, d.psnr_db, over ? "" : " (within the limits)",
                    frame_objects.empty() ? "" : "; ", frame_objects.c_str());
      }
      if (!o.out.empty()) {
        const std::string diff_name = "diff_" + r.name;
        f["difference_image"] = diff_name;
        auto picture = [&](const std::string& file, const std::string& own) {
          if (!file.empty()) return "<img src=\"file://" + xmlEscape(fs::absolute(file).string()) + "\">";
          return r.pictures ? "<img src=\"" + xmlEscape(own) + "\">" : std::string("(not kept)");
        };
        html_rows += "<tr><td>" + xmlEscape(r.name) + "<br>" + thousands(d.changed_px) + " px" +
                     (frame_objects.empty() ? "" : "<br>" + xmlEscape(frame_objects)) + "</td><td>" +
                     picture(r.file_a, "a_" + r.name) + "</td><td>" + picture(r.file_b, "b_" + r.name) +
                     "</td><td><img src=\"" + xmlEscape(diff_name) + "\"></td></tr>\n";
      }
    }
    frames.push_back(f);
  }
  if (!o.json && !o.quiet && printed > 20) std::printf("… and %ld more changed frames (see diff.json)\n", printed - 20);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = {{"a", o.a},
                            {"b", o.b},
                            {"frames", results.size()},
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
  // The objects: those with changed pixels (most first), then the model's changes.
  std::string objects_text, objects_html;
  if (attribution) {
    std::vector<std::size_t> order;
    for (std::size_t e = 0; e < entries.size(); ++e)
      if (tally[e].frames > 0) order.push_back(e);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return tally[x].silhouette_px + tally[x].colour_px > tally[y].silhouette_px + tally[y].colour_px;
    });
    nlohmann::json list = nlohmann::json::array(), appeared = nlohmann::json::array(), gone = nlohmann::json::array();
    for (std::size_t e : order) {
      const ObjectTally& t = tally[e];
      const ChangeAttribution::Entry& x = entries[e];
      const std::string how = t.colour_px == 0 ? "silhouette moved" : t.silhouette_px == 0 ? "colour changed only"
                                                                                          : "silhouette moved and colour changed";
      const std::string model = modelChangeText(x.change, x.moved_by_m);
      const std::string range = results[t.first].name + (t.last != t.first ? " … " + results[t.last].name : "");
      list.push_back({{"object", x.key},
                      {"name", x.name},
                      {"changed_pixels", t.silhouette_px + t.colour_px},
                      {"silhouette_pixels", t.silhouette_px},
                      {"colour_pixels", t.colour_px},
                      {"frames", t.frames},
                      {"first_frame", results[t.first].name},
                      {"last_frame", results[t.last].name},
                      {"in_image", how},
                      {"in_model", model}});
      const std::string line = x.key + ": " + thousands(t.silhouette_px + t.colour_px) + " px in " +
                               std::to_string(t.frames) + " frame" + (t.frames == 1 ? "" : "s") + " (" + range + "); " +
                               how + "; model: " + model;
      objects_text += "  " + line + "\n";
      objects_html += "<li>" + xmlEscape(line) + "</li>\n";
    }
    std::string model_text;
    for (std::size_t e = 0; e < entries.size(); ++e) {
      const ChangeAttribution::Entry& x = entries[e];
      if (x.change & kModelAppeared) appeared.push_back(x.key);
      if (x.change & kModelGone) gone.push_back(x.key);
      if (x.change != kModelSame && tally[e].frames == 0)
        model_text += "  " + x.key + ": " + modelChangeText(x.change, x.moved_by_m) + ", never in view\n";
    }
    summary["objects"] = {{"changed", list}, {"appeared", appeared}, {"gone", gone}};
    auto names = [](const nlohmann::json& l) {
      std::string s;
      for (const auto& k : l) s += (s.empty() ? "" : ", ") + k.get<std::string>();
      return s.empty() ? std::string("none") : s;
    };
    objects_text = (order.empty() ? std::string("no object changed in the frames\n") : "objects that changed in the frames:\n" + objects_text) +
                   "appeared: " + names(appeared) + "; gone: " + names(gone) + "\n" +
                   (model_text.empty() ? "" : "changed in the model but never in view:\n" + model_text);
    objects_html = "<h2>Objects that changed</h2>\n" + (order.empty() ? std::string("<p>none in the frames</p>\n") : "<ul>\n" + objects_html + "</ul>\n") +
                   "<p>appeared: " + xmlEscape(names(appeared)) + "; gone: " + xmlEscape(names(gone)) + "</p>\n";
  } else if (!source.idNote().empty()) {
    summary["objects"] = {{"note", source.idNote()}};
    objects_text = "(" + source.idNote() + ")\n";
  }
  if (!o.out.empty()) {
    std::string why, strip_html;
    if (!strip.empty()) {
      const std::size_t row_bytes = 3 * static_cast<std::size_t>(3 * strip_hw) * strip_hh;
      std::vector<uint8_t> picture;
      nlohmann::json most = nlohmann::json::array();
      for (const StripEntry& e : strip) {
        if (e.row.size() != row_bytes) continue;  // frames of one sequence share one size
        picture.insert(picture.end(), e.row.begin(), e.row.end());
        most.push_back(results[e.index].name);
      }
      if (!writePngFile(folder.file("summary.png"), picture.data(), 3 * strip_hw, static_cast<int>(most.size()) * strip_hh,
                    3 * static_cast<std::size_t>(3 * strip_hw), why))
        return badInput({o.out, "cannot write summary.png (" + why + ")"});
      strip_html = "<h2>The most changed frames</h2>\n<p>A | B | difference, half size</p>\n<img src=\"summary.png\">\n";
      summary["summary_image"] = "summary.png";
      summary["most_changed_frames"] = most;
    }
    const std::string html =
        "<!doctype html><meta charset=\"utf-8\"><title>tourgen diff</title>\n<h1>tourgen diff</h1>\n<p>A: " + xmlEscape(o.a) +
        "<br>B: " + xmlEscape(o.b) + "</p>\n<p>" + std::to_string(results.size()) + " frames, " +
        std::to_string(changed_frames) + " changed, " + std::to_string(failed) + " over the limits (threshold " +
        std::to_string(o.threshold) + ").</p>\n" + objects_html + strip_html + "<h2>Every changed frame</h2>\n" +
        (video_pictures >= kMaxVideoPictures ? "<p>(A and B are kept for the first " + std::to_string(kMaxVideoPictures) +
                                                   " changed video frames)</p>\n"
                                             : std::string()) +
        "<table border=\"1\"><tr><th>frame</th><th>A</th><th>B</th><th>difference</th></tr>\n" + html_rows + "</table>\n";
    Diagnostics out_diag;
    if (!writeFileAtomically(folder.file("report.html"), html, why) ||
        !writeFileAtomically(folder.file("diff.json"), jsonText(summary, 2) + "\n", why))
      return badInput({o.out, why});
    if (!folder.commit(out_diag)) {
      printError(out_diag, "");
      return kExitBadInput;
    }
    for (const Diagnostic& d : out_diag.warnings()) std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
  }
  if (o.json) {
    std::printf("%s\n", jsonText(summary, 2).c_str());
  } else if (!o.quiet) {
    std::printf("%s%zu frame%s compared in %.2f s: %ld changed, %ld over the limits%s\n", objects_text.c_str(),
                results.size(), results.size() == 1 ? "" : "s", seconds, changed_frames, failed,
                o.out.empty() ? "" : (" (see " + o.out + "/report.html)").c_str());
  }
  return failed > 0 ? 1 : kExitOk;
}

}  // namespace

Run addDiffCommand(CLI::App& app) {
  auto opts = std::make_shared<DiffCommandOptions>();
  CLI::App* cmd = app.add_subcommand("diff", "Compare two frames or two frame folders: what changed, and where");
  cmd->add_option("A", opts->a, "A PNG file, a folder of PNG frames, or an MP4")->required();
  cmd->add_option("B", opts->b,
                  "The PNG file, frame folder or MP4 to compare with A (frames matched by name; a video's frame k is "
                  "frame_%06d.png of k)")
      ->required();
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
  cmd->footer(
      "With ID passes beside both sequences (render --ids: frame_%06d.ids.png and objects.json), the changed\n"
      "pixels are attributed to the objects they show, and objects that moved, changed, appeared or went\n"
      "are named.\n\n"
      "Exit status: 0 every frame within the limits, 1 some frame over them, 2 bad input.\n\n"
      "Examples:\n"
      "  tourgen diff old/frames new/frames --out diff-report\n"
      "  tourgen diff old/tour.mp4 new/tour.mp4 --fail-fraction 0.001");
  return [opts] { return runDiff(*opts); };
}

}  // namespace tourgen::cli

// Two sequences of frames compared: see folder_diff.h.
#include "tourgen/imagediff/folder_diff.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>

#include "tourgen/base/json_text.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/output_folder.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/base/xml_text.h"
#include "tourgen/imagediff/frame_pairs.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// A picture into the output folder through a unique temporary renamed into place
/// (safe_write.h); same bytes as writePng.
bool writePngFile(const std::string& path, const uint8_t* rgb, int width, int height, std::size_t stride, std::string& why) {
  AtomicFile file;
  return file.open(path, why) && writePng(file.file(), path, rgb, width, height, stride, why) && file.commit(why);
}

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

/// An object's changed pixels across the sequence.
struct ObjectTally {
  long silhouette_px = 0, colour_px = 0, frames = 0;
  std::size_t first = 0, last = 0;
};

/// What one worker holds per pixel of a pair [bytes]: A and B (RGB, 3 + 3), the mask (1),
/// the regions' labels and their worst-case stack (4 + 4); the difference picture (3) with
/// an output folder; both sides' ID and edge images (4 x 2) with ID passes.
double diffBytesPerPixel(bool pictures, bool ids) { return 15.0 + (pictures ? 3 : 0) + (ids ? 8 : 0); }

constexpr long kMaxVideoPictures = 500;  ///< video frames whose A and B go into the folder as PNGs

/// The workers the memory budget holds for one pair (at most four), from the first pair's
/// headers before any pixel is decoded; later frames are bounded by it. False with `error`.
bool planWorkers(FramePairs& source, const std::string& a, const std::string& b, bool pictures, unsigned& workers_n,
                 FrameError& error) {
  int first_w = 0, first_h = 0;
  if (!source.firstPairSize(first_w, first_h, error)) return false;
  const double pair_bytes = diffBytesPerPixel(pictures, source.hasIds()) * first_w * first_h;
  const double budget_bytes = static_cast<double>(memoryBudgetBytes());
  const unsigned max_workers = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  workers_n =
      pair_bytes > 0 ? static_cast<unsigned>(std::min<double>(max_workers, std::floor(budget_bytes / pair_bytes))) : max_workers;
  if (workers_n == 0) {
    std::string why;
    fitsMemoryBudget(pair_bytes, why);
    error = {source.count() == 1 ? b : a, "holds frames of " + std::to_string(first_w) + " x " + std::to_string(first_h) +
                                              " pixels: comparing one pair " + why +
                                              "; give tourgen more memory or compare smaller frames"};
    return false;
  }
  source.limitFramePixels(static_cast<unsigned long long>(budget_bytes / (workers_n * diffBytesPerPixel(pictures, source.hasIds()))),
                          "with frames of " + std::to_string(first_w) + " x " + std::to_string(first_h) + " pixels before it on " +
                              std::to_string(workers_n) + " worker" + (workers_n == 1 ? "" : "s") +
                              " needs more than the memory budget of " + describeBytes(budget_bytes) + " (--max-memory)");
  return true;
}

/// The comparison of every pair on `workers` threads (decoding is most of the work),
/// reported in frame order; the pictures of changed frames into the output folder.
struct Comparison {
  FramePairs& source;
  const FolderDiffOptions& o;
  OutputFolder& folder;
  const ChangeAttribution* attribution = nullptr;

  std::deque<ComparedFrame> results;  // grows at the end: references to results stay valid
  std::deque<std::string> picture_errors;   // by frame, "" when none; a deque for the same reason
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

  Comparison(FramePairs& s, const FolderDiffOptions& options, OutputFolder& f) : source(s), o(options), folder(f) {}

  void run(unsigned workers_n) {
    std::vector<std::thread> workers;
    for (unsigned i = 1; i < workers_n; ++i) workers.emplace_back([this] { work(); });
    work();
    for (std::thread& w : workers) w.join();
  }

  void work() {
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
      ComparedFrame* r;
      std::string* picture_error;
      {
        std::lock_guard<std::mutex> lock(m);
        if (results.size() <= p.index) results.resize(p.index + 1), picture_errors.resize(p.index + 1);
        r = &results[p.index], picture_error = &picture_errors[p.index];
      }
      compare(p, *r, *picture_error);
      const std::size_t n = ++done;
      if (o.progress) {
        std::lock_guard<std::mutex> lock(m);
        o.progress(n, source.count());
      }
    }
  }

  void compare(const FramePair& p, ComparedFrame& r, std::string& picture_error) {
    r.name = p.name, r.file_a = p.file_a, r.file_b = p.file_b;
    r.d = diffImages(p.a.data(), p.b.data(), p.width, p.height, o.diff);
    if (attribution && r.d.changed_px > 0) {
      const std::vector<ChangeAttribution::Counts> counts =
          attribution->attribute(r.d, p.ids_a.data(), p.ids_b.data(), p.edges_a.data(), p.edges_b.data());
      for (std::size_t k = 0; k < counts.size(); ++k)
        if (counts[k].silhouette_px + counts[k].colour_px > 0) r.objects.push_back({static_cast<int>(k), counts[k]});
    }
    if (r.d.changed_px > 0 && !o.out.empty()) writePictures(p, r, picture_error);
    r.d.mask = {};
    r.regions = r.d.regions.size();
    if (r.d.regions.size() > 20) r.d.regions.resize(20);  // a long sequence keeps little per frame
  }

  /// The difference picture, a video's A and B, and the frame's row of the strip if it is
  /// among the six most changed so far.
  void writePictures(const FramePair& p, ComparedFrame& r, std::string& picture_error) {
    std::string why;
    const std::vector<uint8_t> picture = differenceImage(p.a.data(), r.d);
    const std::size_t stride = 3 * static_cast<std::size_t>(p.width);
    if (!writePngFile(folder.file("diff_" + p.name), picture.data(), p.width, p.height, stride, why)) picture_error = why;
    bool pictures = false;
    {
      std::lock_guard<std::mutex> lock(m);
      pictures = (p.file_a.empty() || p.file_b.empty()) && video_pictures < kMaxVideoPictures;
      video_pictures += pictures;
    }
    if (pictures && picture_error.empty()) {
      r.pictures = writePngFile(folder.file("a_" + p.name), p.a.data(), p.width, p.height, stride, why) &&
                   writePngFile(folder.file("b_" + p.name), p.b.data(), p.width, p.height, stride, why);
      if (!r.pictures) picture_error = why;
    }
    bool wanted;
    {
      std::lock_guard<std::mutex> lock(m);
      wanted = strip.size() < 6 || r.d.changed_px > strip.back().changed;
    }
    if (!wanted) return;
    int hw = 0, hh = 0;
    std::vector<uint8_t> row = stripRow(p, picture, hw, hh);
    std::lock_guard<std::mutex> lock(m);
    strip_hw = hw, strip_hh = hh;
    strip.push_back({r.d.changed_px, p.index, std::move(row)});
    std::stable_sort(strip.begin(), strip.end(), [](const StripEntry& x, const StripEntry& y) {
      return x.changed != y.changed ? x.changed > y.changed : x.index < y.index;
    });
    if (strip.size() > 6) strip.pop_back();
  }
};

/// The per-frame report: diff.json's per_frame, report.html's rows, each object's tally.
struct FrameReport {
  nlohmann::json frames = nlohmann::json::array();
  long total_changed = 0;
  std::string html_rows;
  std::vector<ObjectTally> tally;
};

nlohmann::json frameJson(const ComparedFrame& r) {
  const FrameDiff& d = r.d;
  return {{"frame", r.name},
          {"changed_pixels", d.changed_px},
          {"changed_fraction", d.changed_fraction},
          {"anti_aliased_pixels", d.anti_aliased_px},
          {"pixels_over_absolute", d.over_absolute_px},
          {"max_difference", d.max_distance},
          {"psnr_db", std::isfinite(d.psnr_db) ? nlohmann::json(d.psnr_db) : nlohmann::json(nullptr)},
          {"regions", r.regions},
          {"largest_regions", regionsJson(d, 20)},
          {"within_limits", !r.over_limits}};
}

std::string htmlRow(const ComparedFrame& r) {
  auto picture = [&](const std::string& file, const std::string& own) {
    if (!file.empty()) return "<img src=\"file://" + xmlEscape(fs::absolute(file).string()) + "\">";
    return r.pictures ? "<img src=\"" + xmlEscape(own) + "\">" : std::string("(not kept)");
  };
  return "<tr><td>" + xmlEscape(r.name) + "<br>" + thousands(r.d.changed_px) + " px" +
         (r.objects_text.empty() ? "" : "<br>" + xmlEscape(r.objects_text)) + "</td><td>" + picture(r.file_a, "a_" + r.name) +
         "</td><td>" + picture(r.file_b, "b_" + r.name) + "</td><td><img src=\"" + xmlEscape("diff_" + r.name) +
         "\"></td></tr>\n";
}

/// Each frame against the limits, its objects tallied. False with `error` at the first
/// frame whose pictures could not be written (result.frames then holds those before it).
bool reportFrames(const FolderDiffOptions& o, Comparison& c, FolderDiff& result, FrameReport& rep, FrameError& error) {
  const std::vector<ChangeAttribution::Entry> no_entries;
  const std::vector<ChangeAttribution::Entry>& entries = c.attribution ? c.attribution->entries() : no_entries;
  rep.tally.assign(entries.size(), {});
  const FrameDiffLimits& lim = o.limits;
  for (std::size_t k = 0; k < c.results.size(); ++k) {
    ComparedFrame& r = c.results[k];
    const FrameDiff& d = r.d;
    if (!c.picture_errors[k].empty()) {
      error = {o.out, "cannot write the pictures of " + r.name + " (" + c.picture_errors[k] + ")"};
      return false;
    }
    r.over_limits = (d.changed_px > lim.fail_pixels && d.changed_fraction > lim.fail_fraction) || d.max_distance > lim.hard_fail;
    result.frames_over_limits += r.over_limits;
    rep.total_changed += d.changed_px;
    nlohmann::json f = frameJson(r);
    if (c.attribution) {
      nlohmann::json objs = nlohmann::json::array();
      for (const auto& [e, n] : r.objects) {
        ObjectTally& t = rep.tally[static_cast<std::size_t>(e)];
        if (t.frames++ == 0) t.first = k;
        t.last = k, t.silhouette_px += n.silhouette_px, t.colour_px += n.colour_px;
        const std::string& key = entries[static_cast<std::size_t>(e)].key;
        objs.push_back({{"object", key}, {"silhouette_pixels", n.silhouette_px}, {"colour_pixels", n.colour_px}});
        r.objects_text += (r.objects_text.empty() ? "" : ", ") + key + " " + thousands(n.silhouette_px + n.colour_px) + " px";
      }
      f["objects"] = objs;
    }
    if (d.changed_px > 0) {
      ++result.changed_frames;
      if (!o.out.empty()) {
        f["difference_image"] = "diff_" + r.name;
        rep.html_rows += htmlRow(r);
      }
    }
    rep.frames.push_back(f);
    result.frames.push_back(r);
  }
  return true;
}

/// The objects: those with changed pixels (most first), then the model's changes; into
/// `result` and diff.json's "objects", and report.html's section.
void reportObjects(const std::deque<ComparedFrame>& frames, const ChangeAttribution& attribution,
                   const std::vector<ObjectTally>& tally, FolderDiff& result, std::string& objects_html) {
  const std::vector<ChangeAttribution::Entry>& entries = attribution.entries();
  std::vector<std::size_t> order;
  for (std::size_t e = 0; e < entries.size(); ++e)
    if (tally[e].frames > 0) order.push_back(e);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return tally[x].silhouette_px + tally[x].colour_px > tally[y].silhouette_px + tally[y].colour_px;
  });
  nlohmann::json list = nlohmann::json::array(), appeared = nlohmann::json::array(), gone = nlohmann::json::array();
  std::string items_html;
  for (std::size_t e : order) {
    const ObjectTally& t = tally[e];
    const ChangeAttribution::Entry& x = entries[e];
    const std::string how = t.colour_px == 0     ? "silhouette moved"
                            : t.silhouette_px == 0 ? "colour changed only"
                                                   : "silhouette moved and colour changed";
    const std::string model = modelChangeText(x.change, x.moved_by_m);
    const std::string range = frames[t.first].name + (t.last != t.first ? " … " + frames[t.last].name : "");
    list.push_back({{"object", x.key},
                    {"name", x.name},
                    {"changed_pixels", t.silhouette_px + t.colour_px},
                    {"silhouette_pixels", t.silhouette_px},
                    {"colour_pixels", t.colour_px},
                    {"frames", t.frames},
                    {"first_frame", frames[t.first].name},
                    {"last_frame", frames[t.last].name},
                    {"in_image", how},
                    {"in_model", model}});
    const std::string line = x.key + ": " + thousands(t.silhouette_px + t.colour_px) + " px in " + std::to_string(t.frames) +
                             " frame" + (t.frames == 1 ? "" : "s") + " (" + range + "); " + how + "; model: " + model;
    result.changed_objects.push_back(line);
    items_html += "<li>" + xmlEscape(line) + "</li>\n";
  }
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const ChangeAttribution::Entry& x = entries[e];
    if (x.change & kModelAppeared) appeared.push_back(x.key);
    if (x.change & kModelGone) gone.push_back(x.key);
    if (x.change != kModelSame && tally[e].frames == 0)
      result.never_in_view.push_back(x.key + ": " + modelChangeText(x.change, x.moved_by_m) + ", never in view");
  }
  result.summary["objects"] = {{"changed", list}, {"appeared", appeared}, {"gone", gone}};
  auto names = [](const nlohmann::json& l) {
    std::string s;
    for (const auto& k : l) s += (s.empty() ? "" : ", ") + k.get<std::string>();
    return s.empty() ? std::string("none") : s;
  };
  result.appeared = names(appeared), result.gone = names(gone);
  objects_html = "<h2>Objects that changed</h2>\n" +
                 (order.empty() ? std::string("<p>none in the frames</p>\n") : "<ul>\n" + items_html + "</ul>\n") +
                 "<p>appeared: " + xmlEscape(result.appeared) + "; gone: " + xmlEscape(result.gone) + "</p>\n";
}

/// summary.png, report.html and diff.json into the folder, then the folder committed.
/// False with one error in `diag`.
bool writeOutput(const std::string& a, const std::string& b, const FolderDiffOptions& o, Comparison& c,
                 const FrameReport& rep, const std::string& objects_html, FolderDiff& result, Diagnostics& diag) {
  std::string why, strip_html;
  OutputFolder& folder = c.folder;
  if (!c.strip.empty()) {
    const std::size_t row_bytes = 3 * static_cast<std::size_t>(3 * c.strip_hw) * c.strip_hh;
    std::vector<uint8_t> picture;
    nlohmann::json most = nlohmann::json::array();
    for (const Comparison::StripEntry& e : c.strip) {
      if (e.row.size() != row_bytes) continue;  // frames of one sequence share one size
      picture.insert(picture.end(), e.row.begin(), e.row.end());
      most.push_back(c.results[e.index].name);
    }
    if (!writePngFile(folder.file("summary.png"), picture.data(), 3 * c.strip_hw, static_cast<int>(most.size()) * c.strip_hh,
                      3 * static_cast<std::size_t>(3 * c.strip_hw), why)) {
      diag.error(o.out, 0, "cannot write summary.png (" + why + ")");
      return false;
    }
    strip_html = "<h2>The most changed frames</h2>\n<p>A | B | difference, half size</p>\n<img src=\"summary.png\">\n";
    result.summary["summary_image"] = "summary.png";
    result.summary["most_changed_frames"] = most;
  }
  const std::string html =
      "<!doctype html><meta charset=\"utf-8\"><title>tourgen diff</title>\n<h1>tourgen diff</h1>\n<p>A: " + xmlEscape(a) +
      "<br>B: " + xmlEscape(b) + "</p>\n<p>" + std::to_string(c.results.size()) + " frames, " +
      std::to_string(result.changed_frames) + " changed, " + std::to_string(result.frames_over_limits) +
      " over the limits (threshold " + std::to_string(o.diff.threshold) + ").</p>\n" + objects_html + strip_html +
      "<h2>Every changed frame</h2>\n" +
      (c.video_pictures >= kMaxVideoPictures
           ? "<p>(A and B are kept for the first " + std::to_string(kMaxVideoPictures) + " changed video frames)</p>\n"
           : std::string()) +
      "<table border=\"1\"><tr><th>frame</th><th>A</th><th>B</th><th>difference</th></tr>\n" + rep.html_rows + "</table>\n";
  if (!writeFileAtomically(folder.file("report.html"), html, why) ||
      !writeFileAtomically(folder.file("diff.json"), jsonText(result.summary, 2) + "\n", why)) {
    diag.error(o.out, 0, why);
    return false;
  }
  Diagnostics out_diag;
  if (!folder.commit(out_diag)) {
    const Diagnostic* e = out_diag.firstError();
    diag.error(e ? e->file : "", e ? e->line : 0, e ? e->message : "");
    return false;
  }
  result.output_warnings = out_diag.warnings();
  return true;
}

}  // namespace

bool diffFrames(const std::string& a, const std::string& b, const FolderDiffOptions& o, FolderDiff& result, Diagnostics& diag) {
  result = FolderDiff{};
  auto badInput = [&](const FrameError& e) {
    diag.error(e.file, 0, e.message);
    return false;
  };
  FramePairs source;
  FrameError error;
  unsigned workers_n = 0;
  if (!source.open(a, b, error) || !planWorkers(source, a, b, !o.out.empty(), workers_n, error)) return badInput(error);
  // The output folder after the estimate: a refused diff leaves nothing behind.
  OutputFolder folder;
  if (!o.out.empty() && !folder.begin(o.out, {a, b}, diag)) return false;
  std::unique_ptr<ChangeAttribution> attribution;
  if (source.hasIds()) attribution = std::make_unique<ChangeAttribution>(source.objectsA(), source.objectsB());
  Comparison c(source, o, folder);
  c.attribution = attribution.get();
  const auto t0 = std::chrono::steady_clock::now();
  c.run(workers_n);
  if (!c.first_error.empty()) return badInput(c.first_error);
  FrameReport rep;
  if (!reportFrames(o, c, result, rep, error)) return badInput(error);
  result.reported = true;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.summary = {{"a", a},
                    {"b", b},
                    {"frames", c.results.size()},
                    {"changed_frames", result.changed_frames},
                    {"frames_over_limits", result.frames_over_limits},
                    {"changed_pixels", rep.total_changed},
                    {"limits",
                     {{"threshold", o.diff.threshold},
                      {"fail_fraction", o.limits.fail_fraction},
                      {"fail_pixels", o.limits.fail_pixels},
                      {"hard_fail", o.limits.hard_fail},
                      {"anti_aliasing_ignored", o.diff.detect_aa},
                      {"absolute_threshold", o.diff.absolute_threshold}}},
                    {"seconds", result.seconds},
                    {"per_frame", rep.frames}};
  std::string objects_html;
  result.has_ids = attribution != nullptr;
  if (attribution) {
    reportObjects(c.results, *attribution, rep.tally, result, objects_html);
  } else if (!source.idNote().empty()) {
    result.summary["objects"] = {{"note", source.idNote()}};
    result.id_note = source.idNote();
  }
  return o.out.empty() || writeOutput(a, b, o, c, rep, objects_html, result, diag);
}

}  // namespace tourgen

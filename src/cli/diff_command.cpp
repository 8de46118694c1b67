// tourgen diff A B: compares two PNG frames, two folders of frames (matched by name), two
// MP4s or an MP4 and its frames (tourgen/imagediff/folder_diff.h), prints what changed and
// where — and, with ID passes on both sides, which objects — and exits 0 (every frame
// within the limits), 1 (some frame is not) or 2 (bad input). With --out DIR: a difference
// picture per changed frame, the summary strip, diff.json and report.html.
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "model_args.h"
#include "tourgen/base/json_text.h"
#include "tourgen/imagediff/folder_diff.h"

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

/// The first 20 changed frames, a line each, and how many more there were.
void printFrames(const FolderDiff& r) {
  long printed = 0;
  for (const ComparedFrame& f : r.frames) {
    const FrameDiff& d = f.d;
    if (d.changed_px == 0 || printed++ >= 20) continue;
    std::printf("%s: %ld pixels changed (%.4f %%), %zu region%s, largest %d x %d at (%d, %d), max difference %.3f, "
                "PSNR %.1f dB%s%s%s\n",
                f.name.c_str(), d.changed_px, 100.0 * d.changed_fraction, f.regions, f.regions == 1 ? "" : "s",
                d.regions[0].x1 - d.regions[0].x0, d.regions[0].y1 - d.regions[0].y0, d.regions[0].x0, d.regions[0].y0,
                d.max_distance, d.psnr_db, f.over_limits ? "" : " (within the limits)", f.objects_text.empty() ? "" : "; ",
                f.objects_text.c_str());
  }
  if (r.reported && printed > 20) std::printf("… and %ld more changed frames (see diff.json)\n", printed - 20);
}

/// The objects' lines of the summary (with ID passes on both sides), or the note on why
/// there are none.
std::string objectsText(const FolderDiff& r) {
  if (!r.has_ids) return r.id_note.empty() ? std::string() : "(" + r.id_note + ")\n";
  std::string changed, never;
  for (const std::string& line : r.changed_objects) changed += "  " + line + "\n";
  for (const std::string& line : r.never_in_view) never += "  " + line + "\n";
  return (r.changed_objects.empty() ? std::string("no object changed in the frames\n")
                                    : "objects that changed in the frames:\n" + changed) +
         "appeared: " + r.appeared + "; gone: " + r.gone + "\n" +
         (never.empty() ? "" : "changed in the model but never in view:\n" + never);
}

int runDiff(const DiffCommandOptions& o) {
  FolderDiffOptions options;
  options.diff.threshold = o.threshold;
  options.diff.detect_aa = o.aa;
  options.diff.absolute_threshold = o.absolute;
  options.limits.fail_fraction = o.fail_fraction, options.limits.fail_pixels = o.fail_pixels;
  options.limits.hard_fail = o.hard_fail;
  options.out = o.out;
  // Progress on stderr every 5 s for a long comparison (or a video's, of unknown length).
  auto last_progress = std::chrono::steady_clock::now();
  if (!o.quiet)
    options.progress = [&last_progress](std::size_t done, long known) {
      if (known >= 0 && known <= 50) return;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() <= 5) return;
      last_progress = now;
      if (known >= 0) std::fprintf(stderr, "diff: %zu/%ld frames\n", done, known);
      else std::fprintf(stderr, "diff: %zu frames\n", done);
    };
  FolderDiff r;
  Diagnostics diag;
  const bool ok = diffFrames(o.a, o.b, options, r, diag);
  if (!o.json && !o.quiet) printFrames(r);
  if (!ok) {
    printError(diag, "");
    return kExitBadInput;
  }
  for (const Diagnostic& d : r.output_warnings) std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
  if (o.json) {
    std::printf("%s\n", jsonText(r.summary, 2).c_str());
  } else if (!o.quiet) {
    std::printf("%s%zu frame%s compared in %.2f s: %ld changed, %ld over the limits%s\n", objectsText(r).c_str(),
                r.frames.size(), r.frames.size() == 1 ? "" : "s", r.seconds, r.changed_frames, r.frames_over_limits,
                o.out.empty() ? "" : (" (see " + o.out + "/report.html)").c_str());
  }
  return r.frames_over_limits > 0 ? 1 : kExitOk;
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

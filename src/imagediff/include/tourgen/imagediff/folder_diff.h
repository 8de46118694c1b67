#pragma once
// Two sequences of frames compared (tourgen diff): the pairs of frame_pairs.h diffed with
// image_diff.h on up to four threads (as many as the memory budget holds), each frame held
// against the limits, and — with ID passes on both sides (object_ids.h) — the changed pixels
// attributed to objects. With an output folder: a difference picture per changed frame (and
// a video's A and B), the summary strip of the most changed frames, diff.json and
// report.html, staged and committed as one folder. Prints nothing.
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/imagediff/image_diff.h"
#include "tourgen/imagediff/object_ids.h"

namespace tourgen {

struct FrameDiffLimits {
  double fail_fraction = 0;  ///< a frame fails above this fraction of changed pixels ... [0, 1]
  long fail_pixels = 0;      ///< ... and above this many
  double hard_fail = 1.0;    ///< any pixel farther than this (colour distance) fails its frame [0, 1]
};

struct FolderDiffOptions {
  DiffOptions diff;
  FrameDiffLimits limits;
  std::string out;  ///< the output folder ("": none)
  /// After each frame compared (from the workers, one call at a time): frames done, and
  /// the pairs' count when known before reading (-1 for videos).
  std::function<void(std::size_t done, long known)> progress;
};

/// One frame's comparison (the pixels are not kept).
struct ComparedFrame {
  std::string name, file_a, file_b;  ///< files "" for a video's frame (then a_/b_ pictures in the folder)
  FrameDiff d;                       ///< without its mask, its 20 largest regions
  std::size_t regions = 0;           ///< how many regions it had
  std::vector<std::pair<int, ChangeAttribution::Counts>> objects;  ///< attributed pixels, by entry
  std::string objects_text;  ///< "Press_2 1,234 px, (guide) 56 px": the objects of its changed pixels
  bool over_limits = false;
  bool pictures = false;  ///< a_<name> and b_<name> written (video frames)
};

struct FolderDiff {
  /// The frames compared, in order. After a frame's pictures could not be written: the
  /// frames before it (reported = false).
  std::vector<ComparedFrame> frames;
  bool reported = false;  ///< every frame was compared and reported (frames is complete)
  long changed_frames = 0, frames_over_limits = 0;
  double seconds = 0;  ///< comparing and reporting, the output folder's files not included
  /// With ID passes on both sides: the objects with changed pixels, most first ("Press_2:
  /// 1,234 px in 3 frames (frame_000001.png … frame_000003.png); silhouette moved; model:
  /// moved by (1.50, 0.00, 0.00) m"); the keys that appeared and went (", "-separated, or
  /// "none"); the objects changed in the model but never in view ("Press_2: moved by …,
  /// never in view").
  bool has_ids = false;
  std::vector<std::string> changed_objects, never_in_view;
  std::string appeared, gone;
  std::string id_note;  ///< without ID passes on both sides: which side lacks them ("" when neither has them)
  nlohmann::json summary;  ///< diff.json's content
  std::vector<Diagnostic> output_warnings;  ///< the output folder's, when it was committed
};

/// Compares A with B (a PNG file, a folder of PNG frames or an MP4 each; FramePairs::open).
/// False with one error in `diag` on bad input: A or B, a frame beyond the memory budget,
/// the output folder, a file of it that cannot be written.
bool diffFrames(const std::string& a, const std::string& b, const FolderDiffOptions& options, FolderDiff& result,
                Diagnostics& diag);

}  // namespace tourgen

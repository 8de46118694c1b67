#pragma once
// The MP4 of a render folder (tourgen encode): the frames of its finished render parts
// (shards, render_frames.h), checked to tile the whole tour, encoded into DIR/tour.mp4
// (tourgen/video/encoder.h), and DIR/frames.csv of the whole tour from the parts' rows.
// Prints nothing: progress goes to a callback, problems into a Diagnostics.
#include <functional>
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/pipeline/pipeline.h"

namespace tourgen {

struct EncodedVideo {
  std::string frames_dir, mp4;  ///< DIR/frames, DIR/tour.mp4
  int frames = 0, width = 0, height = 0;
  double fps = 0;
};

/// Encodes the frames `tourgen render` wrote into `dir` at `fps` (0: the render's);
/// `progress(0, total)` before the first frame, `progress(done, total)` after every frame. BadInput with one error in `diag`: a folder
/// render did not write, a part's file that is not render's (a link, a FIFO, too large,
/// not its report), parts that disagree or leave frames out, a frame that does not read,
/// a video that cannot be written.
PipelineStatus encodeFrames(const std::string& dir, double fps, const std::function<void(int done, int total)>& progress,
                            EncodedVideo& result, Diagnostics& diag);

}  // namespace tourgen

#pragma once
// Comparing two frames (issue 18): which pixels changed, by a perceptual colour distance,
// with anti-aliased edge pixels told apart from change, and where the changes are.
//
// The distance is the YIQ colour difference that mapbox's pixelmatch uses (Kotsarenko &
// Ramos, "Measuring perceived color difference using YIQ NTSC transmission color space"),
// scaled to 0..1 (1: the largest difference of any two colours; black against white 0.97).
// A pixel whose distance is over the threshold is changed, unless anti-aliasing detection
// says it is an edge pixel that a sub-pixel shift of the same edge explains (Vysniauskas, "Anti-aliased pixel and intensity slope
// detector", as pixelmatch applies it): such pixels are counted apart and ignored.
#include <cstdint>
#include <vector>

namespace tourgen {

struct DiffOptions {
  double threshold = 0.1;  ///< per-pixel colour distance, 0..1, over which a pixel changed [0, 1]
  bool detect_aa = true;   ///< anti-aliased edge pixels are not change
  /// For FrameDiff::over_absolute_px: a channel difference (0..1 of 255) over which a pixel
  /// counts, as idiff's -fail counts its failing pixels [0, 1]
  double absolute_threshold = 0.1;
};

/// A connected region of changed pixels (8-neighbourhood): its box [x0, x1) x [y0, y1).
struct DiffRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  long pixels = 0;
};

enum : uint8_t { kPixelSame = 0, kPixelChanged = 1, kPixelAntiAliased = 2 };

struct FrameDiff {
  int width = 0, height = 0;
  long changed_px = 0;          ///< over the threshold, not anti-aliasing
  long anti_aliased_px = 0;     ///< over the threshold, ignored as anti-aliasing
  long over_absolute_px = 0;    ///< with a channel differing by more than absolute_threshold
  double changed_fraction = 0;  ///< changed_px / pixels
  double max_distance = 0;      ///< the largest colour distance of any pixel, 0..1
  double psnr_db = 0;           ///< of RGB; infinity for identical images
  std::vector<DiffRegion> regions;  ///< largest first
  std::vector<uint8_t> mask;        ///< per pixel: kPixelSame, kPixelChanged, kPixelAntiAliased
};

/// The YIQ distance of two RGB colours, 0..1.
double colourDistance(const uint8_t* a, const uint8_t* b);

/// Compares two RGB images of the same size (rows top first, tightly packed).
FrameDiff diffImages(const uint8_t* a, const uint8_t* b, int width, int height, const DiffOptions& options);

/// A picture of the changes: `a` dimmed to grey, changed pixels red, anti-aliased ones
/// yellow. RGB, the size of `d`.
std::vector<uint8_t> differenceImage(const uint8_t* a, const FrameDiff& d);

}  // namespace tourgen

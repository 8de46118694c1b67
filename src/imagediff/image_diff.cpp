// Frame comparison (image_diff.h): YIQ distance, anti-aliasing detection, regions.
#include "tourgen/imagediff/image_diff.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace tourgen {
namespace {

// YIQ (NTSC) from RGB, and the weights of the perceived difference (Kotsarenko & Ramos).
double lumaOf(const uint8_t* p) { return 0.29889531 * p[0] + 0.58662247 * p[1] + 0.11448223 * p[2]; }
double inPhase(const uint8_t* p) { return 0.59597799 * p[0] - 0.27417610 * p[1] - 0.32180189 * p[2]; }
double quadrature(const uint8_t* p) { return 0.21147017 * p[0] - 0.52261711 * p[1] + 0.31114694 * p[2]; }
constexpr double kMaxYiqDelta = 35215.0;  // black against white, before the square root

bool sameColour(const uint8_t* a, const uint8_t* b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

struct View {
  const uint8_t* rgb;
  int w, h;
  const uint8_t* at(int x, int y) const { return rgb + 3 * (static_cast<std::size_t>(y) * w + x); }
};

/// At least three of the pixel's neighbours have its very colour (it lies in a flat area).
bool hasManySiblings(const View& v, int x, int y) {
  const uint8_t* c = v.at(x, y);
  int same = (x == 0 || y == 0 || x == v.w - 1 || y == v.h - 1) ? 1 : 0;  // the border counts as one
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= v.w || ny >= v.h) continue;
      if (sameColour(c, v.at(nx, ny)) && ++same > 2) return true;
    }
  return false;
}

/// Whether pixel (x, y) of `img` is an anti-aliased edge pixel: it has both darker and
/// brighter neighbours, at most two of equal brightness, and its darkest or its brightest
/// neighbour lies in a flat area of both images (the edge's two sides).
bool antiAliased(const View& img, const View& other, int x, int y) {
  int zeroes = (x == 0 || y == 0 || x == img.w - 1 || y == img.h - 1) ? 1 : 0;
  double lo = 0, hi = 0;
  int lo_x = -1, lo_y = -1, hi_x = -1, hi_y = -1;
  const double centre = lumaOf(img.at(x, y));
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= img.w || ny >= img.h) continue;
      const double delta = lumaOf(img.at(nx, ny)) - centre;
      if (delta == 0) {
        if (++zeroes > 2) return false;
      } else if (delta < lo) {
        lo = delta, lo_x = nx, lo_y = ny;
      } else if (delta > hi) {
        hi = delta, hi_x = nx, hi_y = ny;
      }
    }
  if (lo_x < 0 || hi_x < 0) return false;  // no darker or no brighter neighbour: not an edge
  return (hasManySiblings(img, lo_x, lo_y) && hasManySiblings(other, lo_x, lo_y)) ||
         (hasManySiblings(img, hi_x, hi_y) && hasManySiblings(other, hi_x, hi_y));
}

/// The 8-connected regions of changed pixels, largest first.
std::vector<DiffRegion> regionsOf(const std::vector<uint8_t>& mask, int w, int h) {
  std::vector<int32_t> label(mask.size(), -1);
  std::vector<DiffRegion> out;
  std::vector<int32_t> stack;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (mask[i] != kPixelChanged || label[i] >= 0) continue;
      DiffRegion r{x, y, x + 1, y + 1, 0};
      const int32_t id = static_cast<int32_t>(out.size());
      label[i] = id;
      stack.assign(1, static_cast<int32_t>(i));
      while (!stack.empty()) {
        const int32_t p = stack.back();
        stack.pop_back();
        const int px = p % w, py = p / w;
        ++r.pixels;
        r.x0 = std::min(r.x0, px), r.y0 = std::min(r.y0, py);
        r.x1 = std::max(r.x1, px + 1), r.y1 = std::max(r.y1, py + 1);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = px + dx, ny = py + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            const std::size_t n = static_cast<std::size_t>(ny) * w + nx;
            if (mask[n] == kPixelChanged && label[n] < 0) {
              label[n] = id;
              stack.push_back(static_cast<int32_t>(n));
            }
          }
      }
      out.push_back(r);
    }
  std::stable_sort(out.begin(), out.end(), [](const DiffRegion& a, const DiffRegion& b) { return a.pixels > b.pixels; });
  return out;
}

}  // namespace

double colourDistance(const uint8_t* a, const uint8_t* b) {
  const double y = lumaOf(a) - lumaOf(b), i = inPhase(a) - inPhase(b), q = quadrature(a) - quadrature(b);
  const double delta = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
  return std::sqrt(std::min(1.0, delta / kMaxYiqDelta));
}

FrameDiff diffImages(const uint8_t* a, const uint8_t* b, int width, int height, const DiffOptions& options) {
  FrameDiff d;
  d.width = width, d.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  d.mask.assign(n, kPixelSame);
  const View va{a, width, height}, vb{b, width, height};
  double squared = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      const uint8_t *pa = a + 3 * i, *pb = b + 3 * i;
      int worst = 0;
      for (int c = 0; c < 3; ++c) {
        const int delta = pa[c] - pb[c];
        squared += delta * delta;
        worst = std::max(worst, std::abs(delta));
      }
      if (sameColour(pa, pb)) continue;
      if (worst > options.absolute_threshold * 255.0) ++d.over_absolute_px;
      const double dist = colourDistance(pa, pb);
      d.max_distance = std::max(d.max_distance, dist);
      if (dist <= options.threshold) continue;
      if (options.detect_aa && (antiAliased(va, vb, x, y) || antiAliased(vb, va, x, y))) {
        d.mask[i] = kPixelAntiAliased;
        ++d.anti_aliased_px;
      } else {
        d.mask[i] = kPixelChanged;
        ++d.changed_px;
      }
    }
  d.changed_fraction = n ? static_cast<double>(d.changed_px) / static_cast<double>(n) : 0;
  const double mse = n ? squared / (3.0 * static_cast<double>(n)) : 0;
  d.psnr_db = mse == 0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / mse);
  d.regions = regionsOf(d.mask, width, height);
  return d;
}

std::vector<uint8_t> differenceImage(const uint8_t* a, const FrameDiff& d) {
  const std::size_t n = static_cast<std::size_t>(d.width) * d.height;
  std::vector<uint8_t> out(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    uint8_t* o = &out[3 * i];
    if (d.mask[i] == kPixelChanged) {
      o[0] = 255, o[1] = 0, o[2] = 0;
    } else if (d.mask[i] == kPixelAntiAliased) {
      o[0] = 255, o[1] = 210, o[2] = 0;
    } else {
      const uint8_t grey = static_cast<uint8_t>(160 + lumaOf(a + 3 * i) * 0.3);  // dimmed, washed out
      o[0] = o[1] = o[2] = grey;
    }
  }
  return out;
}

}  // namespace tourgen

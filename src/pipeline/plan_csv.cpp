// guide.csv and camera.csv (see plan_csv.h).
#include "tourgen/pipeline/plan_csv.h"

#include "tourgen/base/units.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "tourgen/base/limits.h"
#include "tourgen/base/line_reader.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/pipeline/frame_poses.h"

namespace tourgen {
namespace {

constexpr double kMaxCsvCoordinate_m = 1e6;  ///< |x|, |y|, |z| of a plan CSV's rows
constexpr double kMaxCsvHeading_deg = 1e6;   ///< |heading| of guide.csv's rows
/// The camera's height above the floor in camera.csv's rows [m] (as a tour's camera.height).
constexpr double kMinCsvCameraHeight_m = 0.05, kMaxCsvCameraHeight_m = 100;

/// No "-0.0000" in the files: values that print as zero are zero.
double clean(double v, double unit = 5e-5) { return std::fabs(v) < unit ? 0.0 : v; }

std::string shortNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// The rows of a plan CSV with `columns` numbers each, after its header; false with one
/// error (file and line) when the file is missing, its header is not `header`, or a row is
/// not that many finite numbers.
bool readRows(const std::string& path, const std::string& header, std::size_t columns,
              std::vector<std::vector<double>>& rows, Diagnostics& diag) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) {
    diag.error(path, 0, "cannot be read (" + ec.message() + ")");
    return false;
  }
  std::string why;
  if (!fitsMemoryBudget(static_cast<double>(bytes) * 8, why)) {  // about 8 bytes of rows per byte of text
    diag.error(path, 0, "is " + describeBytes(static_cast<double>(bytes)) + " of CSV: reading it " + why);
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::string line;
  BoundedLineReader lines(in, kMaxCsvLineBytes);  // a 1.5 GB line costs 4 kB, not 1.5 GB
  const auto tooLong = [&] {
    diag.error(path, lines.lineNumber(), "the line is longer than " + std::to_string(kMaxCsvLineBytes) + " bytes; a row of " +
                                             std::filesystem::path(path).filename().string() + " has " +
                                             std::to_string(columns) + " numbers: is it the right file?");
    return false;
  };
  BoundedLineReader::Result got = lines.next(line);
  if (got == BoundedLineReader::Result::TooLong) return tooLong();
  if (got != BoundedLineReader::Result::Line || line != header) {
    diag.error(path, 1, "the first line must be \"" + header + "\" (a " + std::filesystem::path(path).filename().string() +
                            " written by tourgen plan)");
    return false;
  }
  for (;;) {
    got = lines.next(line);
    if (got == BoundedLineReader::Result::End) break;
    if (got == BoundedLineReader::Result::TooLong) return tooLong();
    const int number = lines.lineNumber();
    if (got == BoundedLineReader::Result::Error) {
      diag.error(path, 0, "cannot be read");
      return false;
    }
    // strtod stops at a NUL: "1\0junk" would be taken as 1 and the rest dropped.
    if (line.find('\0') != std::string::npos) {
      diag.error(path, number, "holds a NUL byte; a plan CSV is text");
      return false;
    }
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end || !std::isfinite(v)) {
        diag.error(path, number, quoteUserText(cell, 20) + " is not a number");  // the bytes as text, never raw
        return false;
      }
      row.push_back(v);
    }
    if (row.size() != columns) {
      diag.error(path, number, "has " + std::to_string(row.size()) + " values, not " + std::to_string(columns));
      return false;
    }
    rows.push_back(std::move(row));
  }
  return true;
}

}  // namespace

namespace {

/// guide.csv's rows as samples: t = k time_step_s (to the file's millisecond), positions
/// in the map frame, speeds from the neighbours. False with one error at the line.
bool guideSamples(const std::string& path, const std::vector<std::vector<double>>& g, double time_step_s, GuidePlan& walk,
                  Diagnostics& diag) {
  static const char* const kColumns[] = {"t", "x", "y", "z", "heading"};
  for (std::size_t k = 0; k < g.size(); ++k)
    for (std::size_t c = 1; c < 5; ++c) {
      // Positions within 1000 km and headings within 10^6 degrees: a walk on a factory
      // floor; anything beyond is a broken file, refused here at its line and column
      // rather than printed with 309 digits or blamed on the time step downstream.
      const double limit = c == 4 ? kMaxCsvHeading_deg : kMaxCsvCoordinate_m;
      if (std::fabs(g[k][c]) > limit) {
        diag.error(path, static_cast<int>(k) + 2,
                   std::string(kColumns[c]) + " = " + shortNumber(g[k][c]) + " is out of range; " + kColumns[c] +
                       (c == 4 ? " is in degrees, within -1e+06 .. 1e+06" : " is in metres, within -1e+06 .. 1e+06"));
        return false;
      }
    }
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double t = static_cast<double>(k) * time_step_s;
    if (std::fabs(g[k][0] - t) > 1.5e-3) {
      diag.error(path, static_cast<int>(k) + 2,
                 "t = " + shortNumber(g[k][0]) + " where this tour's time_step of " + shortNumber(time_step_s) +
                     " s puts step " + std::to_string(k) + " at t = " + shortNumber(t) +
                     ": the file was made with another time step; make it again with this one, or give the tour its time step");
      return false;
    }
  }
  walk.samples.clear();
  walk.sample_path_s_m.clear(), walk.waits.clear();  // a recording: no planned arc lengths or waits
  for (std::size_t k = 0; k < g.size(); ++k) {
    GuideSample s{};
    s.t_s = static_cast<double>(k) * time_step_s;
    s.u_m = g[k][1], s.v_m = -g[k][3], s.heading_rad = radians(g[k][4]);
    walk.samples.push_back(s);
  }
  for (std::size_t k = 0; k < walk.samples.size(); ++k) {  // speed from the neighbours
    const GuideSample& a = walk.samples[k == 0 ? 0 : k - 1];
    const GuideSample& b = walk.samples[k + 1 < walk.samples.size() ? k + 1 : k];
    const double dt = b.t_s - a.t_s;
    walk.samples[k].speed_mps = dt > 0 ? std::hypot(b.u_m - a.u_m, b.v_m - a.v_m) / dt : 0;
  }
  walk.duration_s = walk.samples.back().t_s;
  return true;
}

}  // namespace

bool readGuideCsv(const std::string& path, double time_step_s, GuidePlan& walk, Diagnostics& diag) {
  std::vector<std::vector<double>> g;
  if (!readRows(path, "t,x,y,z,heading", 5, g, diag)) return false;
  if (g.size() < 2) {
    diag.error(path, 0, "holds " + std::to_string(g.size()) + " rows; a walk has at least two");
    return false;
  }
  return guideSamples(path, g, time_step_s, walk, diag);
}

bool readPlanCsv(const std::string& dir, double time_step_s, GuidePlan& walk, CameraPlan& cam, Diagnostics& diag) {
  const std::string guide_path = dir + "/guide.csv", camera_path = dir + "/camera.csv";
  std::vector<std::vector<double>> g, c;
  if (!readRows(guide_path, "t,x,y,z,heading", 5, g, diag) ||
      !readRows(camera_path, "t,x,y,z,look_x,look_y,look_z,l,alpha,beta", 10, c, diag))
    return false;
  if (g.size() < 2) {
    diag.error(guide_path, 0, "holds " + std::to_string(g.size()) + " rows; a plan has at least two");
    return false;
  }
  if (c.size() != g.size()) {
    diag.error(camera_path, 0, "has " + std::to_string(c.size()) + " rows but guide.csv has " + std::to_string(g.size()) +
                                   ": the two files are not of one plan");
    return false;
  }
  if (!guideSamples(guide_path, g, time_step_s, walk, diag)) return false;
  static const char* const kCameraColumns[] = {"t", "x", "y", "z", "look_x", "look_y", "look_z", "l", "alpha", "beta"};
  for (std::size_t k = 0; k < c.size(); ++k)
    for (std::size_t col = 1; col < 10; ++col)
      if (std::fabs(c[k][col]) > kMaxCsvCoordinate_m) {  // metres and degrees alike
        diag.error(camera_path, static_cast<int>(k) + 2,
                   std::string(kCameraColumns[col]) + " = " + shortNumber(c[k][col]) + " is out of range (within -1e+06 .. 1e+06)");
        return false;
      }
  for (std::size_t k = 0; k < g.size(); ++k)
    if (std::fabs(c[k][0] - g[k][0]) > 1.5e-3) {
      diag.error(camera_path, static_cast<int>(k) + 2, "t differs from guide.csv's at the same row: not one plan");
      return false;
    }
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double h_m = c[k][2] - g[k][2];  // above guide.csv's floor of the same row
    if (!(h_m >= kMinCsvCameraHeight_m && h_m <= kMaxCsvCameraHeight_m)) {
      diag.error(camera_path, static_cast<int>(k) + 2,
                 "y = " + shortNumber(c[k][2]) + " puts the camera " + shortNumber(h_m) +
                     " m above the floor (guide.csv's y = " + shortNumber(g[k][2]) +
                     " in the same row); a camera is 0.05 .. 100 m above it");
      return false;
    }
  }
  cam.steps.clear();
  for (std::size_t k = 0; k < g.size(); ++k) {
    CameraStep step;
    step.u_m = c[k][1], step.v_m = -c[k][3], step.l_m = c[k][7];
    step.h = 0, step.h_m = c[k][2] - g[k][2];
    step.alpha_rad = radians(c[k][8]), step.beta_rad = radians(c[k][9]);
    cam.steps.push_back(step);
  }
  return true;
}

bool writeGuideCsv(const GuidePlan& plan, double floor_y, const std::string& path) {
  std::string why;
  return writeGuideCsv(plan, floor_y, path, why);
}

bool writeGuideCsv(const GuidePlan& plan, double floor_y, const std::string& path, std::string& why) {
  AtomicFile file;  // a unique temporary renamed over path (safe_write.h)
  if (!file.open(path, why)) return false;
  std::FILE* f = file.file();
  std::fprintf(f, "t,x,y,z,heading\n");
  for (const GuideSample& s : plan.samples) {
    double deg = degrees(s.heading_rad);
    if (std::fabs(deg) < 5e-7) deg = 0;
    std::fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.3f\n", s.t_s, clean(s.u_m), clean(floor_y), clean(-s.v_m), deg);
  }
  return file.commit(why);  // checks every write
}

bool writeCameraCsv(const CameraPlan& cam, const GuidePlan& guide, double floor_y, double look_h, const std::string& path) {
  std::string why;
  return writeCameraCsv(cam, guide, floor_y, look_h, path, why);
}

bool writeCameraCsv(const CameraPlan& cam, const GuidePlan& guide, double floor_y, double look_h, const std::string& path,
                    std::string& why) {
  if (const std::string bad = cameraHeightsError(cam); !bad.empty()) return why = bad, false;  // no "nan" row, no file
  AtomicFile file;  // a unique temporary renamed over path (safe_write.h)
  if (!file.open(path, why)) return false;
  std::FILE* f = file.file();
  std::fprintf(f, "t,x,y,z,look_x,look_y,look_z,l,alpha,beta\n");
  for (std::size_t k = 0; k < cam.steps.size(); ++k) {
    const CameraStep& s = cam.steps[k];
    const GuideSample& g = guide.samples[k];
    double alpha = degrees(s.alpha_rad), beta = degrees(s.beta_rad);
    if (std::fabs(alpha) < 5e-7) alpha = 0;
    if (std::fabs(beta) < 5e-7) beta = 0;
    // The look point, at the look-at height.
    double lu, lv;
    lookPoint(s.u_m, s.v_m, g.u_m, g.v_m, s.beta_rad, lu, lv);
    std::fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f\n", g.t_s, clean(s.u_m), clean(floor_y + s.h_m),
                 clean(-s.v_m), clean(lu), clean(floor_y + look_h), clean(-lv), s.l_m, alpha, beta);
  }
  return file.commit(why);  // checks every write
}

}  // namespace tourgen

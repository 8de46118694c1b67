// The MP4 of a render folder: see encode_frames.h.
#include "tourgen/pipeline/encode_frames.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>
#include <vector>

#include "tourgen/base/output_folder.h"
#include "tourgen/base/safe_write.h"
#include "tourgen/base/whole_pair.h"
#include "tourgen/pipeline/render_frames.h"
#include "tourgen/video/encoder.h"
#include "tourgen/video/png_io.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// A file of a shared folder read as it is, never through a symbolic link, never waiting on
/// a FIFO (opened non-blocking, read only when a regular file), at most max_bytes of it:
/// false with `why` otherwise (a part's report or rows someone replaced by a FIFO blocked
/// encode for ever; one of gigabytes was read whole). `missing`: false because there is no
/// such file.
bool readOwnFile(const std::string& path, std::size_t max_bytes, std::string& bytes, std::string& why, bool& missing) {
  bytes.clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  missing = fd < 0 && errno == ENOENT;
  if (fd < 0) {
    why = std::string("cannot be read (") + std::strerror(errno) + ")";
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    why = "is not a regular file (a FIFO, a device or a folder)";
    return false;
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    ::close(fd);
    why = "is " + std::to_string(st.st_size) + " bytes; a render part's file is at most " + std::to_string(max_bytes);
    return false;
  }
  char buf[65536];
  ssize_t n;
  while (bytes.size() <= max_bytes && (n = ::read(fd, buf, sizeof buf)) > 0) bytes.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  if (bytes.size() > max_bytes) {  // it grew while read
    why = "is more than " + std::to_string(max_bytes) + " bytes; a render part's file is at most that";
    return false;
  }
  return true;
}

/// The column count of the first row of a part's rows that has not kFramesCsvColumns
/// columns (a part an older build rendered has 3), or 0 when every row has them.
int partCsvBadColumns(const std::string& csv) {
  std::size_t start = 0;
  while (start < csv.size()) {
    std::size_t end = csv.find('\n', start);
    if (end == std::string::npos) end = csv.size();
    const int columns = 1 + static_cast<int>(std::count(csv.begin() + static_cast<std::ptrdiff_t>(start),
                                                        csv.begin() + static_cast<std::ptrdiff_t>(end), ','));
    if (end > start && columns != kFramesCsvColumns) return columns;
    start = end + 1;
  }
  return 0;
}

/// A finished render part: its frames [first, last), its report and its frames.csv rows.
struct Part {
  int first, last;
  nlohmann::json info;
  std::string csv;
};

/// The part whose marker is `name` in `frames_dir` read back like any input: its report
/// checked field by field. False with one error naming the file.
bool readPart(const fs::path& marker, int a, int b, Part& part, Diagnostics& diag) {
  const std::string name = marker.filename().string();
  const std::string stem = marker.parent_path().string() + "/" + name.substr(0, name.size() - 5);
  // A report is under a kilobyte; the rows about 35 bytes a frame (kFramesCsvHeader's columns).
  std::string json_text, csv_text, why_read;
  const std::size_t max_csv_bytes = 64 * static_cast<std::size_t>(std::max(b - a, 0)) + 4096;
  const std::string again = "; render this part again (tourgen render --frames " + std::to_string(a) + ":" + std::to_string(b) + ")";
  for (const auto& [file, max_bytes, text] : {std::tuple{stem + ".json", std::size_t{1} << 20, &json_text},
                                               std::tuple{stem + ".csv", max_csv_bytes, &csv_text}})
    if (bool missing = false; !readOwnFile(file, max_bytes, *text, why_read, missing)) {
      // A missing .csv reads as no rows (frames.csv then has none of this part).
      if (file == stem + ".csv" && missing) continue;
      diag.error(file, 0, why_read + again);
      return false;
    }
  if (const int columns = partCsvBadColumns(csv_text); columns != 0) {
    diag.error(stem + ".csv", 0,
               "has rows of " + std::to_string(columns) + " columns, not frames.csv's " + std::to_string(kFramesCsvColumns) +
                   " (" + std::string(kFramesCsvHeader, std::strlen(kFramesCsvHeader) - 1) +
                   "): an older tourgen rendered it" + again);
    return false;
  }
  part = Part{a, b, nlohmann::json::parse(json_text, nullptr, false), csv_text};
  if (const std::string why = renderPartReportError(part.info); !why.empty()) {
    diag.error(stem + ".json", 0, why + again);
    return false;
  }
  return true;
}

/// The finished parts of `frames_dir` (a part_A_B.done marker each), in frame order. False
/// with one error.
bool readParts(const std::string& dir, const std::string& frames_dir, std::vector<Part>& parts, Diagnostics& diag) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames_dir, ec)) {
    const std::string name = e.path().filename().string();
    int a = 0, b = 0;
    const std::string prefix = "part_", suffix = ".done";
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0 ||
        !parseWholePair(name.substr(prefix.size(), name.size() - prefix.size() - suffix.size()), '_', a, b))
      continue;
    Part p;
    if (!readPart(e.path(), a, b, p, diag)) return false;
    parts.push_back(std::move(p));
  }
  if (ec || parts.empty()) {
    diag.error(frames_dir, 0, ec ? "cannot read the frames folder: " + ec.message()
                                 : "no finished render part here: run `tourgen render TOUR --out " + dir + "` first");
    return false;
  }
  std::sort(parts.begin(), parts.end(), [](const Part& x, const Part& y) { return x.first < y.first; });
  return true;
}

/// The parts agree on the frame count and size and cover 0 .. frames_total. False with one
/// error.
bool checkTiling(const std::string& frames_dir, const std::vector<Part>& parts, Diagnostics& diag) {
  const int total = parts[0].info.value("frames_total", 0);
  const int w = parts[0].info["size"][0], h = parts[0].info["size"][1];
  int next = 0;
  for (const Part& p : parts) {
    if (p.info.value("frames_total", 0) != total || p.info["size"][0] != w || p.info["size"][1] != h) {
      diag.error(frames_dir, 0, "the render parts disagree on the frame count or size; render them again with the same options");
      return false;
    }
    if (p.first > next) break;
    next = std::max(next, p.last);
  }
  if (next < total) {
    diag.error(frames_dir, 0, "frames " + std::to_string(next) + ".." + std::to_string(total - 1) +
                                  " are not rendered yet (a shard is missing or unfinished)");
    return false;
  }
  return true;
}

/// The frames into r.mp4 through a temporary of this process's own (safe_write.h), renamed
/// over it when finished. False with one error.
bool encodeVideo(const EncodedVideo& r, const std::function<void(int, int)>& progress, Diagnostics& diag) {
  VideoEncoder video;
  std::string why;
  AtomicFile file;
  if (!file.open(r.mp4, why) ||
      !video.openAt(file.procPath().empty() ? file.tempPath() : file.procPath(), r.mp4, r.width, r.height, r.fps, why)) {
    diag.error(r.mp4, 0, "cannot start the video: " + why);
    return false;
  }
  if (progress) progress(0, r.frames);
  std::vector<uint8_t> rgb;
  for (int f = 0; f < r.frames; ++f) {
    int fw = 0, fh = 0;
    if (!readPng(r.frames_dir + "/" + frameName(f), rgb, fw, fh, why) || fw != r.width || fh != r.height ||
        !video.addFrame(rgb.data(), static_cast<std::size_t>(r.width) * 3, why)) {
      diag.error(r.frames_dir + "/" + frameName(f), 0, why.empty() ? "has the wrong size" : why);
      return false;
    }
    if (progress) progress(f + 1, r.frames);
  }
  if (!video.finish(why) || !file.commit(why)) {
    diag.error(r.mp4, 0, "cannot finish the video: " + why);
    return false;
  }
  return true;
}

/// frames.csv of the whole tour, from the parts (overlaps keep the first).
std::string framesCsv(const std::vector<Part>& parts) {
  std::string csv = kFramesCsvHeader;
  int written = 0;
  for (const Part& p : parts) {
    std::istringstream in(p.csv);
    std::string line;
    while (std::getline(in, line))
      if (std::atoi(line.c_str()) == written) csv += line + "\n", ++written;
  }
  return csv;
}

}  // namespace

PipelineStatus encodeFrames(const std::string& dir, double fps, const std::function<void(int done, int total)>& progress,
                            EncodedVideo& r, Diagnostics& diag) {
  // tour.mp4 and frames.csv go into a folder `render` wrote, never into someone else's.
  if (!checkOutputTarget(dir, {}, diag)) return PipelineStatus::BadInput;
  if (!hasMarker(dir)) {
    diag.error(dir, 0, "is not a folder `tourgen render` wrote: run `tourgen render TOUR --out " + dir + "` first");
    return PipelineStatus::BadInput;
  }
  r.frames_dir = dir + "/frames";
  std::vector<Part> parts;  // their ranges must tile 0 .. frames_total
  if (!readParts(dir, r.frames_dir, parts, diag) || !checkTiling(r.frames_dir, parts, diag)) return PipelineStatus::BadInput;
  r.frames = parts[0].info.value("frames_total", 0);
  r.width = parts[0].info["size"][0].get<int>(), r.height = parts[0].info["size"][1].get<int>();
  r.fps = fps > 0 ? fps : parts[0].info.value("fps", 30.0);
  r.mp4 = dir + "/tour.mp4";
  if (!encodeVideo(r, progress, diag)) return PipelineStatus::BadInput;
  std::string why;
  if (!writeFileAtomically(dir + "/frames.csv", framesCsv(parts), why)) {
    diag.error(dir + "/frames.csv", 0, why + "; is the disk full or the folder read-only?");
    return PipelineStatus::BadInput;
  }
  return PipelineStatus::Ok;
}

}  // namespace tourgen

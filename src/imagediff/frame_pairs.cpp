// The frames tourgen diff compares, in pairs (see frame_pairs.h).
#include "tourgen/imagediff/frame_pairs.h"

#include <filesystem>
#include <set>

#include "tourgen/base/paths.h"
#include "tourgen/video/png_io.h"
#include "tourgen/video/video_reader.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

bool isVideoPath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == "mp4" || ext == "m4v" || ext == "mov";
}

std::string sizeText(int w, int h) { return std::to_string(w) + " x " + std::to_string(h) + " pixels"; }

}  // namespace

struct FramePairs::Video {
  VideoFrameReader reader;
  std::string path;
  long frames_read = 0;
};

FramePairs::FramePairs() = default;
FramePairs::~FramePairs() = default;

bool FramePairs::fail(FrameError& error, const FrameError& e) {
  error = e;
  std::lock_guard<std::mutex> lock(error_m_);
  if (error_.empty()) error_ = e;
  return false;
}

long FramePairs::count() const { return isVideo() ? -1 : static_cast<long>(names_.size()); }

bool FramePairs::open(const std::string& a, const std::string& b, FrameError& error) {
  a_ = a, b_ = b;
  std::error_code ec;
  for (const std::string* p : {&a, &b})
    if (!fs::exists(*p, ec))
      return fail(error, {*p, "does not exist; give two PNG files, two folders of PNG frames, two MP4 files, or an MP4 "
                              "and a folder of its frames"});
  const bool dir_a = fs::is_directory(a, ec), dir_b = fs::is_directory(b, ec);
  // A side that is not a folder is read as a file: a FIFO or a device there would block the
  // reader (open() waits for a writer) or never end.
  for (const std::string* p : {&a, &b})
    if (!fs::is_directory(*p, ec) && !fs::is_regular_file(*p, ec))
      return fail(error, {*p, "is not a regular file (a FIFO, a device or a socket); give two PNG files, two folders of "
                              "PNG frames, two MP4 files, or an MP4 and a folder of its frames"});
  const bool vid_a = !dir_a && isVideoPath(a), vid_b = !dir_b && isVideoPath(b);
  auto pngs = [&](const std::string& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      if (e.is_regular_file(ec) && e.path().extension() == ".png" && !isIdImageName(n)) names.insert(n);
    }
    return names;
  };
  if (vid_a || vid_b) {
    if ((vid_a && !vid_b && !dir_b) || (vid_b && !vid_a && !dir_a))
      return fail(error, {vid_a ? b : a, "is a single file but " + (vid_a ? a : b) +
                                             " is a video; compare a video with a video or with the folder of its frames"});
    for (int side = 0; side < 2; ++side) {
      if (!(side == 0 ? vid_a : vid_b)) continue;
      auto v = std::make_unique<Video>();
      v->path = side == 0 ? a : b;
      std::string why;
      if (!v->reader.open(v->path, why)) return fail(error, {v->path, why});
      (side == 0 ? video_a_ : video_b_) = std::move(v);
    }
    if (video_a_ && video_b_) {
      const VideoStreamInfo &ia = video_a_->reader.info(), &ib = video_b_->reader.info();
      if (ia.width != ib.width || ia.height != ib.height)
        return fail(error, {b, "is " + sizeText(ib.width, ib.height) + " but " + a + " is " + sizeText(ia.width, ia.height) +
                                   "; videos of different sizes cannot be compared"});
      if (static_cast<long long>(ia.rate_num) * ib.rate_den != static_cast<long long>(ib.rate_num) * ia.rate_den)
        return fail(error, {b, "runs at " + std::to_string(ib.rate_num) + "/" + std::to_string(ib.rate_den) +
                                   " frames/s but " + a + " at " + std::to_string(ia.rate_num) + "/" +
                                   std::to_string(ia.rate_den) + "; encode both at one frame rate"});
    } else {
      const std::string& dir = video_a_ ? b : a;
      dir_a_ = dir_b_ = dir;
      const std::set<std::string> in = pngs(dir);
      if (in.empty()) return fail(error, {dir, "holds no .png frames"});
      names_.assign(in.begin(), in.end());
    }
    id_note_ = "object attribution needs ID passes on both sides (frame folders rendered with --ids), not a video";
    return true;
  }
  if (dir_a != dir_b)
    return fail(error, {dir_a ? b : a, "is a file but " + (dir_a ? a : b) +  // the side named is the file
                                           " is a folder; compare two PNG files, two folders, or videos"});
  if (!dir_a) {
    names_ = {fs::path(b).filename().string()};  // named by the new one
    dir_a_ = fs::path(a).parent_path().string(), dir_b_ = fs::path(b).parent_path().string();
    if (dir_a_.empty()) dir_a_ = ".";
    if (dir_b_.empty()) dir_b_ = ".";
    return openIds(dir_a_, dir_b_, error);
  }
  folders_ = true;
  dir_a_ = a, dir_b_ = b;
  const std::set<std::string> in_a = pngs(a), in_b = pngs(b);
  if (in_a.empty()) return fail(error, {a, "holds no .png frames"});
  for (const std::string& n : in_a)
    if (!in_b.count(n)) return fail(error, {(fs::path(b) / n).string(), "is missing: " + a + " has this frame and " + b + " has not"});
  for (const std::string& n : in_b)
    if (!in_a.count(n)) return fail(error, {(fs::path(a) / n).string(), "is missing: " + b + " has this frame and " + a + " has not"});
  names_.assign(in_a.begin(), in_a.end());
  return openIds(a, b, error);
}

bool FramePairs::openIds(const std::string& dir_a, const std::string& dir_b, FrameError& error) {
  std::error_code ec;
  const std::string ja = (fs::path(dir_a) / kIdObjectsFile).string(), jb = (fs::path(dir_b) / kIdObjectsFile).string();
  const bool in_a = fs::exists(ja, ec), in_b = fs::exists(jb, ec);
  if (in_a != in_b) {
    id_note_ = "object attribution needs ID passes on both sides (render --ids): " + (in_a ? ja : jb) +
               " exists, " + (in_a ? jb : ja) + " does not";
    return true;
  }
  if (!in_a) return true;
  std::string why;
  if (!readIdObjects(ja, objects_a_, why)) return fail(error, {ja, why});
  if (!readIdObjects(jb, objects_b_, why)) return fail(error, {jb, why});
  has_ids_ = true;
  return true;
}

bool FramePairs::firstPairSize(int& width, int& height, FrameError& error) {
  width = height = 0;
  if (isVideo()) {
    const VideoStreamInfo& info = (video_a_ ? video_a_ : video_b_)->reader.info();
    width = info.width, height = info.height;
  }
  if (names_.empty()) return true;
  std::vector<std::string> files;
  if (folders_) files = {(fs::path(dir_a_) / names_[0]).string(), (fs::path(dir_b_) / names_[0]).string()};
  else if (isVideo()) files = {(fs::path(dir_a_) / names_[0]).string()};
  else files = {a_, b_};
  for (const std::string& f : files) {
    int w = 0, h = 0;
    std::string why;
    if (!readPngSize(f, w, h, why)) return fail(error, {f, "is not a PNG tourgen can read (" + why + ")"});
    if (static_cast<double>(w) * h > static_cast<double>(width) * height) width = w, height = h;
  }
  return true;
}

bool FramePairs::readSide(const std::string& file, std::vector<uint8_t>& rgb, int& w, int& h, FrameError& error) const {
  std::string why;
  // Its size from the header first: a frame beyond the budget is refused undecoded.
  if (!readPngSize(file, w, h, why)) {
    error = {file, "is not a PNG tourgen can read (" + why + ")"};
    return false;
  }
  if (static_cast<unsigned long long>(w) * static_cast<unsigned long long>(h) > max_pixels_) {
    error = {file, "is " + sizeText(w, h) + (max_pixels_why_.empty() ? "; tourgen compares frames of at most 2^28 pixels"
                                                                     : ": comparing it " + max_pixels_why_)};
    return false;
  }
  if (readPng(file, rgb, w, h, why, max_pixels_)) return true;
  error = {file, "is not a PNG tourgen can read (" + why + ")"};
  return false;
}

FramePairs::Got FramePairs::next(FramePair& p, FrameError& error) {
  p = FramePair{};
  int wa = 0, ha = 0, wb = 0, hb = 0;
  {
    std::lock_guard<std::mutex> lock(m_);
    {
      std::lock_guard<std::mutex> error_lock(error_m_);
      if (!error_.empty()) {
        error = error_;
        return Got::Error;
      }
    }
    p.index = next_;
    if (!isVideo()) {
      if (next_ >= names_.size()) return Got::End;
      p.name = names_[next_++];
      p.file_a = folders_ ? (fs::path(dir_a_) / p.name).string() : a_;
      p.file_b = folders_ ? (fs::path(dir_b_) / p.name).string() : b_;
    } else {
      // Frame k of each video, or the folder's frame of that number.
      std::string why;
      VideoFrameReader::Next got[2] = {VideoFrameReader::Next::End, VideoFrameReader::Next::End};
      Video* v[2] = {video_a_.get(), video_b_.get()};
      for (int s = 0; s < 2; ++s) {
        if (!v[s]) continue;
        got[s] = v[s]->reader.next(s == 0 ? p.a : p.b, why);
        if (got[s] == VideoFrameReader::Next::Error) {
          fail(error, {v[s]->path, why});
          return Got::Error;
        }
        if (got[s] == VideoFrameReader::Next::Frame) ++v[s]->frames_read;
      }
      const int k = static_cast<int>(next_);
      p.name = frameFileName(k);
      if (v[0] && v[1]) {
        if (got[0] != got[1]) {
          const int s = got[0] == VideoFrameReader::Next::End ? 0 : 1;
          fail(error, {v[s]->path, "ends after " + std::to_string(k) + " frames but " + v[1 - s]->path +
                                       " goes on (frame " + std::to_string(k) + " is missing)"});
          return Got::Error;
        }
        if (got[0] == VideoFrameReader::Next::End) return Got::End;
      } else {
        const int s = v[0] ? 0 : 1;
        const std::string file = (fs::path(dir_a_) / p.name).string();
        const bool in_folder = next_ < names_.size() && names_[next_] == p.name;
        if (got[s] == VideoFrameReader::Next::End && next_ >= names_.size()) return Got::End;
        if (got[s] == VideoFrameReader::Next::End) {
          fail(error, {v[s]->path, "ends after " + std::to_string(k) + " frames but " + dir_a_ + " goes on with " +
                                       names_[next_]});
          return Got::Error;
        }
        if (!in_folder) {
          fail(error, {file, "is missing: " + v[s]->path + " has frame " + std::to_string(k) +
                                 " and the folder has no frame of that name (its frames must be frame_000000.png, "
                                 "frame_000001.png, … as render writes them)"});
          return Got::Error;
        }
        (s == 0 ? p.file_b : p.file_a) = file;
      }
      const VideoStreamInfo& info = (v[0] ? v[0] : v[1])->reader.info();
      wa = wb = info.width, ha = hb = info.height;
      ++next_;
    }
  }
  // PNG sides outside the lock.
  FrameError e;
  if ((!p.file_a.empty() && !readSide(p.file_a, p.a, wa, ha, e)) || (!p.file_b.empty() && !readSide(p.file_b, p.b, wb, hb, e))) {
    fail(error, e);
    return Got::Error;
  }
  if (wa != wb || ha != hb) {
    const std::string& fa = p.file_a.empty() ? a_ : p.file_a;
    const std::string& fb = p.file_b.empty() ? b_ : p.file_b;
    fail(error, {fb, "is " + sizeText(wb, hb) + " but " + fa + " is " + sizeText(wa, ha) +
                         "; frames of different sizes cannot be compared"});
    return Got::Error;
  }
  p.width = wa, p.height = ha;
  if (has_ids_) {
    for (int k = 0; k < 4; ++k) {
      const bool side_a = k % 2 == 0;
      const std::string& dir = side_a ? dir_a_ : dir_b_;
      const std::string frame = fs::path(side_a ? p.file_a : p.file_b).filename().string();
      const std::string file = (fs::path(dir) / (k < 2 ? idImageName(frame) : idEdgeImageName(frame))).string();
      std::vector<uint16_t>& ids = k == 0 ? p.ids_a : k == 1 ? p.ids_b : k == 2 ? p.edges_a : p.edges_b;
      int w = 0, h = 0;
      std::string why;
      // Bounded by the frame's size: a hostile ID image allocates no more than its frame.
      if (!readPngGrey16(file, ids, w, h, why, static_cast<unsigned long long>(p.width) * p.height)) {
        fail(error, {file, "cannot be read as the frame's " + std::string(k < 2 ? "ID" : "edge ID") + " image (" + why +
                               "); " + dir + " has objects.json, so every frame needs one: render again with --ids"});
        return Got::Error;
      }
      if (w != p.width || h != p.height) {
        fail(error, {file, "is " + sizeText(w, h) + " but its frame is " + sizeText(p.width, p.height)});
        return Got::Error;
      }
    }
  }
  return Got::Pair;
}

}  // namespace tourgen

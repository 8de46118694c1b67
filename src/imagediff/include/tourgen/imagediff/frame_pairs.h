#pragma once
// The frames tourgen diff compares, in pairs: two PNG files, two folders of PNG frames
// (matched by file name), two MP4 files (frame k against frame k), or an MP4 and a folder
// (video frame k against the folder's frame_%06d.png of k). MP4s are decoded in a child
// process (tourgen/video/video_reader.h), streamed: only the pairs being compared are in
// memory. ID images (object_ids.h) come with a pair when both sides have them.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tourgen/imagediff/object_ids.h"

namespace tourgen {

struct FramePair {
  std::size_t index = 0;         ///< 0, 1, … in comparison order
  std::string name;              ///< the frame's name: B's file name, or frame_%06d.png of a video
  std::string file_a, file_b;    ///< the PNG files compared ("" for a video's frame)
  std::vector<uint8_t> a, b;     ///< RGB, rows top first
  int width = 0, height = 0;
  std::vector<uint16_t> ids_a, ids_b;      ///< both sides' ID images, or all four empty
  std::vector<uint16_t> edges_a, edges_b;  ///< and their edge images (object_ids.h)
};

/// Bad input: the file (or folder) to name and what is wrong with it.
struct FrameError {
  std::string file, message;
  bool empty() const { return message.empty(); }
};

class FramePairs {
 public:
  FramePairs();
  ~FramePairs();
  FramePairs(const FramePairs&) = delete;
  FramePairs& operator=(const FramePairs&) = delete;

  /// Opens A and B and checks what can be checked before reading pixels: both exist; the
  /// same kinds (file/file, folder/folder, video/video or video/folder); folders hold the
  /// same frame names; videos have the same size and frame rate. False with `error`.
  bool open(const std::string& a, const std::string& b, FrameError& error);
  /// The number of pairs when known before reading (files, folders); -1 for videos.
  long count() const;
  /// True when both sides have ID passes (objects.json beside their frames); else
  /// idNote() says which side lacks them ("" when neither has them).
  bool hasIds() const { return has_ids_; }
  const std::string& idNote() const { return id_note_; }
  const IdObjects& objectsA() const { return objects_a_; }
  const IdObjects& objectsB() const { return objects_b_; }
  bool isVideo() const { return video_a_ || video_b_; }

  /// The first pair's frame size [pixels], from the PNG headers (or the videos' streams),
  /// before any pixel is decoded: what one pair costs in memory. False with `error` when a
  /// header cannot be read. Call after open, before next.
  bool firstPairSize(int& width, int& height, FrameError& error);
  /// From now on a frame of more than `pixels` is refused before it is decoded, as bad
  /// input naming its size and `why` (what comparing it would need against the budget).
  void limitFramePixels(unsigned long long pixels, std::string why) {
    max_pixels_ = pixels, max_pixels_why_ = std::move(why);
  }

  /// The next pair, decoded. Thread-safe: a video's frame is decoded under a lock, PNG
  /// files are read outside it. End after the last pair; Error (with `error`) on bad input
  /// — a frame missing on one side (named), different sizes, a file that does not decode,
  /// a missing ID image — after which every call returns Error.
  enum class Got { Pair, End, Error };
  Got next(FramePair& pair, FrameError& error);

 private:
  struct Video;
  bool fail(FrameError& error, const FrameError& e);
  bool openIds(const std::string& dir_a, const std::string& dir_b, FrameError& error);
  bool readSide(const std::string& file, std::vector<uint8_t>& rgb, int& w, int& h, FrameError& error) const;

  std::mutex m_;        // the sides' reading position (next_, the videos)
  std::mutex error_m_;  // error_, the first bad input (taken after m_ when both are held)
  std::string a_, b_;
  bool folders_ = false;
  std::vector<std::string> names_;  // folders: the frame names; files: B's name
  std::string dir_a_, dir_b_;       // where A's and B's frames (and ID images) are
  std::unique_ptr<Video> video_a_, video_b_;
  std::size_t next_ = 0;
  FrameError error_;
  bool has_ids_ = false;
  std::string id_note_;
  IdObjects objects_a_, objects_b_;
  unsigned long long max_pixels_ = 1ull << 28;  // readPng's own limit
  std::string max_pixels_why_;
};

}  // namespace tourgen

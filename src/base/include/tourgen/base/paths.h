#pragma once
// File names.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>

namespace tourgen {

/// The extension without its dot, in lower case: "Hall.WRL" -> "wrl", "a.b/c" -> "".
inline std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// What a path names when it is not a regular file, for messages: "a folder", "a FIFO (named
/// pipe)", "a character device", …; "" for a regular file (after symbolic links), "nothing"
/// when it does not exist.
inline std::string fileKind(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  switch (st.type()) {
    case fs::file_type::regular: return "";
    case fs::file_type::directory: return "a folder";
    case fs::file_type::fifo: return "a FIFO (named pipe)";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::socket: return "a socket";
    case fs::file_type::not_found: return fs::is_symlink(fs::symlink_status(path, ec)) ? "a broken symbolic link" : "nothing";
    default: return "not a regular file";
  }
}

/// A rendered frame's file name, "frame_%06d.png" (render, encode; diff names a video's
/// frame k the same way).
inline std::string frameFileName(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", frame);
  return name;
}

}  // namespace tourgen

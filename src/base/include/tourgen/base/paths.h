#pragma once
// File names.
#include <algorithm>
#include <cctype>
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

}  // namespace tourgen

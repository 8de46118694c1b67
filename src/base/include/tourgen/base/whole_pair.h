#pragma once
// Two whole numbers written "A<sep>B" (640x360, 0:100, 2/8, 0_120), as the command line's
// options and the render parts' file names carry them. Header only.
#include <string>

namespace tourgen {

/// Reads "A<sep>B", each of 1..9 decimal digits and nothing else (no sign, no space, no tail):
/// exact, never wrapped (an `sscanf("%d")` of 4294967297 gave 1). False when the text is
/// anything else; a and b are then unspecified.
inline bool parseWholePair(const std::string& text, char sep, int& a, int& b) {
  const std::size_t at = text.find(sep);
  if (at == std::string::npos) return false;
  const auto whole = [](const std::string& t, int& v) {
    if (t.empty() || t.size() > 9) return false;  // at most 999,999,999: an int, exactly
    v = 0;
    for (char c : t) {
      if (c < '0' || c > '9') return false;
      v = v * 10 + (c - '0');
    }
    return true;
  };
  return whole(text.substr(0, at), a) && whole(text.substr(at + 1), b);
}

}  // namespace tourgen

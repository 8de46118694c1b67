#pragma once
// Text for XML and HTML files: the five special characters as entities, and (for attribute
// values that must stay on their line) line breaks as character references.
#include <string>
#include <string_view>

namespace tourgen {

inline std::string xmlEscape(std::string_view s, bool escape_line_breaks = false) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      case '\n': o += escape_line_breaks ? "&#10;" : "\n"; break;
      case '\r': o += escape_line_breaks ? "&#13;" : "\r"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace tourgen

// An X3D attribute's text as a VRML97 field value (x3d_translator.h): strings quoted,
// booleans in VRML97's case, lists bracketed, angles in radians (<unit>), RGBA as RGB; and
// the text helpers the translator's files share (trimmed, decimal, number lists).
#include <cctype>
#include <cmath>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "x3d_lists.h"
#include "x3d_translator.h"

namespace tourgen::x3d_detail {

namespace {

std::string vrmlQuoted(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

std::string trimmed(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::string decimal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace tourgen::x3d_detail

namespace tourgen::x3d {
namespace {

/// Each item of `text` (blanks or commas between them) given to `parse(item, end)`, which
/// reads one from `item` and sets `end` past it; false when one cannot be read or does not
/// end at a blank, a comma or the text's end.
template <class Parse>
bool eachListItem(const std::string& text, Parse parse) {
  const char* p = text.c_str();
  while (*p) {
    while (*p && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
    if (!*p) break;
    char* end = nullptr;
    if (!parse(p, end) || end == p || (*end && !std::isspace(static_cast<unsigned char>(*end)) && *end != ','))
      return false;
    p = end;
  }
  return true;
}

}  // namespace

bool finiteNumbers(const std::string& text, std::vector<double>& out) {
  out.clear();
  return eachListItem(text, [&](const char* p, char*& end) {
    const double v = std::strtod(p, &end);
    if (!std::isfinite(v)) return false;
    out.push_back(v);
    return true;
  });
}

bool wholeNumbers(const std::string& text, std::vector<long long>& out) {
  out.clear();
  return eachListItem(text, [&](const char* p, char*& end) {
    errno = 0;
    const long long v = std::strtoll(p, &end, 10);
    if (errno == ERANGE || v < INT32_MIN || v > INT32_MAX) return false;
    out.push_back(v);
    return true;
  });
}

}  // namespace tourgen::x3d

namespace tourgen::x3d_detail {

std::size_t numberCount(const std::string& text) {
  std::size_t n = 0;
  bool in = false;
  for (char c : text) {
    const bool sep = std::isspace(static_cast<unsigned char>(c)) || c == ',';
    if (!sep && !in) ++n;
    in = !sep;
  }
  return n;
}

std::string withoutAlpha(const std::string& v) {
  std::string o;
  std::string t;
  int k = 0;
  for (std::size_t i = 0; i <= v.size(); ++i) {
    const bool sep = i == v.size() || std::isspace(static_cast<unsigned char>(v[i])) || v[i] == ',';
    if (!sep) {
      t += v[i];
      continue;
    }
    if (t.empty()) continue;
    if (k++ % 4 != 3) o += (o.empty() ? "" : " ") + t;
    t.clear();
  }
  return o;
}

std::string Translator::inRadians(const std::string& raw, bool every_fourth) const {
  if (angle_unit == 1) return raw;
  std::string o;
  std::size_t k = 0, i = 0;
  while (i < raw.size()) {
    if (std::isspace(static_cast<unsigned char>(raw[i])) || raw[i] == ',') {
      ++i;
      continue;
    }
    const std::size_t from = i;
    while (i < raw.size() && !std::isspace(static_cast<unsigned char>(raw[i])) && raw[i] != ',') ++i;
    std::string number = raw.substr(from, i - from);
    if (!every_fourth || k % 4 == 3) {
      char* end = nullptr;
      const double v = std::strtod(number.c_str(), &end);
      if (end && !*end) number = decimal(v * angle_unit);  // not a number: Coin's error at its line
    }
    o += (o.empty() ? "" : " ") + number;
    ++k;
  }
  return o;
}

bool Translator::value(std::string_view x3d_node, std::string_view field, FieldType type, const std::string& raw,
                       std::string& text) {
  const std::string v = trimmed(raw);
  auto boolean = [&](const std::string& token, std::string& to) {
    std::string t = token;
    for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (t == "true") to = "TRUE";
    else if (t == "false") to = "FALSE";
    else return false;
    return true;
  };
  switch (type) {
    case FieldType::SFString: text = vrmlQuoted(raw); return true;
    case FieldType::MFString:
      // X3D writes '"a" "b"' (VRML97's own syntax inside brackets); a bare word is one string.
      text = v.empty() ? "[ ]" : v[0] == '"' ? "[ " + v + " ]" : "[ " + vrmlQuoted(v) + " ]";
      return true;
    case FieldType::SFBool:
      if (boolean(v, text)) return true;
      return fail(line, "<" + std::string(x3d_node) + "> " + std::string(field) + "=\"" + v +
                            "\" is not true or false");
    case FieldType::MFBool: {
      std::istringstream in(v);
      text = "[";
      for (std::string t; in >> t;) {
        std::string b;
        if (!boolean(t, b))
          return fail(line, "<" + std::string(x3d_node) + "> " + std::string(field) + " holds \"" + t +
                                "\", not true or false");
        text += " " + b;
      }
      text += " ]";
      return true;
    }
    case FieldType::MFOther: text = "[ " + v + " ]"; return true;
    case FieldType::SFOther: text = v; return true;
    default: return fail(line, "<" + std::string(x3d_node) + "> " + std::string(field) + " cannot be given as text");
  }
}

}  // namespace tourgen::x3d_detail

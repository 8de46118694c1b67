// AssetRoot and localPathOfUrl(): see references.h.
#include "references.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <system_error>

#include "tourgen/base/diagnostics.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/regular_file.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// `p` absolute, its symlinks resolved as far as it exists, the rest normalised; empty
/// when it cannot be resolved (no exceptions: a URL from a broken file may be no path).
std::string resolved(const std::string& p) {
  if (p.empty()) return {};
  std::error_code ec;
  const fs::path a = fs::absolute(p, ec);
  if (ec) return {};
  const fs::path c = fs::weakly_canonical(a, ec);
  if (ec) return {};
  return c.lexically_normal().string();
}

std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

/// True when `s` starts with `prefix`, whatever the case of its letters.
bool startsWithNoCase(const std::string& s, const char* prefix) {
  for (std::size_t i = 0; prefix[i]; ++i)
    if (i >= s.size() || std::tolower(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  return true;
}

}  // namespace

AssetRoot::AssetRoot(const std::string& model_path, const std::string& asset_root)
    : given_(!asset_root.empty()) {
  model_ = resolved(model_path);
  std::error_code ec;
  const fs::path folder = fs::absolute(model_path, ec).parent_path();
  dir_ = resolved(given_ ? asset_root : folder.string());
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
}

bool AssetRoot::contains(const std::string& path) const {
  const std::string p = resolved(path);
  if (p.empty() || dir_.empty()) return false;
  if (p == model_) return true;
  if (dir_ == "/") return true;
  return p == dir_ || (p.size() > dir_.size() && p.compare(0, dir_.size(), dir_) == 0 && p[dir_.size()] == '/');
}

std::string AssetRoot::outside(const std::string& what, const std::string& url) const {
  const std::string where = given_ ? "the asset root " + dir_ : "the model's folder " + dir_;
  return what + " " + quoteUserText(url) + " lies outside " + where +
         ": not read (tourgen reads a model's files only from inside that folder; move the file there, or pass "
         "--asset-root DIR to name the folder that holds it)";
}

std::string localPathOfUrl(const std::string& url, const fs::path& dir) {
  std::string u = url;
  const std::size_t hash = u.find('#');
  if (hash != std::string::npos) u.erase(hash);
  if (startsWithNoCase(u, "file:")) {
    u.erase(0, 5);
    if (u.rfind("//", 0) == 0) {  // "file://host/path": only an empty or the local host
      const std::size_t slash = u.find('/', 2);
      const std::string host = u.substr(2, slash == std::string::npos ? std::string::npos : slash - 2);
      if (!host.empty() && host != "localhost") return {};
      u = slash == std::string::npos ? std::string() : u.substr(slash);
    }
  } else if (u.find("://") != std::string::npos || startsWithNoCase(u, "data:")) {
    return {};  // http:, https:, data: ...: never fetched
  }
  u = percentDecode(u);
  if (u.empty()) return {};
  const fs::path p(u);
  return (p.is_absolute() ? p : dir / p).lexically_normal().string();
}

std::string notARegularFile(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return "not found";
  const char* kind = notRegularKind(st.st_mode);
  return kind ? kind : "";
}

std::string describeWithoutQuoting(const std::string& bytes) {
  if (bytes.empty()) return "nothing (an empty file)";
  const std::size_t n = std::min<std::size_t>(bytes.size(), 4096);
  std::size_t control = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (c == 0 || (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f')) ++control;
  }
  std::size_t first = 0;
  while (first < n && std::isspace(static_cast<unsigned char>(bytes[first]))) ++first;
  const std::string kind = control * 20 > n || bytes.find('\0') < n ? "binary data"
                           : first < n && bytes[first] == '<'     ? "XML or HTML"
                                                                  : "text";
  return describeBytes(static_cast<double>(bytes.size())) + " of " + kind;
}

}  // namespace tourgen

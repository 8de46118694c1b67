#pragma once
// Internal: where the files a model names may come from (LoadOptions::asset_root). Every
// front end asks AssetRoot::contains() before it opens a file a model refers to (Inline,
// EXTERNPROTO, ImageTexture, Inventor File and Texture2, glTF buffers and images, the
// files assimp's importers open), and warns with AssetRoot::outside() instead of opening
// one that lies elsewhere: a model from a pull request must not read /etc/passwd or a
// sibling project's secrets into a CI job's log or render.
#include <filesystem>
#include <string>

namespace tourgen {

class AssetRoot {
 public:
  /// The root for the model file `model_path`: `asset_root` when not empty, else the
  /// folder of the model file as named; either made absolute with its symlinks resolved.
  AssetRoot(const std::string& model_path, const std::string& asset_root);

  /// True when `path` (absolute, or relative to the working folder), after `..` and its
  /// symlinks are resolved, is the model file itself or lies inside the root folder
  /// (at any depth). A path that cannot be resolved is outside.
  bool contains(const std::string& path) const;

  /// The root folder, absolute and without symlinks.
  const std::string& dir() const { return dir_; }

  /// The warning's text for a reference that lies outside: "<what> "URL" lies outside the
  /// model's folder DIR: not read (move the file inside that folder, or pass --asset-root
  /// DIR ...)". Quotes the URL as the model wrote it, never anything of the file.
  std::string outside(const std::string& what, const std::string& url) const;

 private:
  std::string dir_;    ///< canonical root folder
  std::string model_;  ///< canonical model file
  bool given_ = false; ///< named by --asset-root (else the model's folder)
};

/// A local file path for a URL a model gives, relative to `dir`: a `file:` or `file://`
/// prefix dropped, %XX escapes decoded, a #fragment cut, lexically normalised. Empty for
/// a URL of another scheme (http:, https:, data:, ...): such URLs are never fetched.
std::string localPathOfUrl(const std::string& url, const std::filesystem::path& dir);

/// What `path` is when it is not a regular file, for a message: "a FIFO", "a folder",
/// "a device", "a socket", "a special file", "not found"; empty for a regular file (symlinks followed). Asks
/// stat() only: never opens the file, so a FIFO cannot block it.
std::string notARegularFile(const std::string& path);

/// What a file that was not recognised as a model holds, for a message that must not
/// quote it: "87 B of text", "2.0 MB of binary data", "1.1 kB of XML" — its size and kind,
/// never its bytes (a model may name /etc/shadow or a CI job's environment).
std::string describeWithoutQuoting(const std::string& bytes);

}  // namespace tourgen

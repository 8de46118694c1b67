#pragma once
// What the sessions of tourgen serve share besides the read-only context: the files the
// server may send, and the names pages save their tours under. Both thread-safe.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace tourgen::serve {

/// The files the server may send: its own page and pictures in memory, and files a session
/// wrote. A request names an entry exactly; nothing else reaches the file system.
/// Thread-safe.
class FileRegistry {
 public:
  struct Entry {
    std::string content_type;
    std::shared_ptr<const std::string> bytes;  ///< in memory, or
    std::string path;                          ///< a file tourgen wrote (read when sent)
  };
  void putBytes(const std::string& name, std::string bytes, const std::string& content_type);
  void putFile(const std::string& name, const std::string& path, const std::string& content_type);
  void remove(const std::string& name);
  std::optional<Entry> get(const std::string& name) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, Entry> entries_;
};

/// The names pages save their tours under (OUT/<name>.yaml and the render folder OUT/<name>/):
/// each name belongs to the first session that saves under it, for the server's life, so two
/// tabs never write over each other's tour or video. Thread-safe.
class SaveNames {
 public:
  /// Takes `name` for session `id`: true when it was free or is this session's already.
  bool claim(const std::string& name, int id);
  /// The session that holds `name`; 0 when none does.
  int owner(const std::string& name) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, int> owners_;
};

}  // namespace tourgen::serve

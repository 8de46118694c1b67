// The files tourgen serve may send and the names pages save under (file_registry.h).
#include "tourgen/serve/file_registry.h"

namespace tourgen::serve {

void FileRegistry::putBytes(const std::string& name, std::string bytes, const std::string& content_type) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_[name] = Entry{content_type, std::make_shared<const std::string>(std::move(bytes)), ""};
}

void FileRegistry::putFile(const std::string& name, const std::string& path, const std::string& content_type) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_[name] = Entry{content_type, nullptr, path};
}

void FileRegistry::remove(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase(name);
}

std::optional<FileRegistry::Entry> FileRegistry::get(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = entries_.find(name);
  if (it == entries_.end()) return std::nullopt;
  return it->second;
}

bool SaveNames::claim(const std::string& name, int id) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto [it, fresh] = owners_.emplace(name, id);
  return fresh || it->second == id;
}

int SaveNames::owner(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = owners_.find(name);
  return it == owners_.end() ? 0 : it->second;
}

}  // namespace tourgen::serve

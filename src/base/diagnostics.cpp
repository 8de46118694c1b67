#include "tourgen/base/diagnostics.h"

namespace tourgen {

std::string formatDiagnostic(const Diagnostic& d) {
  std::string out;
  if (!d.file.empty()) {
    out += d.file;
    if (d.line > 0) out += ":" + std::to_string(d.line);
    out += ": ";
  }
  out += d.severity == Severity::Error ? "error: " : "warning: ";
  out += d.message;
  return out;
}

void Diagnostics::warning(const std::string& file, int line, const std::string& message) {
  items_.push_back({Severity::Warning, file, line, message});
}

void Diagnostics::error(const std::string& file, int line, const std::string& message) {
  items_.push_back({Severity::Error, file, line, message});
  ++error_count_;
}

const Diagnostic* Diagnostics::firstError() const {
  for (const Diagnostic& d : items_)
    if (d.severity == Severity::Error) return &d;
  return nullptr;
}

std::vector<Diagnostic> Diagnostics::warnings() const {
  std::vector<Diagnostic> out;
  for (const Diagnostic& d : items_)
    if (d.severity == Severity::Warning) out.push_back(d);
  return out;
}

void Diagnostics::clear() {
  items_.clear();
  error_count_ = 0;
}

}  // namespace tourgen

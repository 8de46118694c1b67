#include "tourgen/base/diagnostics.h"

namespace tourgen {

std::string quoteUserText(const std::string& text, std::size_t max_chars) {
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size() && i < max_chars; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += c < 0x20 || c == 0x7f ? '?' : static_cast<char>(c);
  }
  if (text.size() > max_chars) out += "...";
  return out + "\"";
}

std::string formatDiagnostic(const Diagnostic& d) {
  std::string out;
  if (!d.file.empty()) {
    out += d.file;
    if (d.line > 0) out += ":" + std::to_string(d.line);
    out += ": ";
  }
  out += d.severity == Severity::Error ? "error: " : "warning: ";
  // One message, one line: no control characters from the data get through.
  for (char c : d.message) out += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;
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

#pragma once
// Diagnostics: the channel for bad input (models, tours, layouts).
// A broken invariant is an assert; bad data is a Diagnostic with file and line;
// a search outcome is a status value of the planner that produced it.
#include <string>
#include <vector>

namespace tourgen {

/// Process exit statuses of the tourgen command (DESIGN.md "Errors").
enum ExitStatus : int {
  kExitOk = 0,
  kExitInternal = 1,    ///< a bug of ours
  kExitBadInput = 2,    ///< a model, tour or layout problem the user can fix
  kExitInfeasible = 3,  ///< the plan cannot be made (says where and when)
};

enum class Severity { Warning, Error };

struct Diagnostic {
  Severity severity = Severity::Error;
  std::string file;  ///< as the user named it; empty when no file is concerned
  int line = 0;      ///< 1-based; 0 when the format gives no line
  std::string message;
};

/// A user-given string for a message: in double quotes, control characters as '?',
/// cut to max_chars with "..." (a URL read from a broken file can be anything).
std::string quoteUserText(const std::string& text, std::size_t max_chars = 80);

/// Formats like a compiler: "FILE:LINE: error: message" (": LINE" left out when 0).
std::string formatDiagnostic(const Diagnostic& d);

/// Collects warnings and errors in the order they were found.
class Diagnostics {
 public:
  void warning(const std::string& file, int line, const std::string& message);
  void error(const std::string& file, int line, const std::string& message);

  bool hasErrors() const { return error_count_ > 0; }
  int errorCount() const { return error_count_; }
  int warningCount() const { return static_cast<int>(items_.size()) - error_count_; }
  const std::vector<Diagnostic>& items() const { return items_; }
  /// The first error, or nullptr when there is none.
  const Diagnostic* firstError() const;
  std::vector<Diagnostic> warnings() const;
  void clear();
  /// Rewrites the line of every item from index `from` on whose file is `file`, through
  /// `line_of` (a front end that parsed a translation of the file: X3D read as VRML97).
  template <class F>
  void remapLines(std::size_t from, const std::string& file, F&& line_of) {
    for (std::size_t i = from; i < items_.size(); ++i)
      if (items_[i].file == file) items_[i].line = line_of(items_[i].line);
  }

 private:
  std::vector<Diagnostic> items_;
  int error_count_ = 0;
};

}  // namespace tourgen

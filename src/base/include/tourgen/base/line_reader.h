#pragma once
// Text lines read with a bound on their length: a line of 1.5 GB (or a comment of that
// length) costs at most the bound in memory, never the line (issue 31, item 3).
#include <cstddef>
#include <istream>
#include <string>

namespace tourgen {

/// The longest line tourgen's CSV readers take (--commands, --guide, guide.csv,
/// camera.csv) [bytes, without the line break]; their rows need under 128.
constexpr std::size_t kMaxCsvLineBytes = 4096;

/// Reads `in` line by line, each at most `max_line_bytes` long.
/// Guarantee: never holds more than max_line_bytes bytes of a line; a longer line is
/// reported as TooLong (at its number) after reading max_line_bytes + 1 of its bytes, and
/// nothing after it is read. Lines end at '\n' (kept out of `line`; a '\r' before it is
/// kept); a last line without '\n' is a line.
class BoundedLineReader {
 public:
  enum class Result { Line, End, TooLong, Error };

  BoundedLineReader(std::istream& in, std::size_t max_line_bytes) : in_(in), max_line_bytes_(max_line_bytes) {}

  /// The next line into `line`: Line, or End after the last one, TooLong (see above) or
  /// Error (the stream failed). After anything but Line every later call returns the same.
  Result next(std::string& line);

  /// The number of the line `next` returned last (1-based; 0 before the first).
  int lineNumber() const { return line_number_; }

 private:
  std::istream& in_;
  std::size_t max_line_bytes_;
  int line_number_ = 0;
  Result stopped_ = Result::Line;  ///< Line while more may follow
};

}  // namespace tourgen

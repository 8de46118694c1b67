#include "tourgen/base/line_reader.h"

#include <streambuf>

namespace tourgen {

BoundedLineReader::Result BoundedLineReader::next(std::string& line) {
  line.clear();
  if (stopped_ != Result::Line) return stopped_;
  std::streambuf* buf = in_.rdbuf();
  if (!buf || !in_.good()) return stopped_ = in_.bad() || !buf ? Result::Error : Result::End;
  bool any = false;
  try {
    for (;;) {
      const std::streambuf::int_type c = buf->sbumpc();
      if (std::streambuf::traits_type::eq_int_type(c, std::streambuf::traits_type::eof())) {
        if (!any) return stopped_ = Result::End;
        ++line_number_;
        stopped_ = Result::End;  // the last line had no line break: it is a line, then the end
        return Result::Line;
      }
      any = true;
      if (c == '\n') break;
      if (line.size() >= max_line_bytes_) {  // this byte would be one past the bound
        ++line_number_;
        line.clear();
        return stopped_ = Result::TooLong;
      }
      line.push_back(static_cast<char>(c));
    }
  } catch (...) {  // a stream buffer that throws (a read error)
    return stopped_ = Result::Error;
  }
  ++line_number_;
  return Result::Line;
}

}  // namespace tourgen

// BoundedLineReader (line_reader.h): lines as getline gives them, and a line over the bound
// reported at its number after reading no more than the bound of it.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tourgen/base/line_reader.h"

namespace tourgen {
namespace {

using Result = BoundedLineReader::Result;

std::vector<std::string> allLines(const std::string& text, std::size_t bound, Result& last, int& last_line) {
  std::istringstream in(text);
  BoundedLineReader r(in, bound);
  std::vector<std::string> lines;
  std::string line;
  while ((last = r.next(line)) == Result::Line) lines.push_back(line);
  last_line = r.lineNumber();
  return lines;
}

TEST(BoundedLineReader, ReadsLinesAsGetlineDoes) {
  Result last;
  int n = 0;
  const auto lines = allLines("a\n\nbc\r\nlast", 8, last, n);
  EXPECT_EQ(last, Result::End);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "a");
  EXPECT_EQ(lines[1], "");
  EXPECT_EQ(lines[2], "bc\r");  // a '\r' is the caller's to drop
  EXPECT_EQ(lines[3], "last");
  EXPECT_EQ(n, 4);
  EXPECT_TRUE(allLines("", 8, last, n).empty());
  EXPECT_EQ(last, Result::End);
  EXPECT_EQ(allLines("x\n", 8, last, n).size(), 1u);  // a final line break ends the last line, no empty one after it
}

TEST(BoundedLineReader, ALineOverTheBoundIsTooLongAtItsNumberAndNothingAfterIsRead) {
  Result last;
  int n = 0;
  // Exactly the bound is a line; one byte more is not, with or without a line break.
  EXPECT_EQ(allLines(std::string(8, 'x') + "\n", 8, last, n).size(), 1u);
  EXPECT_EQ(last, Result::End);
  const auto lines = allLines("ok\n" + std::string(9, 'x') + "\nnever\n", 8, last, n);
  EXPECT_EQ(last, Result::TooLong);
  EXPECT_EQ(n, 2);
  ASSERT_EQ(lines.size(), 1u);
  allLines(std::string(9, 'x'), 8, last, n);
  EXPECT_EQ(last, Result::TooLong);
  EXPECT_EQ(n, 1);
  // Reading stops after bound + 1 bytes of the long line: the rest stays in the stream.
  std::istringstream in(std::string(100, 'x') + "\nafter\n");
  BoundedLineReader r(in, 10);
  std::string line;
  EXPECT_EQ(r.next(line), Result::TooLong);
  EXPECT_TRUE(line.empty());
  EXPECT_EQ(in.tellg(), 11);
  EXPECT_EQ(r.next(line), Result::TooLong);  // and stays so
}

}  // namespace
}  // namespace tourgen

#pragma once
// Internal: the tokens of VRML97, VRML 1.0 / Inventor ASCII and classic X3D text — words,
// "strings", braces and brackets — with their lines and byte ranges. Commas and # comments
// are blanks (a header line is such a comment). Shared by the classic X3D reader
// (x3d_classic.h) and the lenient pre-pass (vrml_lenient.h).
#include <cctype>
#include <cstddef>
#include <string>
#include <vector>

namespace tourgen::vrml_text {

struct Token {
  enum Kind { Word, String, LBrace, RBrace, LBracket, RBracket, End, Bad } kind = End;
  std::string text;  ///< a word, or a string's characters as written (escapes kept); Bad: why
  int line = 0;
  std::size_t begin = 0, end = 0;  ///< its bytes in the text ([begin, end), quotes included)
};

/// One token at a time; peek(k) looks k tokens ahead without moving (the tokens it lexes
/// are kept for next(), so each is lexed once).
class Lexer {
 public:
  explicit Lexer(const std::string& text) : s(text) {}

  Token next() {
    if (ahead_.empty()) return lexOne();
    Token t = std::move(ahead_.front());
    ahead_.erase(ahead_.begin());
    return t;
  }
  const Token& peek(int k = 1) {
    while (static_cast<int>(ahead_.size()) < k) ahead_.push_back(lexOne());
    return ahead_[static_cast<std::size_t>(k - 1)];
  }
  /// Moves to byte `offset` (before any token is read): the header line is skipped so.
  void startAt(std::size_t offset) { at = offset; }

 private:
  Token lexOne() {
    for (;;) {
      while (at < s.size() && (std::isspace(static_cast<unsigned char>(s[at])) || s[at] == ',')) {
        if (s[at] == '\n') ++line;
        ++at;
      }
      if (at < s.size() && s[at] == '#') {
        while (at < s.size() && s[at] != '\n') ++at;
        continue;
      }
      break;
    }
    Token t;
    t.line = line;
    t.begin = t.end = at;
    if (at >= s.size()) return t;
    const char c = s[at];
    if (c == '{' || c == '}' || c == '[' || c == ']') {
      t.kind = c == '{' ? Token::LBrace : c == '}' ? Token::RBrace : c == '[' ? Token::LBracket : Token::RBracket;
      t.end = ++at;
      return t;
    }
    if (c == '"') {
      ++at;
      const std::size_t from = at;
      while (at < s.size() && s[at] != '"') {
        if (s[at] == '\\' && at + 1 < s.size()) ++at;
        if (s[at] == '\n') ++line;
        ++at;
      }
      if (at >= s.size()) {
        t.kind = Token::Bad;
        t.text = "a string opened here is not closed (a \" is missing)";
        return t;
      }
      t.kind = Token::String;
      t.text = s.substr(from, at - from);
      t.end = ++at;
      return t;
    }
    const std::size_t from = at;
    while (at < s.size()) {
      const char d = s[at];
      if (std::isspace(static_cast<unsigned char>(d)) || d == ',' || d == '#' || d == '"' || d == '{' || d == '}' ||
          d == '[' || d == ']')
        break;
      ++at;
    }
    t.kind = Token::Word;
    t.text = s.substr(from, at - from);
    t.end = at;
    return t;
  }

  const std::string& s;
  std::size_t at = 0;
  int line = 1;
  std::vector<Token> ahead_;  // lexed by peek(), not yet taken by next()
};

/// A word that is (part of) a field value: a number, TRUE or FALSE.
inline bool isValueWord(const std::string& w) {
  if (w == "TRUE" || w == "FALSE" || w == "true" || w == "false") return true;
  const char c = w.empty() ? 0 : w[0];
  return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
}

/// VRML97's and X3D's interface keywords (PROTO, EXTERNPROTO and Script fields).
inline bool isAccessKeyword(const std::string& w) {
  return w == "field" || w == "exposedField" || w == "eventIn" || w == "eventOut" || w == "initializeOnly" ||
         w == "inputOutput" || w == "inputOnly" || w == "outputOnly";
}

}  // namespace tourgen::vrml_text

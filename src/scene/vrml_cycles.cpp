// The text checks a VRML file passes before Coin parses it: nesting depth, a USE inside
// its own DEF, PROTO cycles, and the nodes its PROTO instances would make. See vrml_cycles.h.
#include "vrml_cycles.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <filesystem>
#include <functional>
#include <string_view>
#include <utility>
#include <vector>

#include "loaders.h"
#include "vrml_tokens.h"

namespace fs = std::filesystem;

namespace tourgen {

std::string withoutCommentsAndStrings(std::string t) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '#') {
      while (i < t.size() && t[i] != '\n') t[i++] = ' ';
    } else if (t[i] == '"') {
      t[i++] = ' ';
      for (; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] == '\\' && i + 1 < t.size()) t[i++] = ' ';
        if (t[i] != '\n') t[i] = ' ';
      }
      if (i < t.size()) t[i] = ' ';
    }
  }
  return t;
}

int lineBeyondNesting(const std::string& t, int limit) {
  int depth = 0, line = 1;
  for (const char c : t) {
    if (c == '\n') ++line;
    else if (c == '{' || c == '[') {
      if (++depth > limit) return line;
    } else if (c == '}' || c == ']') {
      depth = std::max(0, depth - 1);
    }
  }
  return 0;
}

std::string useInsideItsOwnDef(const std::string& t, int& line_out, std::vector<ScriptBackReference>* back_references) {
  // A USE names the latest DEF of that name (a name may be DEF'd again, even inside
  // itself: Castle's graz.wrl); it is a cycle only when that DEF's node is still open.
  // Words are views of the text: only DEF and USE names are kept (a file is mostly numbers).
  struct Open {
    std::string_view name;
    long serial;  // which DEF of the name
    int depth;    // its brace depth
  };
  std::vector<Open> open;
  std::map<std::string_view, long> latest;  // name -> serial of its latest DEF
  long serials = 0;
  std::string_view pending;                 // a DEF name whose '{' is still to come
  int depth = 0, line = 1;
  std::string_view previous;                // the word before this one
  std::size_t previous_begin = 0;           // its offset
  // A Script's own declaration in a node body: `access TYPE NAME value`, followed so far
  // as to know whether its value is a reference (an SFNode/MFNode field's USE).
  std::vector<char> brackets;               // the open '{' and '[', innermost last
  int declaration = 0;                      // 0 none; 1 its type, 2 its name, 3 its value is next
  bool use_is_reference = false;            // the USE just read is a Script field's value
  std::size_t reference_list = 0;           // brackets.size() inside a Script field's [ list ] (0: none)
  const std::string_view text(t);
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c == '{' || c == '[') {
      if (c == '[' && declaration == 3) reference_list = brackets.size() + 1;
      declaration = 0;
      brackets.push_back(c);
    } else if (c == '}' || c == ']') {
      if (!brackets.empty()) brackets.pop_back();
      if (brackets.size() < reference_list) reference_list = 0;
      declaration = 0;
    }
    if (c == '{') {
      ++depth;
      if (!pending.empty()) open.push_back({pending, latest[pending], depth}), pending = {};
    } else if (c == '}') {
      if (!open.empty() && open.back().depth == depth) open.pop_back();
      --depth;
    }
    if (std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == '{' || c == '}' || c == '[' || c == ']') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) && text[j] != ',' && text[j] != '{' &&
           text[j] != '}' && text[j] != '[' && text[j] != ']')
      ++j;
    const std::string_view word = text.substr(i, j - i);
    if (previous == "DEF") {
      pending = word;
      latest[word] = ++serials;
    }
    if (previous == "USE") {
      const bool reference =
          use_is_reference || (reference_list > 0 && brackets.size() == reference_list && brackets.back() == '[');
      use_is_reference = false;
      auto it = latest.find(word);
      if (it != latest.end())
        for (const Open& o : open)
          if (o.name == word && o.serial == it->second) {
            if (reference && back_references) {
              back_references->push_back({previous_begin, j, reference_list > 0});
              break;
            }
            line_out = line;
            return std::string(word);
          }
    } else if (declaration == 3) {
      use_is_reference = word == "USE";
      declaration = 0;
    } else if (declaration == 2) {
      declaration = 3;
    } else if (declaration == 1) {
      declaration = word == "SFNode" || word == "MFNode" ? 2 : 0;
    } else if (!brackets.empty() && brackets.back() == '{' && previous != "USE" && previous != "DEF" &&
               (word == "field" || word == "exposedField" || word == "initializeOnly" || word == "inputOutput")) {
      declaration = 1;  // events have no value
    }
    previous = word;
    previous_begin = i;
    i = j;
  }
  return "";
}

ProtoUses protoUses(const std::string& t) {
  // Its words and braces.
  struct Tok {
    std::string text;
    int line;
  };
  std::vector<Tok> toks;
  int line = 1;
  auto idStart = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  auto idChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') ++line;
    else if (c == '{' || c == '}' || c == '[' || c == ']') toks.push_back({std::string(1, c), line});
    else if (idStart(c)) {
      std::size_t j = i;
      while (j < t.size() && idChar(t[j])) ++j;
      toks.push_back({t.substr(i, j - i), line});
      i = j - 1;
    }
  }
  ProtoUses out;
  // Where each PROTO's declaration ends (the token after its body's '}'), by its start.
  std::map<std::size_t, std::size_t> span_end;
  for (std::size_t k = 0; k + 1 < toks.size(); ++k) {
    if (toks[k].text != "PROTO") continue;
    const std::string name = toks[k + 1].text;
    std::size_t m = k + 2;
    int depth = 0;
    // The interface [ … ] (its SFNode defaults count as the PROTO's), then the body { … }.
    std::map<std::string, double> used;
    for (; m < toks.size(); ++m) {
      if (toks[m].text == "[") ++depth;
      else if (toks[m].text == "]" && --depth == 0) break;
      else if (m + 1 < toks.size() && toks[m + 1].text == "{") used[toks[m].text] += 1;
    }
    if (m + 1 >= toks.size() || toks[m + 1].text != "{") continue;
    depth = 0;
    std::size_t q = m + 1;
    for (; q < toks.size(); ++q) {
      if (toks[q].text == "{") ++depth;
      else if (toks[q].text == "}" && --depth == 0) break;
      else if (q + 1 < toks.size() && toks[q + 1].text == "{" && toks[q].text != "PROTO") used[toks[q].text] += 1;
    }
    out.uses[name] = std::move(used);
    out.declared_at.emplace(name, toks[k].line);
    span_end[k] = q + 1;
  }
  for (std::size_t k = 0; k < toks.size(); ++k) {
    auto span = span_end.find(k);
    if (span != span_end.end()) {
      k = span->second - 1;  // past this PROTO (and those nested in it)
      continue;
    }
    if (k + 1 < toks.size() && toks[k + 1].text == "{" && toks[k].text != "PROTO") out.top[toks[k].text] += 1;
  }
  return out;
}

std::string protoCycle(const ProtoUses& p, int& line_out) {
  // A cycle among the PROTOs (depth-first, colours).
  std::map<std::string, int> colour;  // 0 new, 1 on the path, 2 done
  std::vector<std::string> path;
  std::string found;
  std::function<bool(const std::string&)> visit = [&](const std::string& v) -> bool {
    colour[v] = 1;
    path.push_back(v);
    for (const auto& [w, count] : p.uses.at(v)) {
      if (!p.uses.count(w)) continue;  // a built-in node type
      if (colour[w] == 1) {
        const auto from = std::find(path.begin(), path.end(), w);
        for (auto it = from; it != path.end(); ++it) found += *it + " -> ";
        found += w;
        line_out = p.declared_at.at(w);
        return true;
      }
      if (colour[w] == 0 && visit(w)) return true;
    }
    path.pop_back();
    colour[v] = 2;
    return false;
  };
  for (const auto& [name, used] : p.uses)
    if (colour[name] == 0 && visit(name)) return found;
  return "";
}

double protoExpansionNodes(const ProtoUses& p, const std::map<std::string, double>& external, std::string& largest,
                           double& largest_nodes) {
  std::map<std::string, double> nodes;  // PROTO -> nodes one instance creates
  auto instanceNodes = [&](const std::string& type) -> double {  // what one instance of `type` adds below itself
    auto it = nodes.find(type);
    if (it != nodes.end()) return it->second;
    auto e = external.find(type);
    return e != external.end() ? e->second : 0.0;
  };
  // Post-order without recursion (a file may chain thousands of PROTOs).
  for (const auto& [name, used] : p.uses) {
    std::vector<std::pair<std::string, bool>> stack{{name, false}};
    while (!stack.empty()) {
      auto [v, expanded] = stack.back();
      if (nodes.count(v)) {
        stack.pop_back();
        continue;
      }
      const auto& uses = p.uses.at(v);
      if (!expanded) {
        stack.back().second = true;
        for (const auto& [w, count] : uses)
          if (p.uses.count(w) && !nodes.count(w)) stack.push_back({w, false});
        continue;
      }
      stack.pop_back();
      double sum = 0;
      for (const auto& [w, count] : uses) sum += count * (1 + instanceNodes(w));
      nodes[v] = sum;
    }
  }
  largest_nodes = 0;
  for (const auto& [name, n] : nodes)
    if (n > largest_nodes) largest = name, largest_nodes = n;
  for (const auto& [name, n] : external)
    if (n > largest_nodes) largest = name, largest_nodes = n;
  double total = 0;
  for (const auto& [type, count] : p.top) total += count * instanceNodes(type);
  return total;
}

std::map<std::string, double> externProtoNodes(const std::string& bytes, const std::string& path, const AssetRoot& root) {
  std::map<std::string, double> out;
  if (bytes.find("EXTERNPROTO") == std::string::npos) return out;
  const fs::path dir = fs::path(path).parent_path();
  vrml_text::Lexer lex(bytes);
  for (vrml_text::Token t = lex.next(); t.kind != vrml_text::Token::End && t.kind != vrml_text::Token::Bad; t = lex.next()) {
    if (t.kind != vrml_text::Token::Word || t.text != "EXTERNPROTO") continue;
    const vrml_text::Token name = lex.next();
    if (name.kind != vrml_text::Token::Word || lex.peek().kind != vrml_text::Token::LBracket) continue;
    for (int depth = 0;;) {  // the interface [ … ]
      const vrml_text::Token i = lex.next();
      if (i.kind == vrml_text::Token::End || i.kind == vrml_text::Token::Bad) return out;
      if (i.kind == vrml_text::Token::LBracket) ++depth;
      else if (i.kind == vrml_text::Token::RBracket && --depth == 0) break;
    }
    std::vector<std::string> urls;
    if (lex.peek().kind == vrml_text::Token::String) {
      urls.push_back(lex.next().text);
    } else if (lex.peek().kind == vrml_text::Token::LBracket) {
      lex.next();
      while (lex.peek().kind == vrml_text::Token::String) urls.push_back(lex.next().text);
    }
    for (const std::string& url : urls) {
      const std::string local = localPathOfUrl(url, dir);
      if (local.empty() || !root.contains(local) || !notARegularFile(local).empty()) continue;
      std::string text, why;
      if (!readFileMaybeGzip(local, text, why)) break;
      const ProtoUses theirs = protoUses(withoutCommentsAndStrings(text));
      const std::size_t hash = url.find('#');
      std::string wanted = hash == std::string::npos ? std::string() : url.substr(hash + 1);
      if (wanted.empty() && !theirs.declared_at.empty()) {  // the first PROTO of the file
        int first_line = INT_MAX;
        for (const auto& [proto, line] : theirs.declared_at)
          if (line < first_line) first_line = line, wanted = proto;
      }
      ProtoUses one = theirs;
      one.top.clear();
      one.top[wanted] = 1;
      std::string unused;
      double unused_nodes = 0;
      if (theirs.uses.count(wanted)) out[name.text] = protoExpansionNodes(one, {}, unused, unused_nodes);
      break;
    }
  }
  return out;
}

}  // namespace tourgen

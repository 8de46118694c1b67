// The lenient pre-pass (vrml_lenient.h): a walk over the tokens of vrml_tokens.h that
// follows statements, nodes and field values, and records the byte ranges to blank.
#include "vrml_lenient.h"

#include <algorithm>
#include <array>
#include <cctype>

#include "vrml_tokens.h"

namespace tourgen {
namespace {

using vrml_text::Lexer;
using vrml_text::Token;

/// The kind of a value of a declared field type (PROTO, EXTERNPROTO, Script).
VrmlValue valueOfType(const std::string& type) {
  if (type == "SFNode") return VrmlValue::Node;
  if (type == "MFNode") return VrmlValue::Nodes;
  if (type == "SFString" || type == "MFString") return VrmlValue::Text;
  return VrmlValue::Other;
}

bool allCaps(const std::string& w) {
  if (w.empty() || !std::isupper(static_cast<unsigned char>(w[0]))) return false;
  for (char c : w)
    if (!(std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'))
      return false;
  return true;
}

struct Pass {
  std::string& text;
  const VrmlVocabulary& vocab;
  int max_depth;
  LenientReport& report;
  Lexer lex;
  std::vector<std::pair<std::size_t, std::size_t>> blanks;      // byte ranges to blank
  std::vector<std::size_t> nulls;                                // blanked ranges that read NULL
  std::map<std::string, std::map<std::string, VrmlValue>> protos;  // PROTO / EXTERNPROTO -> fields
  std::set<std::string> missing_protos;                          // EXTERNPROTOs not found
  std::set<std::string> removed_defs;                            // DEF names of removed nodes
  bool children_next = false;  // the next node() stands in a grouping field (taken and reset by it)
  bool broken = false;                                           // malformed: stop here
  struct Rewrite {
    std::size_t from, to;
    std::string text;
  };
  std::vector<Rewrite> rewrites;  // EXTERNPROTOs of built-in nodes, written as PROTOs (applied last)

  static void count(LenientReport::Count& c, int line) {
    if (c.count++ == 0) c.first_line = line;
  }
  bool stop() {
    broken = true;
    return false;
  }
  void blank(std::size_t from, std::size_t to) { blanks.push_back({from, to}); }

  /// The field's value kind: from the file's prototype, or the vocabulary.
  VrmlValue fieldKind(const std::string& type, const std::string& field) const {
    auto p = protos.find(type);
    if (p == protos.end()) return vocab.fieldOf(type, field);
    auto f = p->second.find(field);
    return f == p->second.end() ? VrmlValue::Unknown : f->second;
  }
  /// An eventIn or eventOut named after a field (set_x, x_changed), as IS may connect it.
  bool knownEvent(const std::string& type, const std::string& name) const {
    if (name.rfind("set_", 0) == 0 && fieldKind(type, name.substr(4)) != VrmlValue::Unknown) return true;
    const std::string suffix = "_changed";
    return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
           fieldKind(type, name.substr(0, name.size() - suffix.size())) != VrmlValue::Unknown;
  }

  /// Steps over balanced { } and [ ] from an opening token already read; the end offset.
  bool skipBalanced(std::size_t& end, std::vector<std::string>* defs) {
    int depth = 1;
    std::string previous;
    while (depth > 0) {
      const Token t = lex.next();
      if (t.kind == Token::End || t.kind == Token::Bad) return stop();
      if (t.kind == Token::LBrace || t.kind == Token::LBracket) ++depth;
      if (t.kind == Token::RBrace || t.kind == Token::RBracket) --depth;
      if (defs && t.kind == Token::Word && previous == "DEF") defs->push_back(t.text);
      previous = t.kind == Token::Word ? t.text : std::string();
      end = t.end;
    }
    return true;
  }

  /// Steps over a value of kind `kind` (Unknown: guessed from its shape); sets its end
  /// offset (unchanged when the field has no value before the next field).
  bool skipValue(const std::string& type, VrmlValue kind, std::size_t& end, int depth) {
    const Token t = lex.peek();
    if (t.kind == Token::Bad) return stop();
    if (t.kind == Token::LBracket) {
      lex.next();
      return skipBalanced(end, nullptr);
    }
    if (t.kind == Token::String) {
      end = lex.next().end;
      return true;
    }
    if (t.kind != Token::Word) return true;  // no value (the body ends)
    const bool node_like = t.text == "NULL" || t.text == "USE" || t.text == "DEF" || lex.peek(2).kind == Token::LBrace;
    if (kind == VrmlValue::Unknown && node_like) {
      bool removed = false;
      return node(depth + 1, false, removed, end, true);
    }
    if (t.text[0] == '(') {  // a bit mask: ( A | B )
      for (;;) {
        const Token w = lex.next();
        if (w.kind != Token::Word) return stop();
        end = w.end;
        if (w.text.back() == ')') return true;
      }
    }
    if (vrml_text::isValueWord(t.text)) {
      while (lex.peek().kind == Token::Word && vrml_text::isValueWord(lex.peek().text)) end = lex.next().end;
      return true;
    }
    if (kind == VrmlValue::Word || kind == VrmlValue::Text ||
        (kind == VrmlValue::Unknown && allCaps(t.text) && fieldKind(type, t.text) == VrmlValue::Unknown)) {
      end = lex.next().end;
      return true;
    }
    return true;  // the next word is the next field: this one had no value
  }

  /// One node (or NULL / USE); `removed` when it was blanked (a USE of a removed node, or a
  /// node of an unknown type), `end` its last byte. `inside_removed`: the caller blanks it
  /// as part of a larger range (an unknown field's value): only stepped over, its DEF names
  /// noted, nothing counted.
  bool node(int depth, bool in_geometry, bool& removed, std::size_t& end, bool inside_removed = false) {
    removed = false;
    const bool in_children = std::exchange(children_next, false);
    Token t = lex.next();
    if (t.kind != Token::Word) return stop();
    const std::size_t begin = t.begin;
    end = t.end;
    if (depth > max_depth) return stop();
    if (t.text == "NULL") return true;
    if (t.text == "USE") {
      const Token name = lex.next();
      if (name.kind != Token::Word) return stop();
      end = name.end;
      removed = removed_defs.count(name.text) > 0;
      if (removed && !inside_removed) {  // a USE of a removed node goes too, counted
        blank(begin, end);
        count(report.uses, t.line);
      }
      return true;
    }
    std::string def;
    if (t.text == "DEF") {
      const Token name = lex.next();
      if (name.kind != Token::Word) return stop();
      def = name.text;
      t = lex.next();
      if (t.kind != Token::Word) return stop();
    }
    const Token open = lex.next();
    if (open.kind != Token::LBrace) return stop();
    const std::string& type = t.text;
    const bool known = protos.count(type) > 0 || (!missing_protos.count(type) && vocab.knowsNode(type) &&
                                                  !vocab.leftOutSilently(type));
    const bool non_child = in_children && known && !protos.count(type) && !vocab.isChildNode(type);
    if (known && !inside_removed && !non_child) {
      if (!def.empty()) removed_defs.erase(def);  // a name DEF'd again
      return body(type, depth, end);
    }
    std::vector<std::string> defs;
    if (!def.empty()) defs.push_back(def);
    if (!skipBalanced(end, &defs)) return false;
    for (const std::string& d : defs) removed_defs.insert(d);
    if (inside_removed) return true;
    removed = true;
    blank(begin, end);
    if (non_child) {
      count(report.non_children[type], t.line);
      return true;
    }
    if (vocab.leftOutSilently(type) && !missing_protos.count(type)) return true;
    if (missing_protos.count(type)) ++report.extern_protos[type].count;  // its line: the declaration's
    else count(report.nodes[type], t.line);
    if (in_geometry) count(report.geometry[type], t.line);
    return true;
  }

  /// A node's fields (and, in VRML 1.0 and Inventor, its children), after its '{'.
  bool body(const std::string& type, int depth, std::size_t& end) {
    // An Inventor node that declares its own fields: Coin reads it as it is.
    if (lex.peek().kind == Token::Word && lex.peek().text == "fields" && lex.peek(2).kind == Token::LBracket)
      return skipBalanced(end, nullptr);
    for (;;) {
      const Token f = lex.peek();
      if (f.kind == Token::RBrace) {
        end = lex.next().end;
        return true;
      }
      if (f.kind != Token::Word) return stop();
      const Token after = lex.peek(2);
      std::size_t stop_at = f.end;
      if (f.text == "DEF" || f.text == "USE" || after.kind == Token::LBrace) {  // a child node (VRML 1.0)
        bool removed = false;
        if (!node(depth + 1, false, removed, stop_at)) return false;
        continue;
      }
      if (f.text == "ROUTE") {
        if (!route()) return false;
        continue;
      }
      if (f.text == "PROTO" || f.text == "EXTERNPROTO") {
        lex.next();
        if (!(f.text == "PROTO" ? proto(depth) : externProto(f))) return false;
        continue;
      }
      lex.next();
      if (vrml_text::isAccessKeyword(f.text)) {  // a Script's own field
        if (!declaration(f, true, depth, nullptr)) return false;
        continue;
      }
      if (after.kind == Token::Word && after.text == "IS") {
        lex.next();
        const Token target = lex.next();
        if (target.kind != Token::Word) return stop();
        if (fieldKind(type, f.text) == VrmlValue::Unknown && !knownEvent(type, f.text)) {
          blank(f.begin, target.end);
          count(report.fields[{type, f.text}], f.line);
        }
        continue;
      }
      const VrmlValue kind = fieldKind(type, f.text);
      if (kind == VrmlValue::Node) {
        bool removed = false;
        std::size_t node_end = f.end;
        if (lex.peek().kind == Token::LBracket) {  // written as a list of one
          lex.next();
          if (!nodeList(depth, f.text == "geometry", node_end, f.text == "proxy")) return false;
          continue;
        }
        children_next = f.text == "proxy";
        if (!node(depth + 1, f.text == "geometry", removed, node_end)) return false;
        if (removed) blank(f.begin, node_end);  // the field takes its default (NULL)
        continue;
      }
      if (kind == VrmlValue::Nodes) {
        const bool grouping = f.text == "children" || f.text == "choice" || f.text == "level";
        if (lex.peek().kind == Token::LBracket) {
          lex.next();
          std::size_t list_end = f.end;
          if (!nodeList(depth, false, list_end, grouping)) return false;
          continue;
        }
        bool removed = false;
        std::size_t node_end = f.end;
        children_next = grouping;
        if (!node(depth + 1, false, removed, node_end)) return false;
        if (removed) blank(f.begin, node_end);
        continue;
      }
      if (!skipValue(type, kind, stop_at, depth)) return false;
      if (kind == VrmlValue::Unknown) {
        blank(f.begin, stop_at);
        count(report.fields[{type, f.text}], f.line);
      }
    }
  }

  /// The nodes of a [ list ] after its '['; each unknown one blanked on its own, and in a
  /// grouping field (`grouping`) each that is no child node.
  bool nodeList(int depth, bool in_geometry, std::size_t& end, bool grouping = false) {
    for (;;) {
      const Token t = lex.peek();
      if (t.kind == Token::RBracket) {
        end = lex.next().end;
        return true;
      }
      if (t.kind != Token::Word) return stop();
      bool removed = false;
      children_next = grouping;
      if (!node(depth + 1, in_geometry, removed, end)) return false;
    }
  }

  /// `access type name [value | IS name]` (PROTO, EXTERNPROTO, Script interfaces). Inside
  /// a PROTO body a Script's declaration of any access, events included, may end in
  /// `IS name` instead of a value.
  bool declaration(const Token& access, bool with_value, int depth, std::map<std::string, VrmlValue>* fields) {
    const Token type = lex.next(), name = lex.next();
    if (type.kind != Token::Word || name.kind != Token::Word) return stop();
    if (fields) (*fields)[name.text] = valueOfType(type.text);
    if (with_value && lex.peek().kind == Token::Word && lex.peek().text == "IS") {
      lex.next();
      return lex.next().kind == Token::Word || stop();
    }
    const bool valued = with_value && access.text != "eventIn" && access.text != "eventOut" &&
                        access.text != "inputOnly" && access.text != "outputOnly";
    if (!valued) return true;
    const VrmlValue kind = valueOfType(type.text);
    std::size_t end = name.end;
    if (kind == VrmlValue::Node || kind == VrmlValue::Nodes) {
      bool removed = false;
      if (lex.peek().kind == Token::LBracket) {
        lex.next();
        return nodeList(depth, false, end);
      }
      const std::size_t begin = lex.peek().begin;
      if (!node(depth + 1, false, removed, end)) return false;
      if (removed && end - begin >= 4) nulls.push_back(begin);  // an unknown default: NULL instead
      return true;
    }
    return skipValue("", kind, end, depth);
  }

  /// A PROTO's (`with_values`) or EXTERNPROTO's [ declarations ], their fields' kinds noted.
  bool interfaceDeclarations(bool with_values, int depth, std::map<std::string, VrmlValue>& fields,
                             std::vector<std::array<std::string, 3>>* listed = nullptr) {
    if (lex.next().kind != Token::LBracket) return false;
    for (;;) {
      const Token t = lex.next();
      if (t.kind == Token::RBracket) return true;
      if (t.kind != Token::Word || !vrml_text::isAccessKeyword(t.text)) return false;
      if (listed) listed->push_back({t.text, lex.peek().text, lex.peek(2).text});  // access, type, name
      if (!declaration(t, with_values, depth, &fields)) return false;
    }
  }

  /// PROTO name [ declarations ] { body }
  bool proto(int depth) {
    const Token name = lex.next();
    std::map<std::string, VrmlValue> fields;
    if (name.kind != Token::Word || !interfaceDeclarations(true, depth, fields)) return stop();
    protos.emplace(name.text, fields);  // declared twice: Coin keeps the first
    missing_protos.erase(name.text);
    if (lex.next().kind != Token::LBrace) return stop();
    return statements(depth + 1, true);
  }

  /// EXTERNPROTO name [ declarations ] urls: kept when a URL names a local file; else,
  /// when a URN names a built-in node, rewritten as a PROTO whose body is that node, its
  /// fields given by IS (their defaults the node's own); blanked otherwise, and its
  /// instances with it.
  bool externProto(const Token& keyword) {
    const Token name = lex.next();
    std::map<std::string, VrmlValue> fields;
    std::vector<std::array<std::string, 3>> listed;
    if (name.kind != Token::Word || !interfaceDeclarations(false, 0, fields, &listed)) return stop();
    std::vector<std::string> urls;
    std::size_t end = 0;
    Token u = lex.next();
    if (u.kind == Token::String) {
      urls.push_back(u.text);
      end = u.end;
    } else if (u.kind == Token::LBracket) {
      for (;;) {
        u = lex.next();
        if (u.kind == Token::RBracket) break;
        if (u.kind != Token::String) return stop();
        urls.push_back(u.text);
      }
      end = u.end;
    } else {
      return stop();
    }
    if (vocab.externProtoFound(urls)) {
      protos[name.text] = fields;
      missing_protos.erase(name.text);
      return true;
    }
    if (const std::string type = builtInOfUrns(urls); !type.empty()) {  // a URN naming a built-in node
      std::string body = "PROTO " + name.text + " [";
      std::string is;
      for (const auto& [access, value_type, field] : listed) {
        const bool valued = access == "field" || access == "exposedField";
        const std::string value = valued ? vocab.fieldDefault(type, field) : "";
        if (valued && value.empty()) {  // a field the node has not: not carried, its values ignored
          fields.erase(field);
          count(report.fields[{type, field}], keyword.line);
          continue;
        }
        body += " " + access + " " + value_type + " " + field + (valued ? " " + value : "");
        if (valued) is += " " + field + " IS " + field;  // events: not connected (nothing runs)
      }
      body += " ] { " + type + " {" + is + " } }";
      const std::size_t lines = static_cast<std::size_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(keyword.begin),
                                                                   text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
      rewrites.push_back({keyword.begin, end, body + std::string(lines, '\n')});
      protos[name.text] = fields;
      missing_protos.erase(name.text);
      return true;
    }
    protos.erase(name.text);
    missing_protos.insert(name.text);
    LenientReport::Count& c = report.extern_protos[name.text];
    if (c.first_line == 0) c.first_line = keyword.line;
    blank(keyword.begin, end);
    return true;
  }

  /// The built-in node type the first URN of `urls` that names one names
  /// ("urn:web3d:vrml97:node:Transform", "urn:web3d:x3d:node:Transform"): "" when none does.
  std::string builtInOfUrns(const std::vector<std::string>& urls) const {
    for (const std::string& url : urls)
      for (const char* prefix : {"urn:web3d:vrml97:node:", "urn:web3d:x3d:node:"}) {
        const std::string p = prefix;
        if (url.rfind(p, 0) != 0) continue;
        const std::string type = url.substr(p.size());
        if (!type.empty() && !protos.count(type) && vocab.knowsNode(type)) return type;
      }
    return "";
  }

  /// ROUTE a.b TO c.d: blanked when it names a removed node.
  bool route() {
    const Token keyword = lex.next();
    const Token from = lex.next(), to_kw = lex.next(), to = lex.next();
    if (from.kind != Token::Word || to_kw.kind != Token::Word || to.kind != Token::Word) return stop();
    auto nodeOf = [](const std::string& s) { return s.substr(0, s.find('.')); };
    if (removed_defs.count(nodeOf(from.text)) || removed_defs.count(nodeOf(to.text))) blank(keyword.begin, to.end);
    return true;
  }

  /// X3D's IMPORT a.b [AS c] and EXPORT a [AS b] in a VRML97 file: Coin has neither.
  bool importExport() {
    const Token keyword = lex.next();
    Token last = lex.next();
    if (last.kind != Token::Word) return stop();
    if (lex.peek().kind == Token::Word && lex.peek().text == "AS") {
      lex.next();
      last = lex.next();
      if (last.kind != Token::Word) return stop();
    }
    blank(keyword.begin, last.end);
    count(report.statements[keyword.text], keyword.line);
    return true;
  }

  /// Statements to the end of the text, or (`in_body`) to the '}' of a PROTO body.
  bool statements(int depth, bool in_body) {
    if (depth > max_depth) return stop();
    for (;;) {
      const Token t = lex.peek();
      if (t.kind == Token::End) return !in_body || stop();
      if (t.kind == Token::RBrace && in_body) {
        lex.next();
        return true;
      }
      if (t.kind != Token::Word) return stop();
      if (t.text == "PROTO" || t.text == "EXTERNPROTO") {
        lex.next();
        if (!(t.text == "PROTO" ? proto(depth) : externProto(t))) return false;
        continue;
      }
      if (t.text == "ROUTE") {
        if (!route()) return false;
        continue;
      }
      if (t.text == "IMPORT" || t.text == "EXPORT") {
        if (!importExport()) return false;
        continue;
      }
      bool removed = false;
      std::size_t end = 0;
      if (!node(depth, false, removed, end)) return false;
    }
  }
};

}  // namespace

int LenientReport::geometryNodes() const {
  int n = 0;
  for (const auto& [type, c] : geometry) n += c.count;
  return n;
}

void stripUnknownVrml(std::string& text, const VrmlVocabulary& vocab, int max_depth, LenientReport& report) {
  Pass pass{text, vocab, max_depth, report, Lexer(text), {}, {}, {}, {}, {}, false, false, {}};
  // The header line is a comment to the lexer; the walk starts after it.
  pass.statements(0, false);
  for (const auto& [from, to] : pass.blanks)
    for (std::size_t i = from; i < to && i < text.size(); ++i)
      if (text[i] != '\n') text[i] = ' ';
  for (std::size_t at : pass.nulls) text.replace(at, 4, "NULL");
  // Last, from the end (the offsets before each stay true): EXTERNPROTOs of built-in nodes.
  for (auto r = pass.rewrites.rbegin(); r != pass.rewrites.rend(); ++r) text.replace(r->from, r->to - r->from, r->text);
}

}  // namespace tourgen

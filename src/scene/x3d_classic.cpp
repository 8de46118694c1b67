// Classic X3D -> X3D XML (x3d_classic.h). The tokens of vrml_tokens.h and a recursive
// parser that writes the XML as pieces: a node's start tag is filled in once its fields
// are read, after its child elements have been written, so nothing is copied twice.
#include "x3d_classic.h"

#include <cctype>
#include <cstdlib>
#include <map>
#include <optional>
#include <vector>

#include "tourgen/base/xml_text.h"
#include "references.h"
#include "vrml_tokens.h"
#include "x3d_tables.h"

namespace tourgen {
namespace {

using vrml_text::isAccessKeyword;
using vrml_text::isValueWord;
using vrml_text::Lexer;
using vrml_text::Token;


/// A string's characters with its escapes (\" and \\) undone.
std::string unescaped(std::string_view raw) {
  std::string o;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '\\' && i + 1 < raw.size()) ++i;
    o += raw[i];
  }
  return o;
}

bool isName(const std::string& w) {
  if (w.empty() || !(std::isalpha(static_cast<unsigned char>(w[0])) || w[0] == '_')) return false;
  for (char c : w)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

/// X3D's accessType for a classic (or VRML97) interface keyword.
const char* accessType(const std::string& w) {
  if (w == "field" || w == "initializeOnly") return "initializeOnly";
  if (w == "eventIn" || w == "inputOnly") return "inputOnly";
  if (w == "eventOut" || w == "outputOnly") return "outputOnly";
  return "inputOutput";
}

struct Converter {
  const std::string& path;
  int max_depth;
  Diagnostics& diag;
  Lexer lex;
  std::vector<std::string> pieces{std::string()};  // the XML, in order
  int xml_line = 1;                                // the line the XML has reached
  std::vector<std::map<std::string, std::string>> defs{{}};  // DEF name -> element, per scope
  std::map<std::string, std::map<std::string, std::string>> protos;  // prototype -> field -> type
  bool failed = false;

  bool fail(int line, const std::string& message) {
    if (!failed) diag.error(path, line, message);
    failed = true;
    return false;
  }
  void put(const std::string& text) { pieces.back() += text; }
  /// New lines up to `line`, so the next element starts where its node does.
  void padTo(int line) {
    if (line > xml_line) {
      put(std::string(static_cast<std::size_t>(line - xml_line), '\n'));
      xml_line = line;
    }
  }
  Token expectWord(const std::string& what, const Token& after) {
    Token t = lex.next();
    if (t.kind != Token::Word) {
      fail(t.kind == Token::End ? after.line : t.line,
           t.kind == Token::Bad ? t.text : what + " is missing after '" + after.text + "'");
      t.kind = Token::Bad;
    }
    return t;
  }
  bool expect(Token::Kind kind, const char* shown, const Token& after) {
    const Token t = lex.next();
    if (t.kind == kind) return true;
    if (t.kind == Token::Bad) return fail(t.line, t.text);
    return fail(t.kind == Token::End ? after.line : t.line,
                std::string("'") + shown + "' expected after '" + after.text + "'" +
                    (t.kind == Token::End ? ", but the file ends" : ""));
  }

  /// The type of field `field` of node `type` (a prototype's declared type, or the
  /// tables' kind for a built-in node); empty when not known.
  x3d::FieldType fieldKind(const std::string& type, const std::string& field) const {
    auto p = protos.find(type);
    if (p != protos.end()) {
      auto f = p->second.find(field);
      if (f == p->second.end()) return x3d::FieldType::Absent;
      const std::string& t = f->second;
      if (t == "SFString") return x3d::FieldType::SFString;
      if (t == "SFNode") return x3d::FieldType::SFNode;
      if (t == "MFNode") return x3d::FieldType::MFNode;
      return x3d::FieldType::MFOther;
    }
    const std::string_view vrml_field = x3d::vrmlFieldName(type, field);
    return vrml_field.empty() ? x3d::FieldType::Absent : x3d::fieldType(x3d::nodeInfo(type).vrml, vrml_field);
  }

  /// A field value that is not a node, as an XML attribute's text: one string as it is
  /// for an SFString, strings as X3D XML's MFString ("a" "b"), words joined by blanks.
  bool valueText(const std::string& field, bool sf_string, std::string& text, int& line) {
    std::vector<Token> tokens;
    Token t = lex.peek();
    line = t.line;
    if (t.kind == Token::Bad) return fail(t.line, t.text);
    if (t.kind == Token::LBracket) {
      lex.next();
      for (;;) {
        t = lex.next();
        if (t.kind == Token::RBracket) break;
        if (t.kind == Token::Bad) return fail(t.line, t.text);
        if (t.kind == Token::End) return fail(line, "the list of field " + field + " opened here has no ']'");
        if (t.kind != Token::Word && t.kind != Token::String)
          return fail(t.line, "field " + field + " holds a '" + std::string(t.kind == Token::LBrace ? "{" : t.kind == Token::RBrace ? "}" : "[") +
                                  "' in its list of values");
        tokens.push_back(t);
      }
    } else if (t.kind == Token::String) {
      tokens.push_back(lex.next());
    } else {
      while (t.kind == Token::Word && isValueWord(t.text)) {
        tokens.push_back(lex.next());
        t = lex.peek();
      }
      if (tokens.empty())
        return fail(t.kind == Token::End ? line : t.line, "field " + field + " has no value here");
    }
    bool strings = false, words = false;
    for (const Token& k : tokens) (k.kind == Token::String ? strings : words) = true;
    if (strings && words) return fail(line, "field " + field + " mixes strings and numbers");
    text.clear();
    if (sf_string && tokens.size() == 1 && strings) {
      text = xmlEscape(unescaped(tokens[0].text), true);
      return true;
    }
    for (const Token& k : tokens) {
      if (!text.empty()) text += ' ';
      if (k.kind == Token::String) text += "&quot;" + xmlEscape(k.text, true) + "&quot;";
      else text += xmlEscape(k.text == "TRUE" ? "true" : k.text == "FALSE" ? "false" : k.text);
    }
    return true;
  }

  /// True when the value that follows is a node or a list of nodes.
  bool nodeValueAhead() {
    const Token a = lex.peek();
    if (a.kind == Token::Word) return a.text == "USE" || a.text == "DEF" || a.text == "NULL" || lex.peek(2).kind == Token::LBrace;
    if (a.kind != Token::LBracket) return false;
    const Token b = lex.peek(2);
    return b.kind == Token::Word && (b.text == "USE" || b.text == "DEF" || b.text == "NULL" || b.text == "PROTO" ||
                                     b.text == "EXTERNPROTO" || lex.peek(3).kind == Token::LBrace);
  }

  /// The nodes of a node-valued field (one, NULL, or a bracketed list), each written as a
  /// child element with `container` as its containerField ("" for none). A list may hold
  /// PROTO and EXTERNPROTO statements (as Castle reads them), written as <ProtoDeclare> /
  /// <ExternProtoDeclare> among the nodes, known from there to the end of the file or of the
  /// PROTO body that holds them (as Castle and Coin read them).
  bool nodes(const std::string& container, int depth) {
    const Token a = lex.peek();
    if (a.kind != Token::LBracket) return node(container, depth);
    lex.next();
    for (;;) {
      const Token t = lex.peek();
      if (t.kind == Token::RBracket) {
        lex.next();
        return true;
      }
      if (t.kind == Token::End) return fail(a.line, "the list of nodes opened here has no ']'");
      if (t.kind == Token::Word && (t.text == "PROTO" || t.text == "EXTERNPROTO")) {
        if (!localProto(lex.next(), depth)) return false;
        continue;
      }
      if (!node(container, depth)) return false;
    }
  }

  /// PROTO or EXTERNPROTO `keyword` inside a node or a list of nodes: known from here on,
  /// after the node too (as Castle and Coin read it), until its enclosing scope ends.
  bool localProto(const Token& keyword, int depth) {
    return keyword.text == "PROTO" ? proto(keyword, depth) : externProto(keyword, depth);
  }

  /// `access type name [value]`: a PROTO's or EXTERNPROTO's field declaration (`types`
  /// given), or the declaration of a node's own field (a Script's, a shader's: `is`
  /// given), which may be `access type name IS protoField` inside a PROTO body; written as
  /// an X3D <field> element (values only when `with_value`), an IS added to `is`.
  bool fieldDeclaration(const Token& access, bool with_value, int depth, std::map<std::string, std::string>* types,
                        std::vector<std::pair<std::string, std::string>>* is) {
    const Token type = expectWord("a field type", access);
    if (failed) return false;
    const Token name = expectWord("a field name", type);
    if (failed) return false;
    if (!isName(type.text) || !isName(name.text))
      return fail(access.line, "'" + access.text + " " + type.text + " " + name.text + "' is not a field declaration (" +
                                   access.text + " TYPE NAME)");
    if (types) (*types)[name.text] = type.text;
    const bool has_value = with_value && std::string(accessType(access.text)) != "inputOnly" &&
                           std::string(accessType(access.text)) != "outputOnly";
    padTo(access.line);
    put("<field accessType=\"" + std::string(accessType(access.text)) + "\" type=\"" + type.text + "\" name=\"" +
        name.text + "\"");
    if (is && lex.peek().kind == Token::Word && lex.peek().text == "IS") {  // any access type
      const Token keyword = lex.next();
      const Token proto_field = expectWord("a prototype field", keyword);
      if (failed) return false;
      is->push_back({name.text, proto_field.text});
      put("/>");
      return true;
    }
    if (!has_value) {
      put("/>");
      return true;
    }
    if (type.text == "SFNode" || type.text == "MFNode") {
      put(">");
      if (!nodes("", depth + 1)) return false;
      put("</field>");
      return true;
    }
    std::string text;
    int line = 0;
    if (!valueText(name.text, type.text == "SFString", text, line)) return false;
    put(" value=\"" + text + "\"/>");
    return true;
  }

  /// A PROTO's (`with_values`) or EXTERNPROTO's [ declarations ] as <field> elements.
  bool interfaceDeclarations(const Token& name, bool with_values, int depth, std::map<std::string, std::string>& types) {
    if (!expect(Token::LBracket, "[", name)) return false;
    for (;;) {
      const Token t = lex.next();
      if (t.kind == Token::RBracket) return true;
      if (t.kind == Token::Word && isAccessKeyword(t.text)) {
        if (!fieldDeclaration(t, with_values, depth, &types, nullptr)) return false;
        continue;
      }
      if (t.kind == Token::Bad) return fail(t.line, t.text);
      return fail(t.kind == Token::End ? name.line : t.line,
                  std::string("the fields of ") + (with_values ? "PROTO " : "EXTERNPROTO ") + name.text +
                      " are declared as 'inputOutput TYPE NAME" + (with_values ? " VALUE" : "") +
                      "' (or initializeOnly, inputOnly, outputOnly), up to a ']'");
    }
  }

  /// A PROTO's or EXTERNPROTO's name checked, its fields forgotten (declared again now), and
  /// the XML at the keyword's line.
  bool prototypeName(const Token& keyword, const Token& name) {
    if (!isName(name.text)) return fail(name.line, "'" + name.text + "' is not a name for a prototype");
    protos[name.text].clear();
    padTo(keyword.line);
    return true;
  }

  /// PROTO name [ declarations ] { body } as <ProtoDeclare>.
  bool proto(const Token& keyword, int depth) {
    const Token name = expectWord("the prototype's name", keyword);
    if (failed || !prototypeName(keyword, name)) return false;
    std::map<std::string, std::string>& types = protos[name.text];
    put("<ProtoDeclare name=\"" + name.text + "\"><ProtoInterface>");
    if (!interfaceDeclarations(name, true, depth, types)) return false;
    put("</ProtoInterface><ProtoBody>");
    const Token open = lex.next();
    if (open.kind != Token::LBrace) return fail(open.line, "PROTO " + name.text + " needs its body in { } after its fields");
    defs.emplace_back();  // the body has its own DEF names, and its own prototypes
    const std::map<std::string, std::map<std::string, std::string>> outer = protos;
    if (!statements(depth + 1, true, name)) return false;
    protos = outer;
    defs.pop_back();
    put("</ProtoBody></ProtoDeclare>");
    return true;
  }

  /// EXTERNPROTO name [ declarations ] urls as <ExternProtoDeclare>.
  bool externProto(const Token& keyword, int depth) {
    const Token name = expectWord("the prototype's name", keyword);
    if (failed || !prototypeName(keyword, name)) return false;
    std::map<std::string, std::string>& types = protos[name.text];
    const std::size_t head = pieces.size();
    pieces.emplace_back();  // the start tag, once the urls are known
    pieces.emplace_back();
    if (!interfaceDeclarations(name, false, depth, types)) return false;
    std::string urls;
    int line = 0;
    if (!valueText("url", false, urls, line)) return false;
    pieces[head] = "<ExternProtoDeclare name=\"" + name.text + "\" url=\"" + urls + "\">";
    put("</ExternProtoDeclare>");
    return true;
  }

  /// ROUTE a.b TO c.d as <ROUTE fromNode="a" fromField="b" toNode="c" toField="d"/> (at its
  /// line; the translator checks its names), IMPORT a.b [AS c] as <IMPORT inlineDEF="a"
  /// importedDEF="b" AS="c"/> (the translator leaves it out, noting its name); EXPORT a [AS b]:
  /// read and left out.
  bool skippedStatement(const Token& keyword) {
    const Token from = expectWord("a name", keyword);
    if (failed) return false;
    if (keyword.text == "ROUTE") {
      const Token to = lex.next();
      if (to.kind != Token::Word || to.text != "TO")
        return fail(to.kind == Token::End ? keyword.line : to.line, "ROUTE " + from.text + " needs 'TO node.field'");
      const Token target = expectWord("a node.field", to);
      if (failed) return false;
      const std::size_t a = from.text.find('.'), b = target.text.find('.');
      if (a == std::string::npos || b == std::string::npos) {  // left out, as the translator leaves out a wrong ROUTE
        diag.warning(path, keyword.line, "left out ROUTE " + from.text + " TO " + target.text +
                                             ": a ROUTE is 'ROUTE node.field TO node.field' (a '.' between each node "
                                             "and its field)");
        return true;
      }
      padTo(keyword.line);
      put("<ROUTE fromNode=\"" + xmlEscape(from.text.substr(0, a)) + "\" fromField=\"" + xmlEscape(from.text.substr(a + 1)) +
          "\" toNode=\"" + xmlEscape(target.text.substr(0, b)) + "\" toField=\"" + xmlEscape(target.text.substr(b + 1)) +
          "\"/>");
      return true;
    }
    const Token as = lex.peek();
    std::string as_name;
    if (as.kind == Token::Word && as.text == "AS") {
      lex.next();
      as_name = expectWord("a name", as).text;
      if (failed) return false;
    }
    const std::size_t dot = from.text.find('.');
    if (keyword.text == "IMPORT" && dot != std::string::npos) {  // its name, for the ROUTEs that name it
      padTo(keyword.line);
      put("<IMPORT inlineDEF=\"" + xmlEscape(from.text.substr(0, dot)) + "\" importedDEF=\"" +
          xmlEscape(from.text.substr(dot + 1)) + "\"" + (as_name.empty() ? "" : " AS=\"" + xmlEscape(as_name) + "\"") +
          "/>");
    }
    return !failed;
  }

  /// One node (DEF/USE/NULL or TYPE { fields }) as an element, with `container` as its
  /// containerField ("" for none).
  bool node(const std::string& container, int depth) {
    Token t = lex.next();
    if (t.kind == Token::Bad) return fail(t.line, t.text);
    if (t.kind != Token::Word)
      return fail(t.line, t.kind == Token::End ? "the file ends where a node was expected"
                                              : "a node (TYPE { ... }, DEF, USE or NULL) was expected here");
    if (depth > max_depth)
      return fail(t.line, "nodes nest more than " + std::to_string(max_depth) +
                              " levels deep here; tourgen refuses such files (flatten the hierarchy)");
    const std::string cf = container.empty() ? "" : " containerField=\"" + container + "\"";
    if (t.text == "NULL") return true;
    if (t.text == "USE") {
      const Token name = expectWord("the name of a DEF'd node", t);
      if (failed) return false;
      std::string element;
      for (auto scope = defs.rbegin(); scope != defs.rend() && element.empty(); ++scope) {
        auto it = scope->find(name.text);
        if (it != scope->end()) element = it->second;
      }
      if (element.empty())
        return fail(name.line, "USE " + name.text + " names no node DEF'd before it; DEF it first (X3D reads in order)");
      padTo(t.line);
      put("<" + element + " USE=\"" + xmlEscape(name.text) + "\"" + cf + "/>");
      return true;
    }
    const Token start = t;
    std::string def;
    if (t.text == "DEF") {
      const Token name = expectWord("a name", t);
      if (failed) return false;
      def = name.text;
      t = expectWord("a node type", name);
      if (failed) return false;
    }
    if (!isName(t.text)) return fail(t.line, "'" + t.text + "' is not a node type (a node is TYPE { fields })");
    const bool instance = protos.count(t.text) > 0;
    const std::string element = instance ? "ProtoInstance" : t.text;
    if (!def.empty()) defs.back()[def] = element;
    if (!expect(Token::LBrace, "{", t)) return false;
    padTo(start.line);
    const std::size_t head = pieces.size();
    pieces.emplace_back();  // the start tag, filled in below
    pieces.emplace_back();
    std::string attributes = instance ? " name=\"" + t.text + "\"" : "";
    if (!def.empty()) attributes += " DEF=\"" + xmlEscape(def) + "\"";
    attributes += cf;
    std::vector<std::pair<std::string, std::string>> is;  // node field -> prototype field
    for (;;) {
      const Token f = lex.next();
      if (f.kind == Token::RBrace) break;
      if (f.kind == Token::Bad) return fail(f.line, f.text);
      if (f.kind == Token::End) return fail(t.line, t.text + " opened here is not closed (a '}' is missing)");
      if (f.kind != Token::Word) return fail(f.line, "a field name was expected in " + t.text + " here");
      if (f.text == "ROUTE" || f.text == "IMPORT" || f.text == "EXPORT") {
        if (!skippedStatement(f)) return false;
        continue;
      }
      if (f.text == "PROTO" || f.text == "EXTERNPROTO") {  // as a child element, known in the node's body
        if (!localProto(f, depth + 1)) return false;
        continue;
      }
      if (isAccessKeyword(f.text)) {  // a Script's or shader's own fields, as <field>s
        if (!fieldDeclaration(f, true, depth, nullptr, &is)) return false;
        continue;
      }
      if (!isName(f.text) || f.text == "DEF" || f.text == "USE" || f.text == "containerField")
        return fail(f.line, "'" + f.text + "' is not a field name (in " + t.text + ")");
      const Token next = lex.peek();
      if (next.kind == Token::Word && next.text == "IS") {
        lex.next();
        const Token p = expectWord("a prototype field", next);
        if (failed) return false;
        is.push_back({f.text, p.text});
        continue;
      }
      const x3d::FieldType kind = fieldKind(t.text, f.text);
      const bool node_field = kind == x3d::FieldType::SFNode || kind == x3d::FieldType::MFNode;
      if (nodeValueAhead() || (node_field && next.kind == Token::LBracket && lex.peek(2).kind == Token::RBracket)) {
        if (instance) {
          padTo(f.line);
          put("<fieldValue name=\"" + f.text + "\">");
          if (!nodes("", depth + 1)) return false;
          put("</fieldValue>");
        } else if (!nodes(f.text, depth + 1)) {
          return false;
        }
        continue;
      }
      std::string text;
      int line = 0;
      if (!valueText(f.text, kind == x3d::FieldType::SFString, text, line)) return false;
      if (instance) {
        padTo(f.line);
        put("<fieldValue name=\"" + f.text + "\" value=\"" + text + "\"/>");
      } else {
        attributes += " " + f.text + "=\"" + text + "\"";
      }
    }
    if (!is.empty()) {
      put("<IS>");
      for (const auto& [node_field, proto_field] : is)
        put("<connect nodeField=\"" + node_field + "\" protoField=\"" + xmlEscape(proto_field) + "\"/>");
      put("</IS>");
    }
    pieces[head] = "<" + element + attributes + ">";
    put("</" + element + ">");
    return true;
  }

  /// Statements up to the end of the file (`in_body` false) or up to the '}' that closes
  /// the body of PROTO `owner`.
  bool statements(int depth, bool in_body, const Token& owner) {
    for (;;) {
      const Token t = lex.peek();
      if (t.kind == Token::End) {
        if (in_body) return fail(owner.line, "the body of PROTO " + owner.text + " opened here is not closed (a '}' is missing)");
        return true;
      }
      if (t.kind == Token::RBrace && in_body) {
        lex.next();
        return true;
      }
      if (t.kind == Token::Bad) return fail(t.line, t.text);
      if (t.kind == Token::Word && (t.text == "PROTO" || t.text == "EXTERNPROTO")) {
        lex.next();
        if (!(t.text == "PROTO" ? proto(t, depth) : externProto(t, depth))) return false;
        continue;
      }
      if (t.kind == Token::Word && (t.text == "ROUTE" || t.text == "IMPORT" || t.text == "EXPORT")) {
        lex.next();
        if (!skippedStatement(t)) return false;
        continue;
      }
      if (t.kind == Token::Word && (t.text == "PROFILE" || t.text == "COMPONENT" || t.text == "UNIT" || t.text == "META"))
        return fail(t.line, t.text + " statements belong in the header, before the first node");
      if (!node("", depth)) return false;
    }
  }

  bool file(const std::string& text) {
    // The header: "#X3D V3.3 utf8" (versions 3.0 to 4.x).
    std::size_t from = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
    const std::string first = text.substr(from, text.find('\n', from) - from);
    const bool v3 = first.compare(0, 7, "#X3D V3") == 0, v4 = first.compare(0, 7, "#X3D V4") == 0;
    if (!(v3 || v4) || first.size() < 9 || first[7] != '.' || !std::isdigit(static_cast<unsigned char>(first[8])))
      // Not quoted: the file may be anything a model names (references.h).
      return fail(1, "not an X3D classic file: the first line must be '#X3D V3.3 utf8' (X3D 3.0 to 4.x); the file holds " +
                         describeWithoutQuoting(text) +
                         (first.compare(0, 4, "#X3D") == 0 ? " under an X3D header of a version tourgen does not read"
                                                          : std::string(", not a model tourgen reads")));
    lex.startAt(from);
    put("<?xml version=\"1.0\" encoding=\"UTF-8\"?><X3D version=\"" + first.substr(6, 3) + "\">");
    std::string head;
    for (;;) {
      const Token t = lex.peek();
      if (t.kind != Token::Word) break;
      if (t.text == "PROFILE" || t.text == "COMPONENT") {
        lex.next();
        expectWord(t.text == "PROFILE" ? "a profile name" : "a component name", t);
        if (failed) return false;
      } else if (t.text == "META") {
        lex.next();
        for (int k = 0; k < 2; ++k)
          if (lex.next().kind != Token::String) return fail(t.line, "META takes two strings: META \"name\" \"content\"");
      } else if (t.text == "UNIT") {
        lex.next();
        const Token category = expectWord("a category (length, angle, mass, force)", t);
        if (failed) return false;
        const Token name = expectWord("a unit name", category);
        if (failed) return false;
        const Token factor = expectWord("a conversion factor", name);
        if (failed) return false;
        char* end = nullptr;
        const double v = std::strtod(factor.text.c_str(), &end);
        if (*end || !(v > 0) || v > 1e30)
          return fail(factor.line, "UNIT " + category.text + " " + name.text + ": the conversion factor '" + factor.text +
                                       "' is not a positive number");
        head += "<unit category=\"" + xmlEscape(category.text) + "\" name=\"" + xmlEscape(name.text) +
                "\" conversionFactor=\"" + factor.text + "\"/>";
      } else {
        break;
      }
    }
    put("<head>" + head + "</head><Scene>");
    Token none;
    if (!statements(1, false, none)) return false;
    put("</Scene></X3D>\n");
    return true;
  }
};

}  // namespace

bool looksLikeX3dClassic(const std::string& bytes) {
  const std::size_t i = bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  return bytes.compare(i, 4, "#X3D") == 0;
}

bool classicToX3dXml(const std::string& text, const std::string& path, int max_depth, std::string& xml,
                     Diagnostics& diag) {
  Converter c{path, max_depth, diag, Lexer(text), {std::string()}, 1, {{}}, {}, false};
  if (!c.file(text)) return false;
  std::size_t size = 0;
  for (const std::string& p : c.pieces) size += p.size();
  xml.clear();
  xml.reserve(size);
  for (const std::string& p : c.pieces) xml += p;
  return true;
}

}  // namespace tourgen

// X3D prototypes as VRML97's (x3d_translator.h): ProtoDeclare / ExternProtoDeclare as PROTO /
// EXTERNPROTO (field types as Coin reads them, fields of types it cannot read left out), a
// name declared again renamed, ProtoInstance with its fieldValues, IS connections, the
// ProtoDeclares inside a node hoisted before the statement that holds it, and an external
// prototype's file read (bounded) for its instances' default containerField.
#include <cstdint>
#include <filesystem>
#include <sstream>

#include "loaders.h"
#include "references.h"
#include "vrml_tokens.h"
#include "x3d_translator.h"

namespace tourgen::x3d_detail {

namespace {

/// The largest external prototype file read for its first node (a bounded read: the
/// file is read again, whole, by the VRML97 reader when its instances are drawn).
constexpr std::uintmax_t kMaxExternProtoBytes = 64u << 20;

/// Skips a balanced [ ... ] or { ... } whose opening token was just read.
void skipBalanced(vrml_text::Lexer& lex, vrml_text::Token::Kind open, vrml_text::Token::Kind close) {
  for (int depth = 1; depth > 0;) {
    const vrml_text::Token t = lex.next();
    if (t.kind == vrml_text::Token::End || t.kind == vrml_text::Token::Bad) return;
    if (t.kind == open) ++depth;
    else if (t.kind == close) --depth;
  }
}

/// The type of the first node of PROTO `wanted` (the file's first PROTO when empty) in
/// VRML97 or classic X3D text, nested PROTO statements passed over; empty when not found.
std::string textBodyFirstType(const std::string& text, const std::string& wanted) {
  using vrml_text::Token;
  vrml_text::Lexer lex(text);
  for (Token t = lex.next(); t.kind != Token::End && t.kind != Token::Bad; t = lex.next()) {
    if (t.kind != Token::Word || t.text != "PROTO") continue;
    const Token name = lex.next();
    if (name.kind != Token::Word || (!wanted.empty() && name.text != wanted)) continue;
    if (lex.next().kind != Token::LBracket) return "";
    skipBalanced(lex, Token::LBracket, Token::RBracket);
    if (lex.next().kind != Token::LBrace) return "";
    for (;;) {
      Token b = lex.next();
      if (b.kind != Token::Word) return "";
      if (b.text == "DEF") {
        lex.next();
        continue;
      }
      if (b.text != "PROTO" && b.text != "EXTERNPROTO") return b.text;
      lex.next();  // its name
      if (lex.next().kind != Token::LBracket) return "";
      skipBalanced(lex, Token::LBracket, Token::RBracket);
      const Token after = lex.next();
      if (after.kind == Token::LBrace) skipBalanced(lex, Token::LBrace, Token::RBrace);
      else if (after.kind == Token::LBracket) skipBalanced(lex, Token::LBracket, Token::RBracket);
    }
  }
  return "";
}

/// The default containerField of the instances of prototype `wanted` (the file's first when
/// empty) in `text`, a file of X3D XML, classic X3D or VRML97: that of its
/// body's first node, through instances of the file's other prototypes up to `hops`
/// times; empty when it cannot be told.
std::string bodyContainer(const std::string& text, std::string wanted, int hops) {
  const bool xml = looksLikeX3dXml(text);
  pugi::xml_document doc;
  if (xml && !doc.load_buffer(text.data(), text.size(), pugi::parse_default)) return "";
  for (; hops >= 0; --hops) {
    std::string type;
    if (xml) {
      const pugi::xml_node declared = doc.find_node([&](pugi::xml_node n) {
        return std::string_view(n.name()) == "ProtoDeclare" && (wanted.empty() || wanted == n.attribute("name").value());
      });
      for (pugi::xml_node c : declared.child("ProtoBody").children()) {
        const std::string_view cn = c.name();
        if (c.type() != pugi::node_element || cn == "ProtoDeclare" || cn == "ExternProtoDeclare") continue;
        if (cn == "ProtoInstance" && c.attribute("containerField")) return c.attribute("containerField").value();
        type = cn == "ProtoInstance" ? c.attribute("name").value() : std::string(cn);
        if (cn == "ProtoInstance") type = "#" + type;
        break;
      }
    } else {
      type = textBodyFirstType(text, wanted);
    }
    if (type.empty()) return "";
    if (type[0] == '#') type.erase(0, 1);  // another prototype's instance (XML)
    else if (x3d::nodeInfo(type).kind != NodeKind::Unknown) return std::string(x3d::nodeInfo(type).container);
    wanted = type;  // perhaps another prototype of the file
  }
  return "";
}

/// The default containerField of an ExternProtoDeclare's instances, read from the first of
/// its `urls` that names a readable file inside `root` (relative to `dir`); empty with
/// `why` when none does.
std::string externalContainer(const std::vector<std::string>& urls, const std::filesystem::path& dir,
                              const AssetRoot* root, std::string& why) {
  why = "none of its URLs names a file here";
  if (!root) {
    why = "its file is not read here";
    return "";
  }
  for (const std::string& url : urls) {
    const std::string local = localPathOfUrl(url, dir);
    if (local.empty() || !root->contains(local) || !notARegularFile(local).empty()) continue;
    std::error_code ec;
    if (std::filesystem::file_size(local, ec) > kMaxExternProtoBytes || ec) {
      why = "its file is over 64 MB or cannot be sized";
      continue;
    }
    std::string text, unread;
    if (!readFileMaybeGzip(local, text, unread)) {
      why = "its file cannot be read (" + unread + ")";
      continue;
    }
    const std::size_t hash = url.find('#');
    const std::string container = bodyContainer(text, hash == std::string::npos ? "" : url.substr(hash + 1), 8);
    if (!container.empty()) return container;
    why = "its file has no prototype of that name whose body starts with a node tourgen knows";
  }
  return "";
}

/// X3D's field type as the type the VRML97 text gives it: VRML97's own, the ones Coin
/// reads beyond VRML97 (MFBool, SFVec4f, SFMatrix, ...), doubles as floats, RGBA as RGB
/// (its alpha dropped: VRML97 colours have none). Empty for a type neither has.
std::string vrmlType(const std::string& t) {
  static const char* const kSame[] = {"SFBool", "SFColor", "SFFloat", "SFImage", "SFInt32", "SFNode", "SFRotation",
                                      "SFString", "SFTime", "SFVec2f", "SFVec3f", "MFColor", "MFFloat", "MFInt32",
                                      "MFNode", "MFRotation", "MFString", "MFTime", "MFVec2f", "MFVec3f",
                                      "MFBool", "SFVec4f", "MFVec4f"};
  for (const char* k : kSame)
    if (t == k) return t;
  static const char* const kAs[][2] = {
      {"SFDouble", "SFFloat"},    {"MFDouble", "MFFloat"},   {"SFVec3d", "SFVec3f"},    {"MFVec3d", "MFVec3f"},
      {"SFVec2d", "SFVec2f"},     {"MFVec2d", "MFVec2f"},    {"SFVec4d", "SFVec4f"},    {"MFVec4d", "MFVec4f"},
      {"SFColorRGBA", "SFColor"}, {"MFColorRGBA", "MFColor"}, {"SFMatrix4f", "SFMatrix"}, {"SFMatrix4d", "SFMatrix"},
      {"MFMatrix4f", "MFMatrix"}, {"MFMatrix4d", "MFMatrix"}};
  for (const auto& [x3d_type, vrml_type] : kAs)
    if (t == x3d_type) return vrml_type;
  return "";
}

/// X3D's field types that neither VRML97 nor Coin reads: such prototype fields are left out.
bool unreadableX3dType(const std::string& t) {
  return t == "SFMatrix3f" || t == "SFMatrix3d" || t == "MFMatrix3f" || t == "MFMatrix3d" || t == "MFImage";
}

/// How value() reads a value of VRML97 type `vrml_type`.
FieldType kindOf(const std::string& vrml_type) {
  if (vrml_type == "SFString") return FieldType::SFString;
  if (vrml_type == "MFString") return FieldType::MFString;
  if (vrml_type == "SFBool") return FieldType::SFBool;
  if (vrml_type == "MFBool") return FieldType::MFBool;
  if (vrml_type == "SFNode") return FieldType::SFNode;
  if (vrml_type == "MFNode") return FieldType::MFNode;
  return vrml_type[0] == 'M' ? FieldType::MFOther : FieldType::SFOther;
}

/// The value of a prototype field of VRML97 type `vrml_type` whose <field> gives none.
std::string defaultValue(const std::string& vrml_type) {
  if (vrml_type[0] == 'M') return "[ ]";
  if (vrml_type == "SFBool") return "FALSE";
  if (vrml_type == "SFString") return "\"\"";
  if (vrml_type == "SFColor" || vrml_type == "SFVec3f") return "0 0 0";
  if (vrml_type == "SFVec2f") return "0 0";
  if (vrml_type == "SFVec4f") return "0 0 0 0";
  if (vrml_type == "SFMatrix") return "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
  if (vrml_type == "SFRotation") return "0 0 1 0";
  if (vrml_type == "SFImage") return "0 0 0";
  if (vrml_type == "SFNode") return "NULL";
  return "0";
}

}  // namespace

void Translator::declaringInScope(const std::string& n) {
  if (scopes.empty() || scopes.back().hidden.count(n)) return;
  auto it = protos.find(n);
  scopes.back().hidden[n] = it == protos.end() ? std::nullopt : std::optional<Proto>(it->second);
}

bool Translator::protoDeclare(pugi::xml_node e, int depth, bool external) {
  const std::string n = e.attribute("name").value();
  if (n.empty()) return fail(line, std::string("<") + e.name() + "> has no name");
  declaringInScope(n);
  Proto proto;
  proto.vrml_name = n;
  auto taken = [&](const std::string& v, bool renamed) {
    return written_proto_names.count(v) || (renamed && declared_proto_names.count(v));
  };
  for (int k = 2; taken(proto.vrml_name, k > 2); ++k) proto.vrml_name = n + "_" + std::to_string(k);
  written_proto_names.insert(proto.vrml_name);
  emit(std::string(external ? "EXTERNPROTO " : "PROTO ") + proto.vrml_name + " [");
  const pugi::xml_node fields = external ? e : e.child("ProtoInterface");
  for (pugi::xml_node f : fields.children("field")) {
    line = lineOfOffset(f.offset_debug());
    const std::string fname = f.attribute("name").value(), xtype = f.attribute("type").value();
    const std::string type = vrmlType(xtype);
    if (!fname.empty() && unreadableX3dType(xtype)) {
      out.notice("a prototype field of type " + xtype + " (X3D's; neither VRML97 nor Coin has it) is left out, "
                 "with every <IS> to it and <fieldValue> of it",
                 line);
      proto.dropped.insert(fname);
      continue;
    }
    if (fname.empty() || type.empty())
      return fail(line, "<field name=\"" + fname + "\" type=\"" + xtype + "\"> of " + n +
                            ": a field needs a name and a type VRML97 has (SFFloat, MFVec3f, SFNode, ...)");
    const std::string access = f.attribute("accessType").value();
    const std::string kw = access == "inputOnly" ? "eventIn" : access == "outputOnly" ? "eventOut"
                           : access == "initializeOnly" ? "field" : "exposedField";
    proto.types[fname] = type;
    if (xtype == "SFColorRGBA" || xtype == "MFColorRGBA") proto.rgba.insert(fname);
    if (external || kw == "eventIn" || kw == "eventOut") {
      emit("  " + kw + " " + type + " " + fname);
      continue;
    }
    const FieldType kind = kindOf(type);
    if (kind == FieldType::SFNode || kind == FieldType::MFNode) {
      emit("  " + kw + " " + type);
      if (!nodeValue(f, fname, kind, depth)) return false;
      continue;
    }
    std::string text = defaultValue(type);
    if (const pugi::xml_attribute v = f.attribute("value"))
      if (!value(n, fname, kind, protoFieldText(proto, fname, v.value()), text)) return false;
    emit("  " + kw + " " + type + " " + fname + " " + text);
  }
  line = lineOfOffset(e.offset_debug());
  if (external) {
    std::string urls;
    if (!value(n, "url", FieldType::MFString, e.attribute("url").value(), urls)) return false;
    emit("] " + urls);
    std::istringstream listed(urls);  // its file is read for its first node when an instance needs it
    for (std::string u; std::getline(listed, u, '"');) {
      if (trimmed(u).empty() || trimmed(u) == "[" || trimmed(u) == "]") continue;
      proto.urls.push_back(u);
    }
    protos[n] = proto;
    return true;
  }
  emit("] {");
  // The body has its own DEF names (X3D, as VRML97), and its own place for PROTOs declared inside its nodes.
  std::set<std::string> outer_defined, outer_skipped;
  std::map<std::string, std::string> outer_types;
  outer_defined.swap(defined), outer_skipped.swap(skipped_defs), outer_types.swap(def_types);
  protos[n] = proto;  // an instance of itself inside is caught by the VRML97 pre-check
  bodies.push_back(proto);
  scopes.emplace_back();
  bool first = true;
  for (pugi::xml_node c : e.child("ProtoBody").children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view cn = c.name();
    if (first && cn != "ProtoDeclare" && cn != "ExternProtoDeclare" && cn != "ROUTE") {
      protos[n].container = cn == "ProtoInstance" ? instanceContainer(c) : std::string(x3d::nodeInfo(cn).container);
      first = false;
    }
    bool w = false;
    statementStart();
    if (!node(c, depth + 1, w)) return false;
    statementEnd();
  }
  for (auto& [name, outer] : scopes.back().hidden) {  // the body's own prototypes end with it
    if (outer) protos[name] = std::move(*outer);
    else protos.erase(name);
  }
  scopes.pop_back();
  bodies.pop_back();
  defined.swap(outer_defined), skipped_defs.swap(outer_skipped), def_types.swap(outer_types);
  line = lineOfOffset(e.offset_debug());
  emit("}");
  return true;
}

bool Translator::protoInstance(pugi::xml_node e, int depth, bool& wrote) {
  const std::string n = e.attribute("name").value();
  auto it = protos.find(n);
  if (it == protos.end())
    return fail(line, "<ProtoInstance name=\"" + n + "\"> has no ProtoDeclare or ExternProtoDeclare before it");
  const Proto proto = it->second;
  const OpenDef open(open_defs, e.attribute("DEF").value());
  emitHead(e, proto.vrml_name);
  wrote = true;
  for (pugi::xml_node fv : e.children("fieldValue")) {
    line = lineOfOffset(fv.offset_debug());
    const std::string f = fv.attribute("name").value();
    auto t = proto.types.find(f);
    if (proto.dropped.count(f)) {
      out.notice("a <fieldValue> of a prototype field that was left out (X3D's type, which Coin cannot read) is left out",
                 line);
      continue;
    }
    if (t == proto.types.end()) {
      out.notice("<fieldValue name=\"" + f + "\"> is left out: the prototype " + n + " declares no field \"" + f + "\"",
                 line);
      continue;
    }
    const FieldType kind = kindOf(t->second);
    if (kind == FieldType::SFNode || kind == FieldType::MFNode) {
      if (!nodeValue(fv, f, kind, depth)) return false;
      continue;
    }
    std::string text;
    if (!value(n, f, kind, protoFieldText(proto, f, fv.attribute("value").value()), text)) return false;
    emit("  " + f + " " + text);
  }
  line = lineOfOffset(e.offset_debug());
  for (const auto& [node_field, proto_field] : connections(e)) {
    if (proto.dropped.count(node_field)) {
      out.notice("an <IS> connects a prototype field that was left out (X3D's type, which Coin cannot read): "
                 "the connection is left out too", line);
      continue;
    }
    if (!proto.types.count(node_field)) {
      out.notice("an <IS> connects \"" + node_field + "\", which the prototype " + n +
                     " does not declare: the connection is left out", line);
      continue;
    }
    if (!toDroppedField(proto_field)) emit("  " + node_field + " IS " + proto_field);
  }
  for (pugi::xml_node c : e.children()) {  // a classic instance's own ROUTE and IMPORT statements
    const std::string_view cn = c.name();
    if (cn == "ROUTE") route(c);
    if (cn == "IMPORT") importedName(c);
  }
  line = lineOfOffset(e.offset_debug());
  emit("}");
  return true;
}

bool Translator::nodeValue(pugi::xml_node holder, const std::string& field, FieldType type, int depth) {
  std::vector<pugi::xml_node> nodes;
  for (pugi::xml_node c : holder.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view cn = c.name();
    if (cn == "ProtoDeclare" || cn == "ExternProtoDeclare") {
      if (!hoistedProto(c, depth + 1)) return false;
      continue;
    }
    if (!hoisting.empty() && holder.parent().parent() == hoisting.back() && c.attribute("USE"))
      if (const pugi::xml_node original = outerDefOfUse(c)) c = original;  // written here too, DEF'd again
    nodes.push_back(c);
  }
  if (type == FieldType::SFNode && nodes.size() > 1)
    return fail(lineOfOffset(nodes[1].offset_debug()), "the field \"" + field + "\" takes one node, and gets another here");
  emit("  " + field + (type == FieldType::MFNode ? " [" : ""));
  bool any = false;
  for (pugi::xml_node c : nodes) {
    bool w = false;
    if (!node(c, depth + 1, w)) return false;
    any |= w;
  }
  if (type == FieldType::MFNode) emit("  ]");
  else if (!any) emit("  NULL");
  return true;
}

std::string Translator::protoFieldText(const Proto& proto, const std::string& field,
                                       const std::string& raw) const {
  auto t = proto.types.find(field);
  const std::string vrml_type = t == proto.types.end() ? std::string() : t->second;
  if (proto.rgba.count(field)) return withoutAlpha(raw);
  return vrml_type == "SFRotation" || vrml_type == "MFRotation" ? inRadians(raw, true) : raw;
}

std::vector<std::pair<std::string, std::string>> Translator::connections(pugi::xml_node e) {
  std::vector<std::pair<std::string, std::string>> out;
  for (pugi::xml_node c : e.child("IS").children("connect"))
    out.push_back({c.attribute("nodeField").value(), c.attribute("protoField").value()});
  return out;
}

std::vector<std::pair<std::string, std::string>> Translator::isLines(pugi::xml_node e, const std::string& name,
                                                                     std::string_view vrml) {
  std::vector<std::pair<std::string, std::string>> is;
  for (const auto& [node_field, proto_field] : connections(e)) {
    if (toDroppedField(proto_field)) continue;
    const std::string_view to = x3d::vrmlFieldName(name, node_field);
    if (to.empty()) {
      out.notice(x3d::isX3dField(name, node_field)
                     ? "an <IS> connects " + name + "." + node_field + ", which VRML97's " + std::string(vrml) +
                           " has not: the connection is left out"
                     : "an <IS> connects \"" + node_field + "\", which " + name + " has not: the connection is left out",
                 line);
      continue;
    }
    is.push_back({node_field, proto_field});
    emit("  " + std::string(to) + " IS " + proto_field);
  }
  return is;
}

bool Translator::toDroppedField(const std::string& proto_field) {
  if (bodies.empty() || !bodies.back().dropped.count(proto_field)) return false;
  out.notice("an <IS> connects a prototype field that was left out (X3D's type, which Coin cannot read): "
             "the connection is left out too", line);
  return true;
}

std::string Translator::instanceContainer(pugi::xml_node c) {
  auto it = protos.find(c.attribute("name").value());
  if (it == protos.end()) return "children";
  Proto& p = it->second;
  if (p.container.empty() && !p.urls.empty()) {
    p.container = externalContainer(p.urls, std::filesystem::path(path).parent_path(), asset_root, p.container_note);
    if (!p.container.empty()) p.container_note.clear();
    p.urls.clear();
  }
  if (!p.container.empty()) return p.container;
  return !p.container_note.empty() && c.attribute("containerField") ? c.attribute("containerField").value() : "children";
}

std::string Translator::containerNote(pugi::xml_node c) const {
  if (std::string_view(c.name()) != "ProtoInstance") return "";
  auto it = protos.find(c.attribute("name").value());
  if (it == protos.end() || it->second.container_note.empty()) return "";
  return " (the ExternProtoDeclare " + it->first + " gives no default: " + it->second.container_note + ")";
}

void Translator::statementStart() {
  scopes.back().text_mark = out.vrml.size();
  scopes.back().line_mark = out.x3d_line.size();
}

void Translator::statementEnd() {
  Scope& s = scopes.back();
  if (!s.after.empty()) {
    out.vrml += s.after;
    out.x3d_line.insert(out.x3d_line.end(), s.after_lines.begin(), s.after_lines.end());
    s.after.clear();
    s.after_lines.clear();
  }
  if (s.text.empty()) return;
  out.vrml.insert(s.text_mark, s.text);
  out.x3d_line.insert(out.x3d_line.begin() + static_cast<std::ptrdiff_t>(s.line_mark), s.lines.begin(), s.lines.end());
  s.text.clear();
  s.lines.clear();
}

bool Translator::hoistedProto(pugi::xml_node c, int depth) {
  std::string text;
  std::vector<int> lines;
  text.swap(out.vrml), lines.swap(out.x3d_line);
  hoisting.push_back(c);
  const bool ok = protoDeclare(c, depth, std::string_view(c.name()) == "ExternProtoDeclare");
  hoisting.pop_back();
  text.swap(out.vrml), lines.swap(out.x3d_line);
  scopes.back().text += text;
  scopes.back().lines.insert(scopes.back().lines.end(), lines.begin(), lines.end());
  return ok;
}

namespace {

bool isAncestorOf(pugi::xml_node a, pugi::xml_node n) {
  for (pugi::xml_node p = n; p; p = p.parent())
    if (p == a) return true;
  return false;
}

/// The last element DEF'd `name` before `before` in document order, inside `scope`,
/// outside the ProtoBodys that do not hold `before` (their DEF names are their own).
pugi::xml_node lastDefBefore(pugi::xml_node scope, pugi::xml_node before, const std::string& name) {
  pugi::xml_node found;
  std::vector<pugi::xml_node> stack;
  for (pugi::xml_node c = scope.last_child(); c; c = c.previous_sibling()) stack.push_back(c);
  while (!stack.empty()) {
    const pugi::xml_node n = stack.back();
    stack.pop_back();
    if (n == before) return found;
    if (n.type() != pugi::node_element) continue;
    if (std::string_view(n.name()) == "ProtoBody" && !isAncestorOf(n, before)) continue;
    if (name == n.attribute("DEF").value()) found = n;
    for (pugi::xml_node c = n.last_child(); c; c = c.previous_sibling()) stack.push_back(c);
  }
  return found;
}

}  // namespace

pugi::xml_node Translator::outerDefOfUse(pugi::xml_node use) {
  const pugi::xml_node declaration = hoisting.back();
  const std::string u = use.attribute("USE").value();
  if (lastDefBefore(declaration, use, u)) return {};  // DEF'd in the declaration itself: written before it
  pugi::xml_node scope = declaration.parent();
  while (scope && std::string_view(scope.name()) != "ProtoBody") scope = scope.parent();
  if (!scope) scope = declaration.root();
  const pugi::xml_node original = lastDefBefore(scope, declaration, u);
  if (!original || isAncestorOf(original, declaration)) return {};  // the USE's own message says what is wrong
  return original;
}

}  // namespace tourgen::x3d_detail

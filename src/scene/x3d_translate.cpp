// X3D XML -> VRML97 text (x3d_translate.h): the entry point, and the walk over the nodes
// (a node, its attributes, its children placed in the fields they go into, DEF/USE). The
// Translator's other methods are in the files x3d_translator.h lists; the node and field
// tables in x3d_tables.cpp.
#include "x3d_translate.h"

#include <cctype>
#include <cstdlib>

#include "loaders.h"
#include "x3d_translator.h"

namespace tourgen {
namespace x3d_detail {
namespace {

/// Collects the names of every ProtoDeclare and ExternProtoDeclare under a node.
struct ProtoNames : pugi::xml_tree_walker {
  std::set<std::string>& names;
  explicit ProtoNames(std::set<std::string>& to) : names(to) {}
  bool for_each(pugi::xml_node& n) override {
    const std::string_view name = n.name();
    if (name == "ProtoDeclare" || name == "ExternProtoDeclare") names.insert(n.attribute("name").value());
    return true;
  }
};

/// "Transform { scale f f f children [": what puts a file's lengths (f = its unit) in metres.
std::string scaleOpen(double f) {
  const std::string v = decimal(f);
  return "Transform { scale " + v + " " + v + " " + v + " children [";
}

}  // namespace
}  // namespace x3d_detail

void X3dTranslation::notice(const std::string& message, int x3d_line) {
  Skipped& s = notices[message];
  if (s.count++ == 0) s.first_line = x3d_line;
}

int X3dTranslation::lineOf(int vrml_line) const {
  if (vrml_line <= 0) return 0;
  if (static_cast<std::size_t>(vrml_line) > x3d_line.size()) return x3d_line.empty() ? 0 : x3d_line.back();
  return x3d_line[static_cast<std::size_t>(vrml_line) - 1];
}

bool looksLikeX3dXml(const std::string& bytes) {
  std::size_t i = 0;
  if (bytes.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // a UTF-8 byte order mark
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  return bytes.compare(i, 5, "<?xml") == 0 || bytes.compare(i, 4, "<X3D") == 0 || bytes.compare(i, 9, "<!DOCTYPE") == 0;
}

bool translateX3dXml(const std::string& text, const std::string& path, const AssetRoot* asset_root, int max_depth,
                     X3dTranslation& out, Diagnostics& diag) {
  x3d_detail::Translator t(path, max_depth, asset_root, out, diag);
  t.scopes.emplace_back();  // the file's top
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') t.newlines.push_back(i);
  // Entities: X3D files need none, pugixml would not expand them (so a billion-laughs bomb
  // could not go off), and a file that declares them is refused rather than read half-right.
  const std::size_t root_at = text.find("<X3D");
  const std::size_t entity = text.find("<!ENTITY");
  if (entity != std::string::npos && (root_at == std::string::npos || entity < root_at))
    return t.fail(t.lineOfOffset(static_cast<std::ptrdiff_t>(entity)),
                  "the DOCTYPE declares entities (<!ENTITY ...>): X3D files need none, and tourgen refuses them "
                  "(an entity bomb expands a few lines into gigabytes)");
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size(), pugi::parse_default);
  if (!parsed)
    return t.fail(t.lineOfOffset(parsed.offset), std::string("not well-formed XML: ") + parsed.description());
  const pugi::xml_node root = doc.document_element();
  if (std::string(root.name()) != "X3D") {
    // Named only when it is one of X3D's own elements (a <Scene> without its <X3D>): the
    // file may be any XML a model names, whose words are not for the messages.
    const std::string name = root.name();
    const bool x3d_word = name == "Scene" || name == "head" || x3d::nodeInfo(name).kind != x3d::NodeKind::Unknown;
    return t.fail(t.lineOfOffset(root.offset_debug()),
                  x3d_word ? "the root element is <" + name + ">, not <X3D>: not an X3D file"
                           : "the root element is not <X3D>: not an X3D file (the file holds " +
                                 describeWithoutQuoting(text) + " that tourgen does not read)");
  }
  const pugi::xml_node scene = root.child("Scene");
  if (!scene) return t.fail(t.lineOfOffset(root.offset_debug()), "<X3D> has no <Scene>: there is nothing to load");
  out.vrml.clear();
  out.x3d_line.clear();
  x3d_detail::ProtoNames names(t.declared_proto_names);
  pugi::xml_node(scene).traverse(names);
  // <unit> (X3D 3.3): lengths by a Transform around the scene's nodes, angles where written.
  for (pugi::xml_node u : root.child("head").children("unit")) {
    const std::string category = u.attribute("category").value();
    const std::string factor = u.attribute("conversionFactor").value();
    char* end = nullptr;
    const double v = std::strtod(factor.c_str(), &end);
    if (factor.empty() || *end || !(v > 0) || v > 1e30 || v < 1e-30)
      return t.fail(t.lineOfOffset(u.offset_debug()), "<unit category=\"" + category + "\"> conversionFactor=\"" + factor +
                                                          "\" is not a positive number");
    if (category == "length") t.length_unit = v;
    if (category == "angle") t.angle_unit = v;  // mass and force change no geometry
  }
  t.line = t.lineOfOffset(root.offset_debug());
  t.emit("#VRML V2.0 utf8");
  for (pugi::xml_node c : scene.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view name = c.name();
    const bool scaled = t.length_unit != 1 && name != "ProtoDeclare" && name != "ExternProtoDeclare" && name != "ROUTE";
    t.line = t.lineOfOffset(c.offset_debug());
    t.statementStart();
    if (scaled) t.emit(x3d_detail::scaleOpen(t.length_unit));
    bool wrote = false;
    if (!t.node(c, 1, wrote)) return false;
    if (scaled) t.emit("] }");
    t.statementEnd();
  }
  return true;
}

// --- The Translator: where the writing is, the walk over the nodes, DEF/USE ---

namespace x3d_detail {

int Translator::lineOfOffset(std::ptrdiff_t offset) const {
  return 1 + static_cast<int>(std::upper_bound(newlines.begin(), newlines.end(), static_cast<std::size_t>(offset)) -
                              newlines.begin());
}
void Translator::emit(const std::string& text) {
  out.vrml += text;
  out.vrml += '\n';
  out.x3d_line.push_back(line);
}
bool Translator::fail(int at, const std::string& message) {
  if (!failed) diag.error(path, at, message);
  failed = true;
  return false;
}

bool Translator::node(pugi::xml_node e, int depth, bool& wrote) {
  if (invisible(e)) {  // kept for its DEFs, in a Switch that draws none of its choices
    line = lineOfOffset(e.offset_debug());
    out.notice("drew nothing of the nodes with visible FALSE (X3D 4.0): they are not drawn and not an obstacle",
               line);
    emit("Switch { whichChoice -1 choice [");
    bool w = false;
    if (!nodeInUnits(e, depth, w)) return false;
    emit("] }");
    wrote = true;
    return true;
  }
  return nodeInUnits(e, depth, wrote);
}

bool Translator::nodeInUnits(pugi::xml_node e, int depth, bool& wrote) {
  if (length_unit == 1 || std::string_view(e.name()) != "Inline") return nodeItself(e, depth, wrote);
  line = lineOfOffset(e.offset_debug());
  emit(scaleOpen(1 / length_unit));
  if (!nodeItself(e, depth, wrote)) return false;
  emit("] }");
  wrote = true;
  return true;
}

bool Translator::nodeItself(pugi::xml_node e, int depth, bool& wrote) {
  wrote = false;
  if (failed) return false;
  line = lineOfOffset(e.offset_debug());
  if (depth > max_depth)
    return fail(line, "elements nest more than " + std::to_string(max_depth) +
                          " levels deep here; tourgen refuses such files (flatten the hierarchy)");
  const std::string name = e.name();
  const x3d::NodeInfo info = x3d::nodeInfo(name);
  if (name == "ROUTE") return route(e), true;
  if (name == "IMPORT") return importedName(e), true;
  if (info.kind == NodeKind::Skipped) return skipDefsOf(e), true;  // its DEFs kept, for ROUTEs to name
  if (name == "ProtoDeclare" || name == "ExternProtoDeclare") return protoDeclare(e, depth, name[0] == 'E');
  if (name == "ProtoInstance" && !e.attribute("USE")) return protoInstance(e, depth, wrote);
  if (const pugi::xml_attribute use = e.attribute("USE")) {
    const std::string u = use.value();
    if (!defined.count(u))
      return fail(line, "<" + name + " USE=\"" + u + "\"> names no node DEF'd before it; DEF it first (X3D reads in order)");
    if (open_defs.isOpen(u))
      return fail(line, "<" + name + " USE=\"" + u + "\"> is inside the node DEF=\"" + u +
                            "\" itself: a node cannot contain itself (the scene would never end)");
    if (info.kind == NodeKind::Unknown && name != "ProtoInstance") return true;  // left out (and said so)
    if (skipped_defs.count(u)) {  // its node was left out, or stood inside one that was
      out.notice("left out the USEs of nodes DEF'd on or inside a node the X3D front end skips", line);
      return true;
    }
    emit("USE " + out.names.of(u, e));
    wrote = true;
    return true;
  }
  if (info.kind == NodeKind::Unknown) {
    X3dTranslation::Skipped& s = out.skipped[name];
    if (s.count++ == 0) s.first_line = line;
    skipDefsOf(e);
    return true;
  }
  if (x3d::isLines2D(name)) {
    out.notice("skipped <" + name + ">: Geometry2D lines and points have no surface", line);
    skipDefsOf(e);
    return true;
  }
  x3d::Surface2D surface;
  if (x3d::isSurface2D(name) && !surface2DOf(e, name, surface)) return !failed;  // left out, and said
  const OpenDef open(open_defs, e.attribute("DEF").value());
  emitHead(e, std::string(info.vrml));
  wrote = true;
  if (x3d::isSurface2D(name) && !writeSurface2D(e, name, surface)) return false;
  if ((name == "Coordinate" || name == "CoordinateDouble") && e.attribute("DEF"))
    points_of[e.attribute("DEF").value()] = numberCount(e.attribute("point").value()) / 3;
  if (isComposedGeometry(name) && !composed(e, name)) return false;
  if (name == "LineSet" && !lineSet(e)) return false;
  const auto is = isLines(e, name, info.vrml);  // inside a ProtoBody: fields taken from the prototype's
  auto connected = [&](std::string_view f) {
    return std::any_of(is.begin(), is.end(), [&](const auto& c) { return x3d::vrmlFieldName(name, c.first) == f; });
  };
  if (!attributes(e, name, info.vrml, connected)) return false;
  // Children, by the field they go into, in their order.
  std::vector<std::pair<std::string, std::vector<pugi::xml_node>>> fields;
  std::vector<pugi::xml_node> routes;
  for (pugi::xml_node c : e.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string cname = c.name();
    if (cname == "IS") continue;  // written above
    if (cname == "ROUTE") {  // checked once the children are written (their DEFs known)
      routes.push_back(c);
      continue;
    }
    if (cname == "ProtoDeclare" || cname == "ExternProtoDeclare") {  // known to the nodes after it, and deeper
      if (!hoistedProto(c, depth + 1)) return false;
      continue;
    }
    x3d::NodeInfo ci = x3d::nodeInfo(cname);
    std::string proto_container;
    if (cname == "ProtoInstance") {
      proto_container = instanceContainer(c);
      ci = {NodeKind::Same, "", proto_container};
    }
    if (ci.kind == NodeKind::Skipped) {  // its DEFs (an IMPORT's name) kept, for ROUTEs to name
      if (cname == "IMPORT") importedName(c);
      else skipDefsOf(c);
      continue;
    }
    const pugi::xml_attribute cf = c.attribute("containerField");
    const std::string container = cf ? cf.value() : std::string(ci.container);
    if (materialTexture(name, c, container)) continue;  // an X3D 4.0 material's texture
    std::string field(x3d::vrmlFieldName(name, container));
    const FieldType type = field.empty() ? FieldType::Absent : x3d::fieldType(info.vrml, field);
    if (ci.kind == NodeKind::Unknown) {  // left out wherever it goes: counted, its DEF noted
      bool ignored = false;
      if (!node(c, depth + 1, ignored)) return false;
      if (info.vrml == "Shape" && (!cf || container == "geometry") && !c.attribute("USE")) {  // its geometry
        X3dTranslation::Skipped& s = out.skipped_geometry[cname];
        if (s.count++ == 0) s.first_line = lineOfOffset(c.offset_debug());
      }
      continue;
    }
    switch (placement(name, c, ci, container, field, type)) {
      case Placement::Fits: break;
      case Placement::LeftOut: skipDefsOf(c); continue;
      case Placement::Refused: return false;
    }
    auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.first == field; });
    if (it == fields.end()) fields.push_back({field, {c}});
    else it->second.push_back(c);
  }
  const bool outer_textured = appearance_textured;
  if (name == "Appearance") hoistMaterialTexture(fields);
  for (const auto& [field, nodes] : fields) {
    const bool many = x3d::fieldType(info.vrml, field) == FieldType::MFNode;
    if (!many && nodes.size() > 1) {
      line = lineOfOffset(nodes[1].offset_debug());
      return fail(line, "<" + name + "> takes one node in its field \"" + field + "\", and gets another <" +
                            nodes[1].name() + "> here");
    }
    line = lineOfOffset(nodes[0].offset_debug());
    const std::size_t text_mark = out.vrml.size(), line_mark = out.x3d_line.size();
    emit("  " + field + (many ? " [" : ""));
    bool any = false;
    for (pugi::xml_node c : nodes) {
      bool w = false;
      if (!node(c, depth + 1, w)) return false;
      any |= w;
    }
    if (!any) {  // every node of the field was left out (a USE of one): no field at all
      out.vrml.resize(text_mark);
      out.x3d_line.resize(line_mark);
    } else if (many) {
      emit("  ]");
    }
  }
  appearance_textured = outer_textured;
  for (pugi::xml_node r : routes) route(r);  // after the statement (Scope)
  line = lineOfOffset(e.offset_debug());
  emit("}");
  return !failed;
}

Translator::Placement Translator::placement(const std::string& name, pugi::xml_node c, const x3d::NodeInfo& ci,
                                             const std::string& container, const std::string& field, FieldType type) {
  const pugi::xml_attribute cf = c.attribute("containerField");
  const int at = lineOfOffset(c.offset_debug());
  // A field the parent has in no X3D version (an extension, such as Castle's Appearance
  // receiveShadows, or a misspelling): a browser skips what it does not know. An external
  // prototype's instance whose default field is not known (its file unread) is refused, saying why.
  const bool unknown_default = !cf && !containerNote(c).empty();
  if (!x3d::isX3dField(name, container) && !unknown_default) {
    out.notice(cf ? "left out <" + std::string(c.name()) + "> with containerField=\"" + container + "\": <" + name +
                        "> has no field \"" + container + "\" (an extension or a misspelling)"
                  : "left out <" + std::string(c.name()) + ">: its default field \"" + container + "\" is no field of <" +
                        name + "> (give it a containerField <" + name + "> has)",
               at);
    return Placement::LeftOut;
  }
  // A node fits a field that is its own kind: a geometry node in "geometry", a Material in
  // "material", any child node (its default field is "children") in a grouping field. A
  // node that is no child node in a grouping field is left out, as browsers do; one in
  // another node field is refused (Coin crashed on a Box given as a Shape's appearance).
  const bool grouping = field == "children" || field == "choice" || field == "level" || field == "proxy";
  if ((type == FieldType::SFNode || type == FieldType::MFNode) && !c.attribute("USE") &&
      (grouping ? ci.container != "children" : ci.container != field)) {
    if (grouping) {
      out.notice("left out <" + std::string(c.name()) + "> in the " + field + " of <" + name + ">: it is not a child node " +
                     "(it belongs in a field \"" + std::string(ci.container) + "\")",
                 at);
      return Placement::LeftOut;
    }
    line = at;
    fail(line, "<" + std::string(c.name()) + "> cannot be the " + field + " of <" + name + ">" +
                   (cf ? " (its containerField)" : "") + "; it belongs in a field \"" + std::string(ci.container) + "\"");
    return Placement::Refused;
  }
  // An X3D field of the parent that VRML97 has not (X3D 4.0's Appearance backMaterial): the
  // VRML97 text cannot carry it, so its node is left out and said.
  if (field.empty() && !unknown_default) {
    out.notice("left out <" + std::string(c.name()) + "> in the field \"" + container + "\" of <" + name +
                   ">: an X3D field the renderer does not draw",
               at);
    return Placement::LeftOut;
  }
  if (type != FieldType::SFNode && type != FieldType::MFNode) {
    line = at;
    fail(line, "<" + std::string(c.name()) + "> cannot go into <" + name + ">: " +
                   (cf ? "containerField=\"" + container + "\" is" : "its default field \"" + container + "\" is") +
                   " not a node field of " + name + (cf ? "" : "; give it a containerField") + containerNote(c));
    return Placement::Refused;
  }
  return Placement::Fits;
}

bool Translator::attributes(pugi::xml_node e, const std::string& name, std::string_view vrml,
                            const std::function<bool(std::string_view)>& connected) {
  for (pugi::xml_attribute a : e.attributes()) {
    const std::string field = a.name();
    if (field == "DEF" || field == "USE" || field == "containerField" || field == "class" || field == "id" ||
        field == "style" || field.rfind("xmlns", 0) == 0 || field.find(':') != std::string::npos)
      continue;
    const std::string_view to = x3d::vrmlFieldName(name, field);
    if (to.empty() && !x3d::isX3dField(name, field)) {  // a misspelling or an extension: said
      X3dTranslation::Skipped& s = out.ignored[{name, field}];
      if (s.count++ == 0) s.first_line = line;
    }
    if (to.empty() && name == "TimeSensor" && x3d::isX3dField(name, field))  // X3D's pause and resume: a clock VRML97 has not
      out.notice("left out the TimeSensor field " + field +
                     " (X3D only): tourgen's clocks run as VRML97's, from startTime to stopTime without pauses",
                 line);
    if (to.empty() || connected(to)) continue;  // an X3D-only field (left out), or given by IS
    if (name == "UnlitMaterial" && to == "emissiveColor" && appearance_textured) continue;  // materialFields
    if (to == "colorPerVertex" && colours_per_vertex && isComposedGeometry(name)) continue;  // coloursPerVertex
    const FieldType type = x3d::fieldType(vrml, to);
    std::string raw = a.value();
    if (name == "ColorRGBA" && to == "color") raw = withoutAlpha(raw);
    if (name == "FontStyle" && to == "justify") raw = firstAsBegin(raw);
    if (const x3d::AngleValues angles = x3d::angleValues(vrml, to); angles != x3d::AngleValues::None)
      raw = inRadians(raw, angles == x3d::AngleValues::EveryFourth);
    std::string text;
    if (!value(name, to, type, raw, text)) return false;
    emit("  " + std::string(to) + " " + text);
  }
  const auto given = [&](std::string_view f) {  // a VRML97 field written above
    if (connected(f)) return true;
    for (pugi::xml_attribute a : e.attributes())
      if (x3d::vrmlFieldName(name, a.name()) == f) return true;
    return false;
  };
  if (!materialFields(e, name, given)) return false;
  return true;
}

void Translator::emitHead(pugi::xml_node e, const std::string& type) {
  std::string head = type + " {";
  if (const pugi::xml_attribute def = e.attribute("DEF")) {
    head = "DEF " + out.names.of(def.value(), e) + " " + head;  // a name VRML97 reads
    defined.insert(def.value());
    skipped_defs.erase(def.value());  // a DEF again of a name a node left out had
    def_types[def.value()] =
        std::string_view(e.name()) == "ProtoInstance" ? "proto:" + std::string(e.attribute("name").value()) : e.name();
  }
  emit(head);
}

void Translator::skipDefsOf(pugi::xml_node e) {
  std::vector<pugi::xml_node> pending{e};
  while (!pending.empty()) {
    const pugi::xml_node n = pending.back();
    pending.pop_back();
    if (const pugi::xml_attribute def = n.attribute("DEF")) {
      defined.insert(def.value()), skipped_defs.insert(def.value());
      def_types[def.value()] = n.name();
    }
    for (pugi::xml_node c : n.children())
      if (c.type() == pugi::node_element) pending.push_back(c);
  }
}

}  // namespace x3d_detail
}  // namespace tourgen

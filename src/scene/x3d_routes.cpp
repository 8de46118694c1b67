// X3D's ROUTE as VRML97's ROUTE statement (x3d_translator.h): the nodes it names looked up
// among the DEFs of its scope, its fields among their VRML97 fields and events, and what the
// VRML97 text cannot carry left out with a notice at the ROUTE's line. Coin refuses to read
// a file whose ROUTE names an unknown node, so every ROUTE written here names nodes it has.
#include "x3d_translator.h"

namespace tourgen {
namespace x3d_detail {
namespace {

/// Per-ROUTE notices (a wrong name, a wrong field) said one by one up to this many; the rest
/// are counted under one notice.
constexpr int kMaxRouteNotices = 20;

bool startsWith(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }
bool endsWith(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(s.size() - p.size()) == p;
}

/// The field name without X3D's (and VRML97's) set_ / _changed of an inputOutput field.
std::string bare(const std::string& f) {
  std::string b = f;
  if (startsWith(b, "set_")) b.erase(0, 4);
  if (endsWith(b, "_changed") && b.size() > 8) b.resize(b.size() - 8);
  return b;
}

/// Nodes whose inputs change nothing tourgen draws unless something routes out of them:
/// Scripts (not run), sensors, triggers, filters and toggles (no event fires).
bool eventNode(const std::string& type) {
  return type == "Script" || endsWith(type, "Sensor") || endsWith(type, "Trigger") || endsWith(type, "Filter") ||
         endsWith(type, "Toggle");
}

/// Why a ROUTE from or to a node of X3D type `type`, which the front end does not carry, is
/// left out: one notice per kind of node (said with its count and first line).
std::string uncarriedNotice(const std::string& type) {
  if (type == "IMPORT")
    return "left out the ROUTEs from or to nodes IMPORTed from an Inline: IMPORT is not supported yet (what they "
           "would animate stays at rest)";
  if (type == "IntegerSequencer" || type == "BooleanSequencer")
    return "left out the ROUTEs from or to <" + type +
           ">: X3D's sequencers (and the switches and booleans they drive) are not supported yet; what they drive "
           "stays at rest";
  if (type == "Script") return "left out the ROUTEs from Scripts: tourgen runs no scripts, so what they would "
                               "animate stays at rest";
  if (eventNode(type))
    return "left out the ROUTEs from <" + type +
           ">: tourgen fires no events (a TimeSensor runs from its startTime as written)";
  return "left out the ROUTEs from or to <" + type +
         ">: the X3D front end does not carry this node type (its animation is not supported yet)";
}

}  // namespace

void Translator::routeNotice(const std::string& message, int at) {
  if (route_notices++ < kMaxRouteNotices) return out.notice(message, at);
  out.notice("left out more ROUTEs naming unknown nodes or fields (like the ones before)", at);
}

std::string Translator::routeField(const std::string& def, const std::string& field, bool to,
                                   const std::string& route, int at) {
  const auto it = def_types.find(def);
  const std::string type = it == def_types.end() ? std::string() : it->second;
  if (type.empty()) return field;  // not known here: Coin checks it
  if (skipped_defs.count(def)) {
    const x3d::NodeInfo info = x3d::nodeInfo(type);
    if (info.kind == NodeKind::Same || info.kind == NodeKind::Renamed)  // a carried type inside a node left out
      out.notice("left out the ROUTEs naming nodes inside a node the X3D front end skips", at);
    else if (!(to && eventNode(type)))  // a route into a Script or a sensor alone changes nothing drawn (as VRML97's)
      out.notice(uncarriedNotice(type), at);
    return "";
  }
  if (startsWith(type, "proto:")) {  // a prototype's instance: its declared fields, as written
    const auto p = protos.find(type.substr(6));
    if (p == protos.end()) return field;  // Coin checks it (an external prototype's fields)
    if (p->second.dropped.count(field) || p->second.dropped.count(bare(field))) {
      out.notice("left out the ROUTEs to or from a prototype field that was left out (X3D's type, which Coin cannot "
                 "read)", at);
      return "";
    }
    if (p->second.types.count(field) || p->second.types.count(bare(field))) return field;
    routeNotice("left out " + route + ": the prototype " + type.substr(6) + " declares no field \"" + field + "\"", at);
    return "";
  }
  const x3d::NodeInfo info = x3d::nodeInfo(type);
  const std::string vrml(info.vrml);
  const std::string is = "<" + type + " DEF=\"" + def + "\">";
  if (const x3d::EventKind ev = x3d::eventKind(vrml, field); ev != x3d::EventKind::None) {
    if ((ev == x3d::EventKind::In) == to) return field;
    routeNotice("left out " + route + ": " + field + " is an " + (to ? "output" : "input") + " of " + is +
                    (to ? ", not an input a ROUTE can send to" : ", not an output a ROUTE can send from"),
                at);
    return "";
  }
  const std::string b = bare(field);
  const std::string_view name = x3d::vrmlFieldName(type, b);
  if (vrml == "Switch" && name == "whichChoice") {
    out.notice("left out the ROUTEs to a Switch's whichChoice: switching choices over time is not supported yet (the "
               "Switch shows its whichChoice as written)", at);
    return "";
  }
  if (!name.empty()) return (to ? "set_" : "") + std::string(name) + (to ? "" : "_changed");
  if (x3d::isX3dField(type, b) || (type == "TimeSensor" && (field == "elapsedTime" || field == "isPaused"))) {
    out.notice("left out the ROUTEs from or to X3D-only fields (" + type + "." + b +
                   "): VRML97 has no such field, and their animation is not supported yet", at);
    return "";
  }
  routeNotice("left out " + route + ": " + is + " has no field \"" + field + "\"", at);
  return "";
}

void Translator::importedName(pugi::xml_node e) {
  const pugi::xml_attribute as = e.attribute("AS");
  const std::string name = as && *as.value() ? as.value() : e.attribute("importedDEF").value();
  if (name.empty()) return;
  defined.insert(name), skipped_defs.insert(name);
  def_types[name] = "IMPORT";
}

void Translator::route(pugi::xml_node e) {
  const int at = lineOfOffset(e.offset_debug());
  const std::string from = e.attribute("fromNode").value(), from_field = e.attribute("fromField").value();
  const std::string to = e.attribute("toNode").value(), to_field = e.attribute("toField").value();
  const std::string written = "ROUTE " + from + "." + from_field + " TO " + to + "." + to_field;
  if (from.empty() || from_field.empty() || to.empty() || to_field.empty()) {
    routeNotice("left out a <ROUTE> at line " + std::to_string(at) +
                    ": it needs fromNode, fromField, toNode and toField", at);
    return;
  }
  for (const std::string* n : {&from, &to})
    if (!defined.count(*n)) {
      routeNotice("left out " + written + ": no node is DEF'd \"" + *n + "\" before it" +
                      (bodies.empty() ? "" : " in its prototype's body") + " (a ROUTE names DEF'd nodes)",
                  at);
      return;
    }
  const std::string out_field = routeField(from, from_field, false, written, at);
  if (out_field.empty()) return;
  const std::string in_field = routeField(to, to_field, true, written, at);
  if (in_field.empty()) return;
  Scope& s = scopes.back();
  s.after += "ROUTE " + out.names.of(from, e) + "." + out_field + " TO " + out.names.of(to, e) + "." + in_field + "\n";
  s.after_lines.push_back(at);
}

}  // namespace x3d_detail
}  // namespace tourgen

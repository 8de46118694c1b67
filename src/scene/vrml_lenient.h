#pragma once
// Internal: the lenient pre-pass (issue 17). Before Coin parses a VRML97, VRML 1.0 or
// Inventor ASCII text (the X3D front end's output included), this pass blanks out what
// Coin cannot parse but a VRML browser skips: a node of a type the reader does not know,
// with its whole subtree (and every USE and ROUTE of the names DEF'd in it); a field a
// node does not have, with its value (on built-in nodes and on PROTO instances); an
// EXTERNPROTO none of whose URLs is a local file, with its instances; X3D's IMPORT and
// EXPORT statements (Castle writes them into .wrl files); a built-in node that is no child
// node (a Material, a Box) in a grouping node's children, which Coin would keep (and draw,
// a geometry node) and other browsers leave out. It counts what it
// removed for the warnings. Blanking keeps every line break, so every line number after
// the pass is the file's own. Nodes and fields declared by the file's PROTOs and
// EXTERNPROTOs are known; so are an Inventor node's own `fields [ ... ]`.
//
// The pass never fails: where the text is malformed it stops and leaves the rest to the
// parser, which reports the syntax error at its line. Its work is linear in the text.
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace tourgen {

/// How a field's value is written, as far as stepping over it goes.
enum class VrmlValue {
  Unknown,  ///< the node has no such field
  Node,     ///< SFNode: a node, USE name, or NULL
  Nodes,    ///< MFNode: a node or a [ list ] of them
  Word,     ///< an enum or bit mask (VRML 1.0): one word, or ( A | B )
  Text,     ///< SFString / MFString: a string (VRML 1.0: or a word), or a [ list ]
  Other,    ///< numbers and booleans: a run of them, or a [ list ]
};

/// What the reader after the pass parses (load_vrml.cpp asks Coin).
struct VrmlVocabulary {
  virtual ~VrmlVocabulary() = default;
  /// A built-in node type the reader parses.
  virtual bool knowsNode(const std::string& type) const = 0;
  /// A built-in node type that has no geometry and that the reader would refuse or
  /// complain about (Sound): left out without a word.
  virtual bool leftOutSilently(const std::string& type) const = 0;
  /// The field `field` of built-in node `type`; Other (never Unknown) for a type whose
  /// fields cannot be listed.
  virtual VrmlValue fieldOf(const std::string& type, const std::string& field) const = 0;
  /// Whether built-in node `type` may stand in a grouping node's children (VRML97: not a
  /// geometry node, Material, Appearance, texture, Coordinate, Color, Normal, ...).
  virtual bool isChildNode(const std::string& type) const {
    (void)type;
    return true;
  }
  /// The default value of field `field` of built-in node `type` as VRML text ("1 1 1",
  /// "[ ]", "NULL"); "" when the node has no such field.
  virtual std::string fieldDefault(const std::string& type, const std::string& field) const {
    (void)type, (void)field;
    return "";
  }
  /// True when one of an EXTERNPROTO's URLs names a local file.
  virtual bool externProtoFound(const std::vector<std::string>& urls) const = 0;
};

/// What the pass removed: per kind, how many and the first line.
struct LenientReport {
  struct Count {
    int count = 0, first_line = 0;
  };
  std::map<std::string, Count> nodes;            ///< unknown node type -> nodes skipped
  std::map<std::string, Count> geometry;         ///< of those, the ones in a geometry field
  std::map<std::pair<std::string, std::string>, Count> fields;  ///< (node type, field) -> ignored
  std::map<std::string, Count> extern_protos;    ///< EXTERNPROTO not found -> its declaration line, instances
  std::map<std::string, Count> statements;       ///< X3D's IMPORT / EXPORT in a VRML97 file -> skipped
  std::map<std::string, Count> non_children;     ///< built-in type that is no child node, in children -> left out
  Count uses;  ///< USEs of a node that was removed, or that stood inside one (an EXTERNPROTO's instance too)
  int geometryNodes() const;                     ///< skipped nodes that stood in a geometry field
  bool empty() const {
    return nodes.empty() && fields.empty() && extern_protos.empty() && statements.empty() && non_children.empty() &&
           uses.count == 0;
  }
};

/// Blanks, in place, what `vocab` says the reader cannot parse (see above). A node body
/// may hold child nodes directly (VRML 1.0 and Inventor groups) as well as fields.
/// `max_depth` bounds the nesting the pass follows.
void stripUnknownVrml(std::string& text, const VrmlVocabulary& vocab, int max_depth, LenientReport& report);

}  // namespace tourgen

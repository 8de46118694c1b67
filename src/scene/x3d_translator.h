#pragma once
// Internal to the X3D XML translation (x3d_translate.h): the Translator, which walks the
// X3D elements and writes the VRML97 text, and the small text helpers its files share.
// Its methods are defined by subject:
//   x3d_translate.cpp     the entry point (translateX3dXml), the walk over the nodes: a node,
//                         its attributes, its children placed in their fields, DEF/USE
//   x3d_field_values.cpp  an attribute's text as a VRML97 field value (numbers, booleans,
//                         strings, angles in radians, RGBA as RGB)
//   x3d_prototypes.cpp    ProtoDeclare / ExternProtoDeclare / ProtoInstance as PROTO /
//                         EXTERNPROTO, IS, fieldValue, an external prototype's file read for
//                         its default containerField, PROTOs declared inside a node hoisted and
//                         renamed
//   x3d_appearance.cpp    X3D 4.0 materials (and their textures), visible, FontStyle
//   x3d_geometry.cpp      composed geometry, colours per vertex, LineSet, Geometry2D surfaces
//                         (computed by x3d_geometry2d.h) as IndexedFaceSets
//   x3d_routes.cpp        ROUTE as VRML97's ROUTE statement: its nodes and fields checked, the
//                         ones tourgen cannot carry left out with a notice
#include <pugixml.hpp>

#include <algorithm>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "x3d_geometry2d.h"
#include "x3d_tables.h"
#include "x3d_translate.h"

namespace tourgen {

class AssetRoot;

namespace x3d_detail {

using x3d::FieldType;
using x3d::NodeKind;

// Text helpers (x3d_field_values.cpp unless said).

/// `s` without the white space at either end.
std::string trimmed(std::string_view s);
/// `v` as the VRML97 text writes a number ("%.9g").
std::string decimal(double v);
/// How many numbers an X3D list attribute holds (a Coordinate's point: three per point).
std::size_t numberCount(const std::string& text);
/// Every fourth number out: RGBA colours as VRML97's RGB.
std::string withoutAlpha(const std::string& v);
/// True for X3D's composed geometry: the triangle and quad sets, strips and fans (x3d_geometry.cpp).
bool isComposedGeometry(const std::string& name);
/// X3D FontStyle's justify: FIRST as VRML97's BEGIN, which Coin draws it as (x3d_appearance.cpp).
std::string firstAsBegin(const std::string& raw);

/// The DEFs of the nodes being written: a USE of the latest DEF of its name while that
/// node is still open is a cycle. A DEF on the list while this lives (none for "").
struct OpenDefs {
  std::vector<std::pair<std::string, long>> open;  // name, which DEF of it
  std::map<std::string, long> latest;              // name -> its latest DEF
  long serials = 0;
  bool isOpen(const std::string& name) const {
    auto it = latest.find(name);
    return it != latest.end() && std::find(open.begin(), open.end(), std::pair{name, it->second}) != open.end();
  }
};
struct OpenDef {
  OpenDefs& defs;
  const bool on;
  OpenDef(OpenDefs& d, const char* name) : defs(d), on(name && *name) {
    if (!on) return;
    defs.latest[name] = ++defs.serials;
    defs.open.push_back({name, defs.serials});
  }
  ~OpenDef() {
    if (on) defs.open.pop_back();
  }
  OpenDef(const OpenDef&) = delete;
  OpenDef& operator=(const OpenDef&) = delete;
};

/// One translation of one X3D XML file into `out` (translateX3dXml makes it and writes the
/// <Scene>'s nodes with node()). Every method that returns bool returns false after an
/// error, said once in `diag` (fail()); the first error ends the translation.
struct Translator {
  Translator(const std::string& path, int max_depth, const AssetRoot* asset_root, X3dTranslation& out,
             Diagnostics& diag)
      : path(path), max_depth(max_depth), out(out), diag(diag), asset_root(asset_root) {}

  // --- The file, the output, where the writing is (x3d_translate.cpp) ---
  const std::string& path;
  int max_depth;
  X3dTranslation& out;
  Diagnostics& diag;
  const AssetRoot* asset_root;             // where an external prototype's file may lie (null: not read)
  std::vector<std::size_t> newlines;       // offsets of '\n' in the X3D text
  int line = 1;                            // the X3D line of what is being written
  bool failed = false;
  double length_unit = 1, angle_unit = 1;  // <unit> (X3D 3.3): metres, radians per file unit

  /// The X3D line of byte `offset` of the X3D text.
  int lineOfOffset(std::ptrdiff_t offset) const;
  /// Appends one line of VRML97 text, mapped to the X3D line `line`.
  void emit(const std::string& text);
  /// The error `message` at X3D line `at` (only the first is said); returns false.
  bool fail(int at, const std::string& message);

  // --- The walk over the nodes (x3d_translate.cpp) ---

  /// Writes element `e` as a VRML97 node; `wrote` says whether it wrote anything (a node
  /// left out writes nothing). False after an error. A node with visible FALSE goes into a
  /// Switch that draws none of its choices; then nodeInUnits().
  bool node(pugi::xml_node e, int depth, bool& wrote);
  /// nodeItself(), an Inline in a file with a length unit put back in the inlined file's own
  /// units (its file has its own <unit>s).
  bool nodeInUnits(pugi::xml_node e, int depth, bool& wrote);
  /// The node as such: a USE, a node left out (counted, its DEFs noted), a prototype's
  /// declaration or instance, or its head, fields, IS lines and children by field.
  bool nodeItself(pugi::xml_node e, int depth, bool& wrote);
  /// The attributes of `e` (X3D node `name`, VRML97 node `vrml`) as VRML97 fields, those
  /// `connected` by IS left out, and the fields its X3D 4.0 material implies (materialFields).
  bool attributes(pugi::xml_node e, const std::string& name, std::string_view vrml,
                  const std::function<bool(std::string_view)>& connected);
  /// Whether child `c` (node info `ci`) of <`name`> goes into its `container` (VRML97
  /// `field`, of `type`): it fits; it is left out, with a notice (a field `name` has in no
  /// X3D version, or a node that is no child node in a grouping field); or it is refused,
  /// with one error (a node of another kind in a node field, or a field that holds no nodes).
  enum class Placement { Fits, LeftOut, Refused };
  Placement placement(const std::string& name, pugi::xml_node c, const x3d::NodeInfo& ci, const std::string& container,
                      const std::string& field, FieldType type);

  // --- DEF and USE (x3d_translate.cpp) ---
  std::set<std::string> defined;       // DEF names so far (X3D: a USE follows its DEF)
  std::set<std::string> skipped_defs;  // of those, the ones on nodes left out
  OpenDefs open_defs;                  // the DEFs of the nodes being written (a USE of one is a cycle)
  /// The X3D type of each name in `defined` ("ProtoInstance" nodes as "proto:" + the prototype's
  /// name), for checking a ROUTE's fields.
  std::map<std::string, std::string> def_types;

  /// "[DEF name] Type {": a node's first line; its DEF name is defined from here on.
  void emitHead(pugi::xml_node e, const std::string& type);
  /// The DEF names on `e` and on every element inside it, which is left out: defined (a
  /// later USE of one is no error) and skipped (a later USE is left out too, with a notice).
  /// Iterative: the subtree may be as deep as the file.
  void skipDefsOf(pugi::xml_node e);

  // --- Field values (x3d_field_values.cpp) ---

  /// One attribute as a VRML97 field value; false (and the error) when it cannot be.
  bool value(std::string_view x3d_node, std::string_view field, FieldType type, const std::string& raw,
             std::string& text);
  /// The angles among the numbers of `raw` (all, or every fourth: a rotation's) in radians.
  std::string inRadians(const std::string& raw, bool every_fourth) const;

  // --- Prototypes (x3d_prototypes.cpp) ---
  struct Proto {
    std::map<std::string, std::string> types;  // field -> VRML97 type
    std::set<std::string> dropped;             // fields of X3D types Coin cannot read: left out
    std::set<std::string> rgba;                // fields of X3D's RGBA types, written as RGB
    std::string container;                     // where an instance goes by default
    std::string vrml_name;                     // its PROTO's name in the VRML97 text
    std::vector<std::string> urls;             // an external one's, until its container is read
    std::string container_note;                // why an external one's container is not known
  };
  std::map<std::string, Proto> protos;         // declared so far (X3D: before their use)
  std::vector<Proto> bodies;                   // the prototypes whose bodies are being written
  std::set<std::string> written_proto_names;   // every PROTO name written so far
  std::set<std::string> declared_proto_names;  // every prototype name the file declares
  /// Where a PROTO declared inside a node goes: before the statement being written of the
  /// file's top or of the body being written (VRML97 has PROTOs only there).
  struct Scope {
    std::size_t text_mark = 0, line_mark = 0;  // the statement's start in out.vrml, out.x3d_line
    std::string text;                          // the PROTOs to put there
    std::vector<int> lines;
    std::string after;                         // the ROUTEs to put after it (x3d_routes.cpp)
    std::vector<int> after_lines;
    std::map<std::string, std::optional<Proto>> hidden;  // prototypes declared in it: name -> the one outside
  };
  std::vector<Scope> scopes;  // the file's top, then the body being written
  std::vector<pugi::xml_node> hoisting;  // the ProtoDeclares being written ahead of their statement
  /// Notes in the innermost Scope the prototype named `n` outside (or none) before a
  /// declaration of that name replaces it, for the scope's end to give it back.
  void declaringInScope(const std::string& n);
  /// For a USE among the field defaults of the hoisted ProtoDeclare being written: the node
  /// DEF'd before that declaration (in its scope) it names, which the hoisted text must write
  /// again (DEF'd again) as its written place comes before that DEF; none when the USE can
  /// stay one (or is wrong: its own message says so).
  pugi::xml_node outerDefOfUse(pugi::xml_node use);

  /// <ProtoDeclare> / <ExternProtoDeclare> as VRML97's PROTO / EXTERNPROTO statement, named
  /// as in X3D unless a PROTO of that name was written before (Coin keeps a name's first
  /// PROTO; X3D's later declaration hides the earlier one): then as NAME_k, a name the file
  /// does not declare. A field of a type Coin cannot read is left out (and said), with
  /// every IS to it and every fieldValue of it.
  bool protoDeclare(pugi::xml_node e, int depth, bool external);
  /// <ProtoInstance> as an instance of its PROTO, with its fieldValues and IS connections;
  /// those of fields the prototype does not declare, or left out, are left out (and said).
  bool protoInstance(pugi::xml_node e, int depth, bool& wrote);
  /// A node-valued value: the element children of `holder`, for a field of kind `type`.
  bool nodeValue(pugi::xml_node holder, const std::string& field, FieldType type, int depth);
  /// A value of prototype field `field` as X3D writes it, made the VRML97 text's: its
  /// rotations' angles in radians, an RGBA colour's alpha dropped.
  std::string protoFieldText(const Proto& proto, const std::string& field, const std::string& raw) const;
  /// The <IS> connections of `e`: nodeField -> protoField.
  std::vector<std::pair<std::string, std::string>> connections(pugi::xml_node e);
  /// The "field IS protoField" lines of built-in node `e` (X3D type `name`, VRML97 type
  /// `vrml`); returns the connections written. One to a field the VRML97 node has not (an
  /// X3D-only field, or none of the node's at all) or to a prototype field left out is
  /// left out, and said.
  std::vector<std::pair<std::string, std::string>> isLines(pugi::xml_node e, const std::string& name,
                                                           std::string_view vrml);
  /// True (and said) when `proto_field` is a field of the prototype being written that
  /// was left out: an <IS> to it is left out too.
  bool toDroppedField(const std::string& proto_field);
  /// The field a ProtoInstance goes into by default: its prototype's first node's; an
  /// external prototype's read from its file, once, when an instance first asks. When that
  /// cannot be read: the instance's containerField if it gives one, else "children".
  std::string instanceContainer(pugi::xml_node c);
  /// Why the instance `c` of an external prototype has no known default field ("" when it
  /// has one, or is not such an instance), for the message when "children" does not fit.
  std::string containerNote(pugi::xml_node c) const;
  /// Marks the start of a statement of the innermost scope (Scope).
  void statementStart();
  /// Puts the PROTOs declared inside the statement just written before it, and the ROUTEs
  /// met inside it after it.
  void statementEnd();
  /// A <ProtoDeclare> or <ExternProtoDeclare> `c` among the nodes of a field: written
  /// before the statement being written (Scope) under a name no PROTO written before has,
  /// known from there to the end of that scope (the file, or the PROTO body). A USE in its
  /// field defaults of a node DEF'd before it is written as that node (outerDefOfUse()).
  bool hoistedProto(pugi::xml_node c, int depth);

  // --- X3D 4.0 materials, visible (x3d_appearance.cpp) ---
  std::set<pugi::xml_node> hoisted{};                        // material textures written as the Appearance's
  std::map<std::string, pugi::xml_node> material_texture{};  // DEF'd material -> its drawn texture (for a USE)
  bool appearance_textured = false;                          // the Appearance being written draws a texture
  std::set<std::string> hidden_defs{};                       // DEF names of nodes with visible FALSE
  std::unique_ptr<pugi::xml_document> scratch{};             // USE elements the translation makes (when needed)

  /// The texture material `m` draws (its element, or a USE of it), or none.
  pugi::xml_node drawnTexture(pugi::xml_node m);
  /// X3D 4.0 keeps a material's textures inside it; VRML97 (and the renderer) has one
  /// texture, the Appearance's. An Appearance without a texture of its own takes its
  /// material's drawn texture (drawnTexture) as its texture. Sets appearance_textured.
  void hoistMaterialTexture(std::vector<std::pair<std::string, std::vector<pugi::xml_node>>>& fields);
  /// True when `c`, in field `container` of `material`, is one of an X3D 4.0 material's
  /// textures: not written there (VRML97's Material has none). The drawn one went to the
  /// Appearance (hoistMaterialTexture); any other is said, and its DEFs noted as skipped.
  bool materialTexture(const std::string& material, pugi::xml_node c, const std::string& container);
  /// A field of an X3D material given as numbers: `defaults` when absent; false (and the error) when not numbers.
  bool materialNumbers(pugi::xml_node e, const char* field, std::vector<double> defaults, std::vector<double>& v);
  /// The VRML97 Material fields an X3D 4.0 PhysicalMaterial or UnlitMaterial implies beyond
  /// the ones written from its attributes (`given`: a VRML97 field written or connected); the
  /// formulas at its definition.
  bool materialFields(pugi::xml_node e, const std::string& name, const std::function<bool(std::string_view)>& given);
  /// True when `e` is not drawn: visible FALSE (X3D 4.0's X3DBoundedObject), or a USE of
  /// such a node. Notes `e`'s DEF as hidden, or as not any more.
  bool invisible(pugi::xml_node e);

  // --- Routes (x3d_routes.cpp) ---
  int route_notices = 0;  // per-ROUTE notices so far (bounded: kMaxRouteNotices)

  /// <ROUTE fromNode fromField toNode toField/> `e` as "ROUTE a.f TO b.g", put after the
  /// statement being written (Scope: VRML97 reads ROUTEs among statements, after their
  /// nodes' DEFs), its names as the VRML97 text writes them and its fields by their VRML97
  /// names (an inputOutput field as set_x when routed to, x_changed when routed from).
  /// Left out with a notice at its line: a ROUTE naming no node DEF'd before it (in its
  /// scope), or a field its node has not, or an input as its source or an output as its
  /// target; one from or to a node the front end does not carry (sequencers, Scripts,
  /// sensors, X3D-only nodes), an X3D-only field, or a Switch's whichChoice (not supported yet).
  void route(pugi::xml_node e);
  /// The VRML97 name of field `field` of DEF'd node `def` for a ROUTE (`to`: its target),
  /// or "" after a notice saying why it cannot be routed (`route`: the ROUTE as written).
  std::string routeField(const std::string& def, const std::string& field, bool to, const std::string& route, int at);
  /// <IMPORT inlineDEF importedDEF AS/>: not carried (VRML97 has no IMPORT), its name (AS, or
  /// importedDEF) noted as a node left out, so that a ROUTE naming it says so.
  void importedName(pugi::xml_node e);
  /// A per-ROUTE notice (its text names the route), bounded in number.
  void routeNotice(const std::string& message, int at);

  // --- Geometry (x3d_geometry.cpp) ---
  std::map<std::string, std::size_t> points_of;  // DEF'd Coordinate -> its point count
  bool colours_per_vertex = false;  // composed geometry whose colorPerVertex FALSE is overridden

  /// The points of the Coordinate (or CoordinateDouble) child of `e`; 0 when it has none,
  /// or USEs one this translation has not counted.
  std::size_t coordinatePoints(pugi::xml_node e) const;
  /// The coordIndex of X3D's LineSet as an IndexedLineSet: one polyline per vertexCount
  /// value [Limit: each >= 2], over consecutive points of its Coordinate; false (and the
  /// error) when vertexCount is not whole numbers, holds one below 2, or asks for more
  /// points than the Coordinate has.
  bool lineSet(pugi::xml_node e);
  /// The coordIndex (and creaseAngle) of X3D's composed geometry as an IndexedFaceSet:
  /// triangles and quads from `index` or from consecutive points, strips and fans split
  /// into triangles (a strip's every other triangle turned, to keep its winding).
  /// Generated normals are smooth where normalPerVertex (the default) asks for them.
  bool composed(pugi::xml_node e, const std::string& name);
  /// X3D's composed geometry takes its colours per vertex whatever its colorPerVertex says
  /// (ISO/IEC 19775-1, the Rendering component's triangle and quad sets). True when `e`
  /// says FALSE and is to be written per vertex (colorPerVertex left out), said; a Color of
  /// fewer colours than the points `index` uses keeps its colours per face, as authored.
  bool coloursPerVertex(pugi::xml_node e, const std::string& name, const std::vector<long long>& index);
  /// A Geometry2D surface (x3d_geometry2d.h) of `e`; false when it is left out (said, or
  /// an error when a field is not a number).
  bool surface2DOf(pugi::xml_node e, const std::string& name, x3d::Surface2D& s);
  /// Surface `s` as the fields of an IndexedFaceSet: its points in z = 0, texture
  /// coordinates, faces and solid (X3D's default for Geometry2D: FALSE, two-sided).
  bool writeSurface2D(pugi::xml_node e, const std::string& name, const x3d::Surface2D& s);
};

}  // namespace x3d_detail
}  // namespace tourgen

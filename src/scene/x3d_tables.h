#pragma once
// Internal: what the X3D front end knows about X3D's nodes and fields, in one place
// (issue 16). The front end (x3d_translate.h) writes each X3D node as the VRML97 node
// Coin3D reads; these tables say which node that is, where a child goes when its
// containerField is not given, which fields are text (quoted when written) or booleans
// (true -> TRUE), which X3D fields a VRML97 node does not have, and which fields are
// named differently in VRML97 (Switch.children -> choice, LOD.children -> level).
// Facts from the X3D 4.0 unified object model (Web3D), not its code.
#include <string_view>

namespace tourgen::x3d {

/// How a node is carried into VRML97.
enum class NodeKind {
  Same,      ///< the VRML97 node of that name, fields as they are (minus the dropped ones)
  Renamed,   ///< a VRML97 node of another name (StaticGroup -> Group, OrthoViewpoint -> Viewpoint)
  Skipped,   ///< no geometry, and nothing to say (sensors, sequencers, Script, metadata)
  Unknown,   ///< not in the tables: skipped with a warning and a count per type
};

struct NodeInfo {
  NodeKind kind = NodeKind::Unknown;
  std::string_view vrml;       ///< the VRML97 node it is written as (Same, Renamed)
  std::string_view container;  ///< its default containerField ("children", "geometry", ...)
};

/// The entry for an X3D element name (a node type).
NodeInfo nodeInfo(std::string_view x3d_name);

/// A VRML97 field's kind, as far as writing it goes. SFOther: one value of numbers (a
/// float, a vector, a rotation), written as X3D has it; MFOther: any count of them, in
/// brackets. Absent: the VRML97 node has no such field.
enum class FieldType { Absent, SFOther, MFOther, SFString, MFString, SFBool, MFBool, SFNode, MFNode };

/// The kind of field `field` of VRML97 node `vrml_node`.
FieldType fieldType(std::string_view vrml_node, std::string_view field);

/// The VRML97 name of field `x3d_field` of X3D node `x3d_node` (the same name for most;
/// Switch.children -> choice, PhysicalMaterial.baseColor -> diffuseColor); empty when the
/// VRML97 node has no such field and it is left out (X3D additions such as
/// Viewpoint.centerOfRotation, PointLight.global, or a node's metadata).
std::string_view vrmlFieldName(std::string_view x3d_node, std::string_view x3d_field);

/// True when `x3d_field` is a field of X3D node `x3d_node` (carried into VRML97 or left out
/// as X3D-only); false for a misspelling or an extension.
bool isX3dField(std::string_view x3d_node, std::string_view x3d_field);

/// Whether `event` is an eventIn (In) or eventOut (Out) of VRML97 node `vrml_node` that a
/// ROUTE may name (an interpolator's set_fraction and value_changed, a TimeSensor's
/// fraction_changed, a Viewpoint's set_bind, ...); None when it is no event of the node (its
/// exposedFields are fields: fieldType).
enum class EventKind { None, In, Out };
EventKind eventKind(std::string_view vrml_node, std::string_view event);

/// Which numbers of a field are angles, for X3D's UNIT angle (X3D 3.3): none, every one
/// (fieldOfView, creaseAngle, Background's skyAngle), or every fourth (a rotation's angle).
enum class AngleValues { None, All, EveryFourth };

/// The angles of field `field` of VRML97 node `vrml_node`.
AngleValues angleValues(std::string_view vrml_node, std::string_view field);

}  // namespace tourgen::x3d

// The X3D node and field tables (x3d_tables.h). Each VRML97 node Coin reads is listed with
// its fields and their kinds: s SFString, S MFString, b SFBool, B MFBool, n SFNode,
// N MFNode, o another single value (numbers, a vector), m several numbers (written in
// brackets). X3D nodes that become another VRML97 node, and X3D fields that are named
// differently or do not exist in VRML97, follow.
#include "x3d_tables.h"

#include <algorithm>
#include <array>
#include <utility>

namespace tourgen::x3d {
namespace {

struct VrmlNode {
  std::string_view name;
  std::string_view container;  ///< its default containerField in X3D
  std::string_view fields;     ///< "name:k name:k ..."
};

// VRML97 (ISO/IEC 14772-1) nodes, as X3D writes them; bboxCenter/bboxSize on every group.
constexpr std::array<VrmlNode, 47> kVrml = {{
    {"Anchor", "children", "children:N description:s parameter:S url:S bboxCenter:o bboxSize:o"},
    {"Appearance", "appearance", "material:n texture:n textureTransform:n"},
    {"AudioClip", "source", "description:s loop:b pitch:o startTime:o stopTime:o url:S"},
    {"Background", "children",
     "groundAngle:m groundColor:m backUrl:S bottomUrl:S frontUrl:S leftUrl:S rightUrl:S topUrl:S skyAngle:m "
     "skyColor:m"},
    {"Billboard", "children", "axisOfRotation:o children:N bboxCenter:o bboxSize:o"},
    {"Box", "geometry", "size:o"},
    {"Collision", "children", "children:N collide:b bboxCenter:o bboxSize:o proxy:n"},
    {"Color", "color", "color:m"},
    {"ColorInterpolator", "children", "key:m keyValue:m"},
    {"Cone", "geometry", "bottomRadius:o height:o side:b bottom:b"},
    {"Coordinate", "coord", "point:m"},
    {"CoordinateInterpolator", "children", "key:m keyValue:m"},
    {"Cylinder", "geometry", "bottom:b height:o radius:o side:b top:b"},
    {"DirectionalLight", "children", "ambientIntensity:o color:o direction:o intensity:o on:b"},
    {"ElevationGrid", "geometry",
     "color:n normal:n texCoord:n height:m ccw:b colorPerVertex:b creaseAngle:o normalPerVertex:b solid:b "
     "xDimension:o xSpacing:o zDimension:o zSpacing:o"},
    {"Extrusion", "geometry",
     "beginCap:b ccw:b convex:b creaseAngle:o crossSection:m endCap:b orientation:m scale:m solid:b spine:m"},
    {"Fog", "children", "color:o fogType:s visibilityRange:o"},
    {"FontStyle", "fontStyle",
     "family:S horizontal:b justify:S language:s leftToRight:b size:o spacing:o style:s topToBottom:b"},
    {"Group", "children", "children:N bboxCenter:o bboxSize:o"},
    {"ImageTexture", "texture", "url:S repeatS:b repeatT:b"},
    {"IndexedFaceSet", "geometry",
     "color:n coord:n normal:n texCoord:n ccw:b colorIndex:m colorPerVertex:b convex:b coordIndex:m "
     "creaseAngle:o normalIndex:m normalPerVertex:b solid:b texCoordIndex:m"},
    {"IndexedLineSet", "geometry", "color:n coord:n colorIndex:m colorPerVertex:b coordIndex:m"},
    {"Inline", "children", "url:S bboxCenter:o bboxSize:o"},
    {"LOD", "children", "level:N center:o range:m"},
    {"Material", "material",
     "ambientIntensity:o diffuseColor:o emissiveColor:o shininess:o specularColor:o transparency:o"},
    {"MovieTexture", "texture", "loop:b speed:o startTime:o stopTime:o url:S repeatS:b repeatT:b"},
    {"NavigationInfo", "children", "avatarSize:m headlight:b speed:o type:S visibilityLimit:o"},
    {"Normal", "normal", "vector:m"},
    {"NormalInterpolator", "children", "key:m keyValue:m"},
    {"OrientationInterpolator", "children", "key:m keyValue:m"},
    {"PixelTexture", "texture", "image:o repeatS:b repeatT:b"},  // an SFImage: no brackets
    {"PointLight", "children",
     "ambientIntensity:o attenuation:o color:o intensity:o location:o on:b radius:o"},
    {"PointSet", "geometry", "color:n coord:n"},
    {"PositionInterpolator", "children", "key:m keyValue:m"},
    {"ScalarInterpolator", "children", "key:m keyValue:m"},
    {"Shape", "children", "appearance:n geometry:n"},
    {"Sound", "children",
     "direction:o intensity:o location:o maxBack:o maxFront:o minBack:o minFront:o priority:o source:n "
     "spatialize:b"},
    {"Sphere", "geometry", "radius:o"},
    {"SpotLight", "children",
     "ambientIntensity:o attenuation:o beamWidth:o color:o cutOffAngle:o direction:o intensity:o location:o on:b "
     "radius:o"},
    {"Switch", "children", "choice:N whichChoice:o"},
    {"Text", "geometry", "string:S fontStyle:n length:m maxExtent:o"},
    {"TextureCoordinate", "texCoord", "point:m"},
    {"TextureTransform", "textureTransform", "center:o rotation:o scale:o translation:o"},
    {"TimeSensor", "children", "cycleInterval:o enabled:b loop:b startTime:o stopTime:o"},
    {"Transform", "children",
     "center:o children:N rotation:o scale:o scaleOrientation:o translation:o bboxCenter:o bboxSize:o"},
    {"Viewpoint", "children", "fieldOfView:o jump:b orientation:o position:o description:s"},
    {"WorldInfo", "children", "info:S title:s"},
}};

/// X3D nodes written as another VRML97 node, and their fields' VRML97 names ("" = left out).
struct Renamed {
  std::string_view x3d, vrml, container;
  std::string_view fields;  ///< "x3dName=vrmlName ..." (vrmlName empty: left out); others as they are
};
constexpr std::array<Renamed, 28> kRenamed = {{
    // X3D's composed geometry: an IndexedFaceSet whose coordIndex the translation makes
    // from index / stripCount / fanCount / vertexCount (x3d_geometry.cpp).
    {"IndexedTriangleSet", "IndexedFaceSet", "geometry", "index="},
    {"TriangleSet", "IndexedFaceSet", "geometry", ""},
    {"IndexedQuadSet", "IndexedFaceSet", "geometry", "index="},
    {"QuadSet", "IndexedFaceSet", "geometry", ""},
    {"IndexedTriangleStripSet", "IndexedFaceSet", "geometry", "index="},
    {"IndexedTriangleFanSet", "IndexedFaceSet", "geometry", "index="},
    {"TriangleStripSet", "IndexedFaceSet", "geometry", "stripCount="},
    {"TriangleFanSet", "IndexedFaceSet", "geometry", "fanCount="},
    // X3D's LineSet: an IndexedLineSet whose coordIndex the translation makes from vertexCount
    // (lines: the scene walk skips them with its warning, as it does VRML97's).
    {"LineSet", "IndexedLineSet", "geometry", "vertexCount="},
    {"StaticGroup", "Group", "children", ""},
    {"CADAssembly", "Group", "children", "name="},
    {"CADLayer", "Group", "children", "name= visible="},
    {"CADPart", "Transform", "children", "name="},
    {"CADFace", "Group", "children", "name= shape=children"},
    {"OrthoViewpoint", "Viewpoint", "children", "fieldOfView= centerOfRotation="},
    {"CoordinateDouble", "Coordinate", "coord", ""},
    {"TwoSidedMaterial", "Material", "material",
     "backAmbientIntensity= backDiffuseColor= backEmissiveColor= backShininess= backSpecularColor= "
     "backTransparency= separateBackColor="},
    {"PhysicalMaterial", "Material", "material",
     "baseColor=diffuseColor metallic= roughness= normalScale= occlusionStrength= baseTexture= baseTextureMapping= "
     "emissiveTexture= emissiveTextureMapping= metallicRoughnessTexture= metallicRoughnessTextureMapping= "
     "normalTexture= normalTextureMapping= occlusionTexture= occlusionTextureMapping="},
    {"ColorRGBA", "Color", "color", ""},  // the alpha is dropped by the translation
    // X3D 4.0's unlit material: a Material that only glows (x3d_appearance.cpp writes its
    // diffuse and specular colours black).
    {"UnlitMaterial", "Material", "material",
     "emissiveTexture= emissiveTextureMapping= normalScale= normalTexture= normalTextureMapping="},
    // Geometry2D surfaces: IndexedFaceSets whose points x3d_geometry2d.h makes from these fields.
    {"Rectangle2D", "IndexedFaceSet", "geometry", "size= solid="},
    {"TriangleSet2D", "IndexedFaceSet", "geometry", "vertices= solid="},
    {"Disk2D", "IndexedFaceSet", "geometry", "innerRadius= outerRadius= solid="},
    {"ArcClose2D", "IndexedFaceSet", "geometry", "closureType= endAngle= radius= startAngle= solid="},
    // Geometry2D lines and points: no surface, left out with a warning by the translation.
    {"Polyline2D", "IndexedLineSet", "geometry", "lineSegments="},
    {"Arc2D", "IndexedLineSet", "geometry", "endAngle= radius= startAngle="},
    {"Circle2D", "IndexedLineSet", "geometry", "radius="},
    {"Polypoint2D", "PointSet", "geometry", "point="},
}};

// Nodes with no geometry that are skipped without a word (X3D's behaviour nodes tourgen does
// not evaluate). A ROUTE from or to one of them is left out with a notice (x3d_routes.cpp).
constexpr std::array<std::string_view, 35> kSkipped = {
    "Script", "TouchSensor", "PlaneSensor", "CylinderSensor", "SphereSensor", "ProximitySensor",
    "VisibilitySensor", "KeySensor", "StringSensor", "TransformSensor", "LoadSensor", "PositionInterpolator2D",
    "CoordinateInterpolator2D", "EaseInEaseOut", "BooleanFilter", "BooleanToggle", "BooleanTrigger",
    "BooleanSequencer", "IntegerSequencer", "IntegerTrigger", "TimeTrigger", "MetadataString", "MetadataFloat",
    "MetadataInteger", "MetadataDouble", "MetadataBoolean", "MetadataSet", "Sound", "AudioClip", "MovieTexture",
    "WorldInfo", "Fog", "ROUTE", "IMPORT", "EXPORT"};

// X3D fields (inputOutput or initializeOnly) of the nodes above that VRML97 has not, left out
// without a word (from the X3D 4.0 unified object model): an attribute of a carried node
// that is neither these nor a VRML97 field is a misspelling or an extension, and warned of.
constexpr std::array<std::pair<std::string_view, std::string_view>, 49> kX3dOnly = {{
    {"Anchor", "autoRefresh autoRefreshTimeLimit bboxDisplay load visible"},
    {"Appearance", "acousticProperties alphaCutoff alphaMode backMaterial fillProperties lineProperties pointProperties shaders"},
    {"AudioClip", "autoRefresh autoRefreshTimeLimit enabled gain load pauseTime resumeTime"},
    {"Background", "transparency"},
    {"Billboard", "bboxDisplay visible"},
    {"Box", "solid"},
    {"CADAssembly", "bboxDisplay visible"},
    {"CADFace", "bboxDisplay visible"},
    {"CADLayer", "bboxDisplay"},
    {"CADPart", "bboxDisplay visible"},
    {"Collision", "bboxDisplay description enabled visible"},
    {"Cone", "solid"},
    {"Cylinder", "solid"},
    {"DirectionalLight", "global shadowIntensity shadows"},
    {"ElevationGrid", "attrib fogCoord"},
    {"Group", "bboxDisplay visible"},
    {"ImageTexture", "autoRefresh autoRefreshTimeLimit description load textureProperties"},
    {"IndexedFaceSet", "attrib fogCoord"},
    {"IndexedLineSet", "attrib fogCoord normal"},
    {"IndexedQuadSet", "attrib fogCoord"},
    {"IndexedTriangleFanSet", "attrib fogCoord"},
    {"IndexedTriangleSet", "attrib fogCoord"},
    {"IndexedTriangleStripSet", "attrib fogCoord"},
    {"Inline", "autoRefresh autoRefreshTimeLimit bboxDisplay description global load visible"},
    {"LineSet", "attrib fogCoord normal"},
    {"LOD", "bboxCenter bboxDisplay bboxSize forceTransitions visible"},
    {"Material", "ambientTexture ambientTextureMapping diffuseTexture diffuseTextureMapping emissiveTexture emissiveTextureMapping normalScale normalTexture normalTextureMapping occlusionStrength occlusionTexture occlusionTextureMapping shininessTexture shininessTextureMapping specularTexture specularTextureMapping"},
    {"MovieTexture", "autoRefresh autoRefreshTimeLimit description enabled gain load pauseTime pitch resumeTime textureProperties"},
    {"NavigationInfo", "transitionTime transitionType"},
    {"OrthoViewpoint", "farDistance navigationInfo nearDistance retainUserOffsets viewAll"},
    {"PixelTexture", "description textureProperties"},
    {"PointLight", "global shadowIntensity shadows"},
    {"PointSet", "attrib fogCoord normal"},
    {"QuadSet", "attrib fogCoord"},
    {"Shape", "bboxCenter bboxDisplay bboxSize castShadow visible"},
    {"Sound", "description enabled"},
    {"Sphere", "solid"},
    {"SpotLight", "global shadowIntensity shadows"},
    {"StaticGroup", "bboxDisplay visible"},
    {"Switch", "bboxCenter bboxDisplay bboxSize visible"},
    {"Text", "solid"},
    {"TimeSensor", "description pauseTime resumeTime"},
    {"TextureCoordinate", "mapping"},
    {"TextureTransform", "mapping"},
    {"Transform", "bboxDisplay visible"},
    {"TriangleFanSet", "attrib fogCoord"},
    {"TriangleSet", "attrib fogCoord"},
    {"TriangleStripSet", "attrib fogCoord"},
    {"Viewpoint", "centerOfRotation farDistance navigationInfo nearDistance retainUserOffsets viewAll"},
}};

const VrmlNode* vrmlNode(std::string_view name) {
  for (const VrmlNode& n : kVrml)
    if (n.name == name) return &n;
  return nullptr;
}

const Renamed* renamed(std::string_view name) {
  for (const Renamed& r : kRenamed)
    if (r.x3d == name) return &r;
  return nullptr;
}

/// What follows `key` and `sep` in a blank-separated list of "key<sep>value" items
/// ("size:o", "baseColor=diffuseColor"); `found` false when the key is not there.
std::string_view valueIn(std::string_view list, std::string_view key, char sep, bool& found) {
  found = false;
  std::size_t at = 0;
  while (at < list.size()) {
    std::size_t end = list.find(' ', at);
    if (end == std::string_view::npos) end = list.size();
    const std::string_view item = list.substr(at, end - at);
    const std::size_t mark = item.find(sep);
    if (mark != std::string_view::npos && item.substr(0, mark) == key) {
      found = true;
      return item.substr(mark + 1);
    }
    at = end + 1;
  }
  return {};
}

// The fields that hold angles, for UNIT angle: r a rotation (its fourth number), a angles.
constexpr std::array<std::pair<std::string_view, std::string_view>, 9> kAngles = {{
    {"OrientationInterpolator", "keyValue:r"},
    {"Transform", "rotation:r scaleOrientation:r"},
    {"Viewpoint", "orientation:r fieldOfView:a"},
    {"IndexedFaceSet", "creaseAngle:a"},
    {"ElevationGrid", "creaseAngle:a"},
    {"Extrusion", "creaseAngle:a orientation:r"},
    {"SpotLight", "beamWidth:a cutOffAngle:a"},
    {"TextureTransform", "rotation:a"},
    {"Background", "skyAngle:a groundAngle:a"},
}};

// VRML97's eventIns (i) and eventOuts (o) of the nodes above, for ROUTEs.
constexpr std::string_view kInterpolatorEvents = "set_fraction:i value_changed:o";
constexpr std::string_view kGroupEvents = "addChildren:i removeChildren:i";
constexpr std::array<std::pair<std::string_view, std::string_view>, 19> kEvents = {{
    {"TimeSensor", "cycleTime:o fraction_changed:o isActive:o time:o"},
    {"ColorInterpolator", kInterpolatorEvents},
    {"CoordinateInterpolator", kInterpolatorEvents},
    {"NormalInterpolator", kInterpolatorEvents},
    {"OrientationInterpolator", kInterpolatorEvents},
    {"PositionInterpolator", kInterpolatorEvents},
    {"ScalarInterpolator", kInterpolatorEvents},
    {"Anchor", kGroupEvents},
    {"Billboard", kGroupEvents},
    {"Collision", "addChildren:i removeChildren:i collideTime:o"},
    {"Group", kGroupEvents},
    {"Transform", kGroupEvents},
    {"Viewpoint", "set_bind:i bindTime:o isBound:o"},
    {"NavigationInfo", "set_bind:i isBound:o"},
    {"Background", "set_bind:i isBound:o"},
    {"IndexedFaceSet", "set_colorIndex:i set_coordIndex:i set_normalIndex:i set_texCoordIndex:i"},
    {"IndexedLineSet", "set_colorIndex:i set_coordIndex:i"},
    {"ElevationGrid", "set_height:i"},
    {"Extrusion", "set_crossSection:i set_orientation:i set_scale:i set_spine:i"},
}};

}  // namespace

EventKind eventKind(std::string_view vrml_node, std::string_view event) {
  for (const auto& [node, events] : kEvents) {
    if (node != vrml_node) continue;
    bool found = false;
    const std::string_view kind = valueIn(events, event, ':', found);
    if (found) return kind == "i" ? EventKind::In : EventKind::Out;
  }
  return EventKind::None;
}

bool isX3dField(std::string_view x3d_node, std::string_view x3d_field) {
  bool found = false;
  if (const Renamed* r = renamed(x3d_node)) {
    valueIn(r->fields, x3d_field, '=', found);
    if (found) return true;
  }
  if (!vrmlFieldName(x3d_node, x3d_field).empty()) return true;
  for (const auto& [node, fields] : kX3dOnly) {
    if (node != x3d_node) continue;
    for (std::size_t at = 0; at < fields.size();) {
      std::size_t end = fields.find(' ', at);
      if (end == std::string_view::npos) end = fields.size();
      if (fields.substr(at, end - at) == x3d_field) return true;
      at = end + 1;
    }
  }
  return false;
}

AngleValues angleValues(std::string_view vrml_node, std::string_view field) {
  for (const auto& [node, fields] : kAngles) {
    if (node != vrml_node) continue;
    bool found = false;
    const std::string_view kind = valueIn(fields, field, ':', found);
    if (found && kind == "r") return AngleValues::EveryFourth;
    if (found && kind == "a") return AngleValues::All;
  }
  return AngleValues::None;
}

NodeInfo nodeInfo(std::string_view x3d_name) {
  if (std::find(kSkipped.begin(), kSkipped.end(), x3d_name) != kSkipped.end())
    return {NodeKind::Skipped, {}, "children"};
  if (const Renamed* r = renamed(x3d_name)) return {NodeKind::Renamed, r->vrml, r->container};
  if (const VrmlNode* n = vrmlNode(x3d_name)) return {NodeKind::Same, n->name, n->container};
  return {NodeKind::Unknown, {}, "children"};
}

FieldType fieldType(std::string_view vrml_node, std::string_view field) {
  const VrmlNode* n = vrmlNode(vrml_node);
  bool found = false;
  const std::string_view kind = n ? valueIn(n->fields, field, ':', found) : std::string_view();
  switch (found && !kind.empty() ? kind[0] : 0) {
    case 's': return FieldType::SFString;
    case 'S': return FieldType::MFString;
    case 'b': return FieldType::SFBool;
    case 'B': return FieldType::MFBool;
    case 'n': return FieldType::SFNode;
    case 'N': return FieldType::MFNode;
    case 'm': return FieldType::MFOther;
    case 'o': return FieldType::SFOther;
    default: return FieldType::Absent;
  }
}

std::string_view vrmlFieldName(std::string_view x3d_node, std::string_view x3d_field) {
  const NodeInfo info = nodeInfo(x3d_node);
  std::string_view name = x3d_field;
  if (const Renamed* r = renamed(x3d_node)) {
    bool found = false;
    const std::string_view to = valueIn(r->fields, x3d_field, '=', found);
    if (found) name = to;
  }
  // X3D's grouping field is "children" everywhere; VRML97's Switch and LOD call it otherwise.
  if (name == "children" && info.vrml == "Switch") name = "choice";
  if (name == "children" && info.vrml == "LOD") name = "level";
  if (name.empty()) return {};
  return fieldType(info.vrml, name) == FieldType::Absent ? std::string_view() : name;
}

}  // namespace tourgen::x3d

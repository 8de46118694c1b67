#pragma once
// Internal: a VRML97 graph's animation as Coin parsed it — TimeSensors, interpolators and the
// ROUTEs Coin connected (engine and field connections, followed through PROTO IS links) —
// as the clocks and curves of an AnimationSet, and per Transform and Material node the
// fields routed from a curve. The walk (vrml_scene_walk.h) makes the AnimNodes (one per
// Transform instance), the routes and the objects' nodes from it.
#include <algorithm>
#include <string>
#include <unordered_map>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/animation.h"

class SoNode;

namespace tourgen {

/// A ROUTE statement as written, for the routes Coin did not connect (their types differ)
/// and for naming a route's line. Field names as written (set_x, x_changed or x).
struct VrmlRouteText {
  std::string file;
  int line = 0;
  std::string from_node, from_field, to_node, to_field;
};

/// Where a DEF name is given, for naming the line of a node's warning.
struct VrmlDefText {
  std::string file;
  int line = 0;
  std::string name;
};

/// The ROUTE statements and DEF names of the files read.
struct VrmlTextIndex {
  std::vector<VrmlRouteText> routes;
  std::vector<VrmlDefText> defs;
};

/// Appends the ROUTE statements and DEF names of `blanked` (a file's text with comments and strings
/// blanked) to `out`, at most kMaxRouteStatements of each in all; `line_of` maps a text line
/// to the line the user wrote (X3D translations).
template <class LineOf>
void collectRouteStatements(const std::string& file, const std::string& blanked, LineOf&& line_of,
                            VrmlTextIndex& out);

struct VrmlRoutedField {
  AnimField field = AnimField::Translation;
  int curve = -1;  ///< index into VrmlAnimation::set.curves
};

struct VrmlAnimation {
  /// Clocks, curves, keys and values; routes, nodes and object_node are the walk's to fill.
  AnimationSet set;
  std::unordered_map<const SoNode*, std::vector<VrmlRoutedField>> transforms;  ///< SoVRMLTransform
  std::unordered_map<const SoNode*, std::vector<VrmlRoutedField>> materials;   ///< SoVRMLMaterial
  /// A name for an animated Transform without a DEF: the PROTO field that drives it, or "Transform".
  std::unordered_map<const SoNode*, std::string> labels;
};

/// Bounds on what one model's animation may hold (beyond them: a warning, the rest dropped).
constexpr std::size_t kMaxRouteStatements = 100000;
constexpr std::size_t kMaxAnimCurves = 100000;
constexpr std::size_t kMaxAnimKeysPerCurve = 1000000;
constexpr std::size_t kMaxAnimValues = 16000000;  ///< floats in all curves' values
constexpr std::size_t kMaxAnimNodes = 100000;     ///< animated Transform instances
constexpr std::size_t kMaxAnimRoutes = 1000000;

/// The animation of the graph at `root`. Warns in `diag`, naming `path` (or the ROUTE's
/// file and line), once per problem: an interpolator whose keys are not non-decreasing, lie
/// outside [0, 1] or disagree in count with its values, a TimeSensor whose cycleInterval is
/// not > 0 (that curve or clock is skipped: its targets stay at rest); a route Coin did not
/// connect, one of a curve kind its field does not take, one from anything but an
/// interpolator's value_changed or to a field other than a Transform's translation, rotation,
/// scale, scaleOrientation, center or a Material's colours, transparency, shininess,
/// ambientIntensity (dropped); CoordinateInterpolator and NormalInterpolator (not supported
/// yet); Scripts (not run). These checks are the extraction's own minimal ones; the set's
/// full check is animationProblems().
VrmlAnimation extractVrmlAnimation(SoNode* root, const VrmlTextIndex& text, const std::string& path,
                                   Diagnostics& diag);

// ---- implementation of the template -------------------------------------------------

namespace vrml_animation_detail {
/// The ROUTE statements and DEF names of `blanked` with their text lines, at most `room` of each.
VrmlTextIndex scanRoutes(const std::string& blanked, std::size_t room);
}  // namespace vrml_animation_detail

template <class LineOf>
void collectRouteStatements(const std::string& file, const std::string& blanked, LineOf&& line_of,
                            VrmlTextIndex& out) {
  const std::size_t used = std::max(out.routes.size(), out.defs.size());
  const std::size_t room = used < kMaxRouteStatements ? kMaxRouteStatements - used : 0;
  VrmlTextIndex found = vrml_animation_detail::scanRoutes(blanked, room);
  for (VrmlRouteText& r : found.routes) {
    r.file = file;
    r.line = line_of(r.line);
    out.routes.push_back(std::move(r));
  }
  for (VrmlDefText& d : found.defs) {
    d.file = file;
    d.line = line_of(d.line);
    out.defs.push_back(std::move(d));
  }
}

}  // namespace tourgen

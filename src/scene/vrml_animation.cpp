// The animation Coin's VRML97 graph holds, as clocks and curves, and the Transform and
// Material fields routed from them. See vrml_animation.h.
#include "vrml_animation.h"

#include <Inventor/SbName.h>
#include <Inventor/VRMLnodes/SoVRMLColorInterpolator.h>
#include <Inventor/VRMLnodes/SoVRMLCoordinateInterpolator.h>
#include <Inventor/VRMLnodes/SoVRMLMaterial.h>
#include <Inventor/VRMLnodes/SoVRMLNavigationInfo.h>
#include <Inventor/VRMLnodes/SoVRMLNormalInterpolator.h>
#include <Inventor/VRMLnodes/SoVRMLOrientationInterpolator.h>
#include <Inventor/VRMLnodes/SoVRMLPositionInterpolator.h>
#include <Inventor/VRMLnodes/SoVRMLScalarInterpolator.h>
#include <Inventor/VRMLnodes/SoVRMLScript.h>
#include <Inventor/VRMLnodes/SoVRMLTimeSensor.h>
#include <Inventor/VRMLnodes/SoVRMLTransform.h>
#include <Inventor/VRMLnodes/SoVRMLViewpoint.h>
#include <Inventor/engines/SoEngine.h>
#include <Inventor/engines/SoEngineOutput.h>
#include <Inventor/engines/SoNodeEngine.h>
#include <Inventor/lists/SoNodeList.h>
#include <Inventor/misc/SoProtoInstance.h>

#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include "vrml_walk.h"

namespace tourgen {

namespace vrml_animation_detail {

namespace {
bool isIdentChar(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  return !std::isspace(u) && c != '.' && c != '{' && c != '}' && c != '[' && c != ']' && c != '"' && c != '#' &&
         c != ',';
}
}  // namespace

VrmlTextIndex scanRoutes(const std::string& s, std::size_t room) {
  VrmlTextIndex out;
  int line = 1;
  std::size_t counted = 0;  // s[0 .. counted) has line - 1 newlines
  auto skipBlank = [&](std::size_t i) {
    while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ',')) ++i;
    return i;
  };
  auto word = [&](std::size_t& i) {
    i = skipBlank(i);
    const std::size_t b = i;
    while (i < s.size() && isIdentChar(s[i])) ++i;
    return s.substr(b, i - b);
  };
  auto dotted = [&](std::size_t& i, std::string& node, std::string& field) {
    node = word(i);
    i = skipBlank(i);
    if (i >= s.size() || s[i] != '.') return false;
    field = word(++i);
    return !node.empty() && !field.empty();
  };
  auto wordAt = [&](std::size_t at, std::size_t n) {
    return (at == 0 || !isIdentChar(s[at - 1])) && (at + n >= s.size() || !isIdentChar(s[at + n]));
  };
  for (std::size_t at = 0; at < s.size(); ++at) {
    const bool route = s[at] == 'R' && s.compare(at, 5, "ROUTE") == 0 && wordAt(at, 5);
    const bool def = s[at] == 'D' && s.compare(at, 3, "DEF") == 0 && wordAt(at, 3);
    if (!route && !def) continue;
    for (; counted < at; ++counted) line += s[counted] == '\n';
    std::size_t i = at + (route ? 5 : 3);
    if (def && out.defs.size() < room) {
      VrmlDefText d;
      d.name = word(i);
      d.line = line;
      if (!d.name.empty()) out.defs.push_back(std::move(d));
    } else if (route && out.routes.size() < room) {
      VrmlRouteText r;
      if (!dotted(i, r.from_node, r.from_field) || word(i) != "TO" || !dotted(i, r.to_node, r.to_field)) continue;
      r.line = line;
      out.routes.push_back(std::move(r));
    }
    at = std::max(at, i) - 1;
  }
  return out;
}

}  // namespace vrml_animation_detail

namespace {

std::string nameOf(const SoFieldContainer* c) {
  return c && c->isOfType(SoBase::getClassTypeId()) ? static_cast<const SoBase*>(c)->getName().getString() : "";
}

std::string typeOf(const SoFieldContainer* c) {
  std::string t = c ? c->getTypeId().getName().getString() : "";
  if (t.rfind("VRML", 0) == 0) t.erase(0, 4);
  return t;
}

/// "Arm" or "an unnamed Transform".
std::string describe(const SoFieldContainer* c) {
  const std::string n = nameOf(c);
  return n.empty() ? "an unnamed " + typeOf(c) : n;
}

/// The field name without set_ / _changed.
std::string bareField(std::string f) {
  if (f.rfind("set_", 0) == 0) f.erase(0, 4);
  if (f.size() > 8 && f.compare(f.size() - 8, 8, "_changed") == 0) f.resize(f.size() - 8);
  return f;
}

/// Where a routed field's events come from: an engine's output (an interpolator, a
/// TimeSensor) or another node's field (a Script's eventOut, an exposedField), through the
/// field links Coin makes for PROTO IS; `to` and `to_field` are the field the ROUTE names.
struct RouteSource {
  SoFieldContainer* from = nullptr;
  std::string out;
  bool engine = false;
  SoFieldContainer* to = nullptr;
  std::string to_field;
};

bool sourceOf(SoField* f, RouteSource& s) {
  std::set<SoField*> seen;
  for (int hop = 0; f && hop < 32 && seen.insert(f).second; ++hop) {
    SbName fname;
    SoFieldContainer* here = f->getContainer();
    if (here) here->getFieldName(f, fname);
    SoEngineOutput* out = nullptr;
    SoField* master = nullptr;
    if (f->getConnectedEngine(out) && out) {
      s.from = out->getFieldContainer();
      SbName oname;
      if (s.from && s.from->isOfType(SoNodeEngine::getClassTypeId())) static_cast<SoNodeEngine*>(s.from)->getOutputName(out, oname);
      else if (s.from && s.from->isOfType(SoEngine::getClassTypeId())) static_cast<SoEngine*>(s.from)->getOutputName(out, oname);
      s.out = oname.getString();
      s.engine = true;
      s.to = here;
      s.to_field = fname.getString();
      return s.from != nullptr;
    }
    if (!f->getConnectedField(master) || !master) return false;
    SoFieldContainer* c = master->getContainer();
    if (c && c->isOfType(SoProtoInstance::getClassTypeId())) {  // an IS link: follow it
      f = master;
      continue;
    }
    SbName mname;
    if (c) c->getFieldName(master, mname);
    s.from = c;
    s.out = mname.getString();
    s.to = here;
    s.to_field = fname.getString();
    return c != nullptr;
  }
  return false;
}

/// A routed field's VRML97 name; which curve kind may set it is animation.h's routeTakes.
struct FieldRule {
  const char* name;
  AnimField field;
};
constexpr FieldRule kTransformFields[] = {
    {"translation", AnimField::Translation},
    {"rotation", AnimField::Rotation},
    {"scale", AnimField::Scale},
    {"scaleOrientation", AnimField::ScaleOrientation},
    {"center", AnimField::Center},
};
constexpr FieldRule kMaterialFields[] = {
    {"diffuseColor", AnimField::DiffuseColor},
    {"emissiveColor", AnimField::EmissiveColor},
    {"specularColor", AnimField::SpecularColor},
    {"transparency", AnimField::Transparency},
    {"shininess", AnimField::Shininess},
    {"ambientIntensity", AnimField::AmbientIntensity},
};

/// The interpolator kind that sets field f (routeTakes), for messages.
CurveKind kindTaken(AnimField f) {
  for (const CurveKind k : {CurveKind::Position, CurveKind::Orientation, CurveKind::Scalar, CurveKind::Color})
    if (routeTakes(f, k)) return k;
  return CurveKind::Scalar;
}

const char* kindName(CurveKind k) {
  switch (k) {
    case CurveKind::Position: return "PositionInterpolator (SFVec3f)";
    case CurveKind::Orientation: return "OrientationInterpolator (SFRotation)";
    case CurveKind::Scalar: return "ScalarInterpolator (SFFloat)";
    case CurveKind::Color: return "ColorInterpolator (SFColor)";
    default: return "interpolator";
  }
}

class Extractor {
 public:
  Extractor(const VrmlTextIndex& text, const std::string& path, Diagnostics& diag)
      : routes_(text.routes), defs_(text.defs), path_(path), diag_(diag) {}

  void visit(SoNode* node) {
    if (node->isOfType(SoVRMLScript::getClassTypeId())) return;  // routes into a Script: it is not run
    if (node->isOfType(SoVRMLCoordinateInterpolator::getClassTypeId()) ||
        node->isOfType(SoVRMLNormalInterpolator::getClassTypeId())) {
      warnNode(node, typeOf(node) + " " + describe(node) +
                         ": deforming animations are not supported yet; its routes are dropped (the shape stays "
                         "at rest)");
      return;
    }
    if (node->isOfType(SoVRMLTimeSensor::getClassTypeId())) {  // its fields are read as written
      SoFieldList fields;
      const int n = node->getFields(fields);
      RouteSource s;
      for (int i = 0; i < n; ++i)
        if (fields[i]->isConnected() && sourceOf(fields[i], s))
          warnRoute(s, "no event fires in tourgen (a TimeSensor runs from its startTime as written)");
      return;
    }
    if (node->isOfType(SoNodeEngine::getClassTypeId())) return;  // interpolators: sources
    SoFieldList fields;
    const int n = node->getFields(fields);
    for (int i = 0; i < n; ++i)
      if (fields[i]->isConnected()) routedField(node, fields[i]);
  }

  void finish() {
    if (script_routes_ > 0)  // one warning: a Script that sets nothing is read silently (coin_messages.cpp)
      warn(script_file_, script_line_,
           std::to_string(script_routes_) + " route" + (script_routes_ == 1 ? "" : "s") + " from Scripts (the first " +
               script_route_ + ") " + (script_routes_ == 1 ? "is" : "are") +
               " dropped: tourgen runs no scripts, so what they would animate stays at rest");
    checkRouteStatements();
    if (suppressed_ > 0)
      diag_.warning(path_, 0, std::to_string(suppressed_) + " more animation warning" + (suppressed_ == 1 ? "" : "s") +
                                  " like the ones above");
  }

  VrmlAnimation result;

 private:
  void warn(const std::string& file, int line, const std::string& text) {
    if (!said_.insert(text).second) return;  // a PROTO used twice says it once
    if (said_.size() > 50) {
      ++suppressed_;
      return;
    }
    diag_.warning(file, line, text);
  }

  /// The ROUTE statement behind a connection, for its file and line (else the model, line 0).
  const VrmlRouteText* statementOf(const RouteSource& s) const {
    const std::string from = nameOf(s.from), to = nameOf(s.to), out = bareField(s.out), in = bareField(s.to_field);
    for (const VrmlRouteText& r : routes_)
      if (r.from_node == from && r.to_node == to && bareField(r.from_field) == out && bareField(r.to_field) == in)
        return &r;
    return nullptr;
  }

  void warnRoute(const RouteSource& s, const std::string& why) {
    const VrmlRouteText* r = statementOf(s);
    const std::string route = "ROUTE " + describe(s.from) + "." + s.out + " TO " + describe(s.to) + "." + s.to_field;
    warn(r ? r->file : path_, r ? r->line : 0, route + ": " + why + "; the route is dropped");
  }

  void routedField(SoNode* node, SoField* f) {
    RouteSource s;
    if (!sourceOf(f, s)) return;  // an IS link no route feeds
    if (s.from->isOfType(SoVRMLScript::getClassTypeId())) {
      if (script_routes_++ == 0) {
        const VrmlRouteText* r = statementOf(s);
        script_route_ = "ROUTE " + describe(s.from) + "." + s.out + " TO " + describe(s.to) + "." + s.to_field;
        script_file_ = r ? r->file : path_;
        script_line_ = r ? r->line : 0;
      }
      return;
    }
    if (s.engine && (s.from->isOfType(SoVRMLCoordinateInterpolator::getClassTypeId()) ||
                     s.from->isOfType(SoVRMLNormalInterpolator::getClassTypeId())))
      return;  // said in visit()
    SbName fname;
    node->getFieldName(f, fname);
    const std::string field = fname.getString();
    const FieldRule* rule = nullptr;
    std::unordered_map<const SoNode*, std::vector<VrmlRoutedField>>* targets = nullptr;
    if (node->isOfType(SoVRMLTransform::getClassTypeId())) {
      for (const FieldRule& r : kTransformFields) rule = field == r.name ? &r : rule;
      targets = &result.transforms;
    } else if (node->isOfType(SoVRMLMaterial::getClassTypeId())) {
      for (const FieldRule& r : kMaterialFields) rule = field == r.name ? &r : rule;
      targets = &result.materials;
    }
    // A route to a Viewpoint or NavigationInfo moves a browser's own camera (tourgen's tour.wrl
    // has them): tourgen plans its camera, and these change nothing it draws or plans.
    if (!rule && (node->isOfType(SoVRMLViewpoint::getClassTypeId()) ||
                  node->isOfType(SoVRMLNavigationInfo::getClassTypeId())))
      return;
    if (!rule) {
      warnRoute(s, "tourgen animates only Transform and Material fields from interpolators (" + typeOf(node) + "." +
                       field + " stays at rest)");
      return;
    }

    const CurveKind kind = curveKindOf(s.from);
    if (!s.engine || s.out != "value_changed" || kind == CurveKind::Integer) {
      warnRoute(s, "only an interpolator's value_changed animates a field");
      return;
    }
    if (!routeTakes(rule->field, kind)) {
      warnRoute(s, std::string("the field takes a ") + kindName(kindTaken(rule->field)) + ", not a " + kindName(kind));
      return;
    }
    const int curve = curveOf(static_cast<SoNode*>(s.from));
    if (curve < 0) return;  // said why
    auto& list = (*targets)[node];
    if (list.empty() && node->isOfType(SoVRMLTransform::getClassTypeId()) && nameOf(node).empty())
      result.labels[node] = nameOf(s.to).empty() ? typeOf(node) : s.to_field;
    list.push_back({rule->field, curve});
  }

  /// The kind of the interpolator `c` (Integer: not one tourgen evaluates).
  static CurveKind curveKindOf(const SoFieldContainer* c) {
    if (c->isOfType(SoVRMLPositionInterpolator::getClassTypeId())) return CurveKind::Position;
    if (c->isOfType(SoVRMLOrientationInterpolator::getClassTypeId())) return CurveKind::Orientation;
    if (c->isOfType(SoVRMLScalarInterpolator::getClassTypeId())) return CurveKind::Scalar;
    if (c->isOfType(SoVRMLColorInterpolator::getClassTypeId())) return CurveKind::Color;
    return CurveKind::Integer;
  }

  /// The curve of interpolator `n`, made once; -1 (with a warning) when it is not valid.
  int curveOf(SoNode* n) {
    if (auto it = curve_of_.find(n); it != curve_of_.end()) return it->second;
    const int index = makeCurve(n);
    curve_of_[n] = index;
    return index;
  }

  int makeCurve(SoNode* n);
  bool keyValues(SoNode* n, CurveKind kind, std::vector<float>& out, int& count, std::uint32_t& width) const;
  int clockOf(SoNode* interpolator);
  void checkRouteStatements();

  /// A warning about node `n`: at its DEF's line when it has a name the text gives.
  void warnNode(const SoFieldContainer* n, const std::string& text) {
    const std::string name = nameOf(n);
    for (const VrmlDefText& d : defs_)
      if (!name.empty() && d.name == name) return warn(d.file, d.line, text);
    warn(path_, 0, text);
  }

  const std::vector<VrmlRouteText>& routes_;
  const std::vector<VrmlDefText>& defs_;
  const std::string& path_;
  Diagnostics& diag_;
  std::set<std::string> said_;
  int suppressed_ = 0;
  int script_routes_ = 0, script_line_ = 0;
  std::string script_route_, script_file_;
  std::unordered_map<const SoNode*, int> curve_of_, clock_of_;
};

bool Extractor::keyValues(SoNode* n, CurveKind kind, std::vector<float>& out, int& count,
                          std::uint32_t& width) const {
  if (kind == CurveKind::Position) {
    const SoMFVec3f& v = static_cast<SoVRMLPositionInterpolator*>(n)->keyValue;
    count = v.getNum(), width = 3;
    for (int i = 0; i < count; ++i) out.insert(out.end(), {v[i][0], v[i][1], v[i][2]});
  } else if (kind == CurveKind::Color) {
    const SoMFColor& v = static_cast<SoVRMLColorInterpolator*>(n)->keyValue;
    count = v.getNum(), width = 3;
    for (int i = 0; i < count; ++i) out.insert(out.end(), {v[i][0], v[i][1], v[i][2]});
  } else if (kind == CurveKind::Scalar) {
    const SoMFFloat& v = static_cast<SoVRMLScalarInterpolator*>(n)->keyValue;
    count = v.getNum(), width = 1;
    for (int i = 0; i < count; ++i) out.push_back(v[i]);
  } else if (kind == CurveKind::Orientation) {
    const SoMFRotation& v = static_cast<SoVRMLOrientationInterpolator*>(n)->keyValue;
    count = v.getNum(), width = 4;
    for (int i = 0; i < count; ++i) {
      SbVec3f axis;
      float angle = 0;
      v[i].getValue(axis, angle);
      out.insert(out.end(), {axis[0], axis[1], axis[2], angle});
    }
  } else {
    return false;
  }
  for (float x : out)
    if (!std::isfinite(x)) return false;
  return true;
}

int Extractor::makeCurve(SoNode* n) {
  const CurveKind kind = curveKindOf(n);
  const std::string who = typeOf(n) + " " + describe(n);
  AnimationSet& a = result.set;
  const SoMFFloat& key = static_cast<SoVRMLInterpolator*>(n)->key;
  const int keys = key.getNum();
  if (keys == 0) return warnNode(n, who + " has no keys: it animates nothing"), -1;
  if (a.curves.size() >= kMaxAnimCurves || static_cast<std::size_t>(keys) > kMaxAnimKeysPerCurve)
    return warnNode(n, who + ": more keys or interpolators than tourgen animates (" +
                              std::to_string(kMaxAnimKeysPerCurve) + " keys, " + std::to_string(kMaxAnimCurves) +
                              " interpolators); it stays at rest"),
           -1;
  for (int i = 0; i < keys; ++i) {
    const float k = key[i];
    if (!(k >= 0 && k <= 1))
      return warnNode(n, who + ": key " + std::to_string(i) + " is " + std::to_string(k) +
                                ", outside [0, 1]; the animation is skipped"),
             -1;
    if (i > 0 && k < key[i - 1])
      return warnNode(n, who + ": its keys decrease at key " + std::to_string(i) +
                                " (they must be non-decreasing); the animation is skipped"),
             -1;
  }
  std::vector<float> values;
  int count = 0;
  std::uint32_t width = 1;
  if (!keyValues(n, kind, values, count, width))
    return warnNode(n, who + ": a keyValue is not a number; the animation is skipped"), -1;
  if (count != keys)
    return warnNode(n, who + " has " + std::to_string(keys) + " keys but " + std::to_string(count) +
                              " keyValues (they must agree); the animation is skipped"),
           -1;
  if (a.values.size() + values.size() > kMaxAnimValues)
    return warnNode(n, who + ": the model's animations hold more values than tourgen keeps (" +
                              std::to_string(kMaxAnimValues) + "); it stays at rest"),
           -1;
  const int clock = clockOf(n);
  if (clock == -2) return -1;  // said why
  AnimCurve c;
  c.kind = kind;
  c.clock = clock;
  c.key_first = static_cast<std::uint32_t>(a.keys.size());
  c.key_count = static_cast<std::uint32_t>(keys);
  c.value_first = static_cast<std::uint32_t>(a.values.size());
  c.width = width;
  c.name = describe(n);
  for (int i = 0; i < keys; ++i) a.keys.push_back(key[i]);
  a.values.insert(a.values.end(), values.begin(), values.end());
  a.curves.push_back(c);
  return static_cast<int>(a.curves.size() - 1);
}

/// The clock driving interpolator `n`'s set_fraction: its index, -1 when nothing drives it,
/// -2 (with a warning) when the driver is not a valid TimeSensor's fraction_changed.
int Extractor::clockOf(SoNode* n) {
  SoField* fraction = n->getField("set_fraction");
  RouteSource s;
  if (!fraction || !sourceOf(fraction, s)) return -1;
  if (!s.engine || !s.from->isOfType(SoVRMLTimeSensor::getClassTypeId()) || s.out != "fraction_changed")
    return warnRoute(s, "an interpolator's set_fraction is animated only from a TimeSensor's fraction_changed"), -2;
  auto* ts = static_cast<SoVRMLTimeSensor*>(s.from);
  if (auto it = clock_of_.find(ts); it != clock_of_.end()) return it->second;
  AnimClock c;
  c.cycle_s = ts->cycleInterval.getValue().getValue();
  c.start_s = ts->startTime.getValue().getValue();
  c.stop_s = ts->stopTime.getValue().getValue();
  c.loop = ts->loop.getValue();
  c.enabled = ts->enabled.getValue();
  c.name = describe(ts);
  int index = -2;
  if (!(c.cycle_s > 0) || !std::isfinite(c.cycle_s) || !std::isfinite(c.start_s) || !std::isfinite(c.stop_s)) {
    warnNode(ts, "TimeSensor " + c.name + ": cycleInterval " + std::to_string(c.cycle_s) +
                       " (it must be a number > 0, its times finite); what it drives is not animated");
  } else {
    result.set.clocks.push_back(c);
    index = static_cast<int>(result.set.clocks.size() - 1);
  }
  clock_of_[ts] = index;
  return index;
}

/// A ROUTE as written whose target field Coin did not connect from its source: Coin refuses
/// routes of fields of different types without a message.
void Extractor::checkRouteStatements() {
  for (const VrmlRouteText& r : routes_) {
    SoNodeList targets;
    if (SoNode::getByName(SbName(r.to_node.c_str()), targets) == 0) continue;  // names in PROTO bodies: not checked
    bool connected = false, any_field = false;
    for (int i = 0; i < targets.getLength() && !connected; ++i) {
      SoNode* t = targets[i];
      if (t->isOfType(SoVRMLScript::getClassTypeId())) connected = true;  // Scripts: said once
      SoField* f = t->getField(SbName(r.to_field.c_str()));
      if (!f) f = t->getField(SbName(bareField(r.to_field).c_str()));
      if (!f) continue;
      any_field = true;
      RouteSource s;
      SoEngineOutput* out = nullptr;
      SoField* master = nullptr;
      const bool direct = (f->getConnectedEngine(out) && out && nameOf(out->getFieldContainer()) == r.from_node) ||
                          (f->getConnectedField(master) && master && nameOf(master->getContainer()) == r.from_node);
      connected = direct || (sourceOf(f, s) && nameOf(s.from) == r.from_node);
    }
    if (any_field && !connected)
      warn(r.file, r.line, "ROUTE " + r.from_node + "." + r.from_field + " TO " + r.to_node + "." + r.to_field +
                               " was not connected by the reader (the fields' types differ, or a name is unknown); "
                               "the route is dropped");
  }
}

}  // namespace

VrmlAnimation extractVrmlAnimation(SoNode* root, const VrmlTextIndex& text, const std::string& path,
                                   Diagnostics& diag) {
  Extractor x(text, path, diag);
  std::set<SoNode*> visited;
  forEachNode(root, std::string(), visited, [&](SoNode* n, const std::string&) { x.visit(n); });
  x.finish();
  return std::move(x.result);
}

}  // namespace tourgen

#pragma once
// A model's own animation, as flat data, and its evaluation at any world time.
//
// What a VRML97/X3D model animates with TimeSensors, interpolators, sequencers and ROUTEs (and a
// glTF file with node channels) becomes an AnimationSet: clocks (TimeSensors), curves
// (interpolators and sequencers, their keys and values in two flat pools), routes from a curve to
// a target field, and the targets: animated Transforms (AnimNode, in a hierarchy of their own),
// materials and switches. The Scene's triangles stay at the rest pose (the model as loaded, before
// any time passes); an object attached to an AnimNode moves rigidly with it.
//
// The model of time: world time t [s] = tour time + world.time_offset. No event fires at load
// (bindTime, enterTime, isActive, touchTime) and no Script runs, so every clock's state at t has a
// closed form and evaluation is stateless: any t, in any order, gives the same pose (evaluateAt).
// A TimeSensor follows the VRML97 spec (§6.50) with that simplification: it is active at t when
// enabled and startTime <= t, and, unless loop, t < startTime + cycleInterval; a stopTime greater
// than startTime ends it at stopTime. Inactive before its start, its outputs are the targets'
// rest values; after it stops, the value of its last fraction stays (fraction 1 at the end of a
// cycle that is not looped, the spec's final event).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tourgen {

struct Material;  // scene.h (which includes this header for Scene::animation)

/// A column-major 4 × 4 matrix: m[col * 4 + row]; a point p maps to m · (p, 1).
struct Mat4d {
  double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};
Mat4d multiply(const Mat4d& a, const Mat4d& b);  ///< a · b
/// The inverse of an affine matrix (last row 0 0 0 1) whose 3 × 3 part is invertible; the
/// identity when it is singular (a scale of 0: such a node draws nothing anyway).
Mat4d affineInverse(const Mat4d& a);

/// A TimeSensor (VRML97 §6.50). Times in world seconds.
struct AnimClock {
  double cycle_s = 1;     ///< cycleInterval, > 0
  double start_s = 0;     ///< startTime
  double stop_s = 0;      ///< stopTime; ignored when <= start_s
  bool loop = false;
  bool enabled = true;
  std::string name;       ///< its DEF name (or "TimeSensor at line N"), for messages
};

/// The interpolators and sequencers tourgen evaluates.
enum class CurveKind : std::uint8_t {
  Position,     ///< 3 floats a key, linear
  Orientation,  ///< 4 floats a key (axis x y z, angle rad), spherical linear along the shorter arc
  Scalar,       ///< 1 float a key, linear
  Color,        ///< 3 floats a key (RGB), linear in RGB (the spec asks for HSV; see docs)
  Coordinate,   ///< 3n floats a key (n points), linear per component
  Normal,       ///< 3n floats a key (n vectors), linear per component then normalised
  Integer,      ///< 1 float a key (an integer), a step: the value of the last key <= fraction
  Boolean,      ///< 1 float a key (0 or 1), a step as Integer
};

/// An interpolator or sequencer fed by a clock's fraction_changed. Its keys are
/// keys[key_first .. key_first + key_count), non-decreasing, each in [0, 1] (the loader refuses
/// others with a warning and skips the curve); its values are values[value_first ..
/// value_first + key_count * width).
struct AnimCurve {
  CurveKind kind = CurveKind::Scalar;
  int clock = -1;                   ///< index into AnimationSet::clocks; -1: never driven (rest value)
  std::uint32_t key_first = 0, key_count = 0;
  std::uint32_t value_first = 0;
  std::uint32_t width = 1;          ///< floats a key (see CurveKind)
  std::string name;                 ///< its DEF name, for messages
};

/// A field a route sets.
enum class AnimField : std::uint8_t {
  Translation, Rotation, Scale, ScaleOrientation, Center,          // an AnimNode's
  DiffuseColor, EmissiveColor, SpecularColor, Transparency,       // a material's
  Shininess, AmbientIntensity,                                    // a material's
  WhichChoice,                                                    // a switch's
};

/// ROUTE curve.value_changed TO target.field. target indexes nodes (Translation … Center),
/// materials of the Scene (colours, transparency, ...) or switches (WhichChoice), by field.
/// Routes of a type the field does not take (routeTakes) are refused by the loader (a warning;
/// the route is dropped, the rest loads). When several routes set one field, the last in the
/// list wins.
struct AnimRoute {
  int curve = -1;
  AnimField field = AnimField::Translation;
  int target = -1;
};

/// Whether a curve of kind k may set field f (the VRML97 field types): Translation, Scale and
/// Center take Position (SFVec3f); Rotation and ScaleOrientation take Orientation (SFRotation);
/// the colours take Color (SFColor); Transparency, Shininess and AmbientIntensity take Scalar
/// (SFFloat); WhichChoice takes Integer (SFInt32). Coordinate, Normal and Boolean curves set
/// none of these fields: their values are evaluated (AnimPose::curve_value) for the consumers
/// that read them.
bool routeTakes(AnimField f, CurveKind k);

/// An animated Transform, one per instance in the scene graph (a PROTO used twice gives two).
/// Its world matrix at t: W(t) = W(parent, t) · above · local(t), with W(-1, t) the identity,
/// `above` the static matrices between the parent node's frame and this node's parent frame
/// (for a root node: from the world to its parent frame, the up-axis and unit turn included),
/// and local(t) = T · C · R · SR · S · SR⁻¹ · C⁻¹ of the fields (VRML97 §6.52), each the value its
/// route gives at t or its rest value. Parents come before their children in the list.
struct AnimNode {
  int parent = -1;
  Mat4d above;
  double translation[3] = {0, 0, 0};
  double rotation[4] = {0, 0, 1, 0};           ///< axis x y z, angle rad
  double scale[3] = {1, 1, 1};
  double scale_orientation[4] = {0, 0, 1, 0};  ///< axis x y z, angle rad
  double center[3] = {0, 0, 0};
  std::string name;                            ///< its DEF name, for messages
};

/// A Switch whose whichChoice is routed: while its value at t is c, the objects of choice c
/// are drawn and the others of the switch are not (a value outside the choices draws none).
/// members: (choice index, Scene object index) pairs.
struct AnimSwitch {
  int rest_choice = -1;
  std::vector<std::pair<int, std::uint32_t>> members;
  std::string name;
};

struct AnimationSet {
  std::vector<AnimClock> clocks;
  std::vector<AnimCurve> curves;
  std::vector<float> keys;
  std::vector<float> values;
  std::vector<AnimRoute> routes;
  std::vector<AnimNode> nodes;
  std::vector<AnimSwitch> switches;
  /// One per Scene object, or empty (nothing moves): the AnimNode it moves with, or -1 (static).
  std::vector<int> object_node;

  bool empty() const { return routes.empty(); }
};

/// A pose of the animated parts at one time. Sized by evaluateAt; reusing one pose across calls
/// allocates nothing after the first.
struct AnimPose {
  double t_s = 0;
  std::vector<Mat4d> node_world;      ///< W(t) per AnimNode
  /// Per AnimNode: D(t) = W(t) · W(rest)⁻¹, what moves an attached object's rest-pose (world)
  /// triangles to where they are at t.
  std::vector<Mat4d> node_delta;
  /// Every curve's value at t, width floats each, at value offsets of curve_offset; a curve whose
  /// clock has not started holds no value (curve_started 0, its floats 0) and its routes leave
  /// their targets at rest.
  std::vector<float> curve_value;
  std::vector<std::uint32_t> curve_offset;
  std::vector<std::uint8_t> curve_started;
  /// Per Scene object when switches exist, else empty: 1 drawn, 0 hidden by its switch. Sized
  /// like AnimationSet::object_node, or up to the last switch member when that is empty; read it
  /// through objectVisible.
  std::vector<std::uint8_t> object_visible;
  /// Per AnimNode, kNodeFields doubles: its fields at t (translation 3, rotation 4, scale 3,
  /// scale_orientation 4, center 3), the rest values where no started route sets them.
  std::vector<double> node_fields;
  std::vector<int> switch_choice;  ///< per AnimSwitch: its whichChoice at t
};
constexpr std::size_t kNodeFields = 17;

/// Whether Scene object `object` is drawn at the pose (objects no switch holds always are).
inline bool objectVisible(const AnimPose& p, std::uint32_t object) {
  return object >= p.object_visible.size() || p.object_visible[object] != 0;
}

/// The curve's fraction at t from its clock (the closed form above), in [0, 1]; -1 when the
/// clock has not started (its targets keep their rest values). With e = t − startTime: 0 at
/// e = 0; e / cycle in the first cycle; looped, fmod(e, cycle) / cycle, except 1 (not 0) at the
/// end of every cycle (the spec's "(0, 1] after startTime"); not looped, 1 from the end of the
/// cycle on. A stopTime > startTime freezes the fraction at its value at stopTime. Disabled, a
/// cycle <= 0 or a t that is not finite: -1.
double clockFraction(const AnimClock& c, double t_s);

/// The value of curve `c` at fraction f into out[0 .. c.width): linear (spherical for
/// Orientation) between the two keys around f, the first value before the first key, the last
/// after the last; a step for Integer and Boolean. Keys equal to each other give a jump at that
/// key (the later value from it on). Orientation: the keys as unit quaternions, the second
/// negated when that is nearer (the shorter arc; keys a half turn apart, within 2e-6 rad, go
/// the way they are written), slerp, back to axis-angle (a zero rotation keeps the first key's
/// axis). Normal: each vector renormalised (a zero one stays zero).
/// O(log key_count). A curve without keys writes nothing.
void curveValue(const AnimationSet& a, const AnimCurve& c, double f, float* out);

/// The Transform's local matrix T · C · R · SR · S · SR⁻¹ · C⁻¹ (VRML97 §6.52) of its fields:
/// translation 3, rotation 4 (axis, angle rad; a zero axis is no rotation), scale 3,
/// scale_orientation 4, center 3 — the layout of AnimPose::node_fields.
Mat4d transformMatrix(const double* fields);

/// The pose at world time t [s]: every node's W(t) and D(t), every curve's value, switches'
/// visibility. Stateless and deterministic. Cost: O(curves' keys searched + nodes), no allocation
/// when `pose` was sized by an earlier call on the same set.
void evaluateAt(const AnimationSet& a, double t_s, AnimPose& pose);

/// The Scene's materials as they are at the pose's time: `rest` (the Scene's materials) with the
/// routed fields set (colours clamped to [0, 1], transparency and shininess too); `out` sized
/// like `rest`.
void materialsAt(const AnimationSet& a, const AnimPose& pose, const std::vector<Material>& rest,
                 std::vector<Material>& out);

/// Messages for what is wrong with a set as the loader built it (a clock's cycle <= 0 or a time
/// not finite; a curve's clock missing, its width not its kind's (Coordinate, Normal: a positive
/// multiple of 3), its keys or values outside the pools, its keys not non-decreasing or outside
/// [0, 1], a value not finite; a route from a missing curve, to a target or field that does not
/// exist or of a kind the field does not take (routeTakes); a node whose parent does not come
/// before it or whose fields or matrix are not finite; object_node not one per object or naming a
/// missing node; a switch member not an object): one line each naming the clock, curve, route,
/// node or switch. Empty when valid. evaluateAt's preconditions are that this is empty.
std::vector<std::string> animationProblems(const AnimationSet& a, std::size_t object_count, std::size_t material_count);

}  // namespace tourgen

#include "tourgen/scene/scene.h"  // Material, for the users of materialsAt

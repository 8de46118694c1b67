#pragma once
// Internal: the Scene from a VRML graph Coin read, by SoCallbackAction: every triangle in
// world coordinates with its object, material and texture; lights, viewpoints, background.
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

class SoNode;

namespace tourgen {

struct VrmlAnimation;

/// Adds the triangles, objects, materials, lights, viewpoints, background and headlight
/// of the graph at `root` to `scene`. Objects are named by the nearest DEF on the path to
/// each shape (else the top-level node's type and index). Warns in `diag`, naming `path`,
/// of face sets given face normals (flattenOverSharedNormals()), of Coin's messages
/// during the walk, and of the shapes, lines and points that made no triangles. Call
/// after the graph passed the checks of vrml_validate.h and vrml_bounds.h.
///
/// With `anim` (vrml_animation.h; null: nothing moves), scene.animation takes its clocks and
/// curves, one AnimNode per instance of an animated Transform (its parent the nearest animated
/// Transform above it, `above` the rest matrix from that parent's frame, or the world, to its
/// parent frame), the routes per instance, and object_node: the triangles under an animated
/// Transform make objects of their own, attached to it (the object the nearest DEF names, with
/// "/" and the Transform's name, when that DEF lies above the Transform, e.g. a PROTO instance
/// whose body moves an arm). A routed Material makes Scene materials of its own (not shared
/// with equal ones), so it can change alone. Without animation the Scene is as without `anim`.
void walkVrmlGraph(SoNode* root, const std::string& path, Scene& scene, Diagnostics& diag,
                   const VrmlAnimation* anim = nullptr);

}  // namespace tourgen

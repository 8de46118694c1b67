#pragma once
// Internal: the Scene from a VRML graph Coin read, by SoCallbackAction: every triangle in
// world coordinates with its object, material and texture; lights, viewpoints, background.
#include <string>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

class SoNode;

namespace tourgen {

/// Adds the triangles, objects, materials, lights, viewpoints, background and headlight
/// of the graph at `root` to `scene`. Objects are named by the nearest DEF on the path to
/// each shape (else the top-level node's type and index). Warns in `diag`, naming `path`,
/// of face sets given face normals (flattenOverSharedNormals()), of Coin's messages
/// during the walk, and of the shapes, lines and points that made no triangles. Call
/// after the graph passed the checks of vrml_validate.h and vrml_bounds.h.
void walkVrmlGraph(SoNode* root, const std::string& path, Scene& scene, Diagnostics& diag);

}  // namespace tourgen

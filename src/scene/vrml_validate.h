#pragma once
// Internal: checks of a VRML97 graph that Coin does not make before it generates
// triangles (it dereferences a missing Coordinate and reads past short arrays).
#include <string>

#include "tourgen/base/diagnostics.h"

class SoNode;

namespace tourgen {

/// Every IndexedFaceSet / IndexedLineSet reachable from `root` has a Coordinate when it
/// has indices, and every coord/normal/color/texCoord index lies inside its array.
/// Returns false with one error in `diag` (naming the shape's nearest DEF name, and the
/// line of that DEF in `bytes`, the file's text) otherwise.
bool validateVrmlGeometry(SoNode* root, const std::string& path, const std::string& bytes,
                          Diagnostics& diag);

}  // namespace tourgen

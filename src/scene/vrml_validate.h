#pragma once
// Internal: checks of a VRML97 graph that Coin does not make before it generates
// triangles (it dereferences a missing Coordinate and reads past short arrays).
#include <string>

#include "tourgen/base/diagnostics.h"

class SoNode;

namespace tourgen {

/// The index lists as the file writes them, before Coin reads them (it keeps the low 32
/// bits of a larger number: 4294967298 became 2, 99999999999 became 1215752191).
/// `blanked`: the file's text with comments and strings blanked, lines kept. Every value
/// of a coordIndex, normalIndex, colorIndex or texCoordIndex list must be a whole number
/// (decimal, or hexadecimal 0x..) from -2147483648 to 2147483647; returns false with one
/// error naming the value as written, its field and line otherwise. `short_face_line`:
/// the line of the first face of an IndexedFaceSet's coordIndex with fewer than 3
/// indices (0: none), for the warning of dropShortFaces().
bool checkIndexText(const std::string& path, const std::string& blanked, int& short_face_line, Diagnostics& diag);

/// The image fields as the file writes them, before Coin reads them: an SFImage (the
/// `image` of a PixelTexture or another built-in node, a PROTO's, EXTERNPROTO's or
/// Script's field of type SFImage, an instance's value of one) is its width, height and
/// components, then one number per pixel, and Coin allocates width x height x components
/// bytes when it reads the first three. An image of width or height 0 holds no pixels
/// whatever its component count (Castle writes the empty image as 0 0 1): it is made the
/// empty image 0 0 0, the only one Coin reads, in `bytes` and `blanked` alike (`blanked`:
/// `bytes` as for checkIndexText(); lengths and lines kept), with nothing said. Returns
/// false with one error at the field's line when the component count is beyond 4 (or 0
/// with pixels), or when the rest of `blanked` is too short to hold width x height
/// numbers (each needs a character and a separator), so that a wrong or absurd size is
/// refused before it is allocated. Values (and a negative number) are checked by Coin.
bool checkImageText(const std::string& path, std::string& bytes, std::string& blanked, Diagnostics& diag);

/// Removes the faces of fewer than 3 indices (an empty face between two -1, a face of one
/// or two) from every IndexedFaceSet reachable from `root`, with their entries in the
/// per-vertex and per-face index lists; per-face normals or colors without an index list
/// get one, so that every kept face keeps its own. (Coin reads outside the arrays for
/// them: [ 0 1 -1 ] gave a vertex at y = 9.1e-44, [ -1 -1 -1 ] crashed it.) Call after
/// validateVrmlGeometry(). Returns the faces removed; `sets_out` the face sets changed.
long dropShortFaces(SoNode* root, long& sets_out);

/// The same for the polylines of every IndexedLineSet: those of fewer than 2 indices go
/// ([ -1 -1 -1 ] made Coin generate a segment from outside the array). Lines add no
/// surface, so nothing else depends on them.
long dropShortPolylines(SoNode* root, long& sets_out);

/// Every IndexedFaceSet / IndexedLineSet reachable from `root` has a Coordinate when it
/// has indices, and every coord/normal/color/texCoord index lies inside its array.
/// Returns false with one error in `diag` (naming the shape's nearest DEF name, the
/// index's value and the line that writes it in `blanked`, the file's text as for
/// checkIndexText(), else the line of that DEF) otherwise.
bool validateVrmlGeometry(SoNode* root, const std::string& path, const std::string& blanked,
                          Diagnostics& diag);

}  // namespace tourgen

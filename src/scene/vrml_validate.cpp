// Index checks for VRML97 indexed geometry (VRML97 spec §6.23 IndexedFaceSet,
// §6.24 IndexedLineSet: which index list applies per vertex or per face).
#include "vrml_validate.h"
#include "vrml_walk.h"

#include <Inventor/VRMLnodes/SoVRMLColor.h>
#include <Inventor/VRMLnodes/SoVRMLCoordinate.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedFaceSet.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedLine.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedLineSet.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedShape.h>
#include <Inventor/VRMLnodes/SoVRMLNormal.h>
#include <Inventor/VRMLnodes/SoVRMLTextureCoordinate.h>
#include <Inventor/fields/SoMFNode.h>
#include <Inventor/fields/SoSFNode.h>
#include <Inventor/lists/SoFieldList.h>
#include <Inventor/misc/SoChildList.h>
#include <Inventor/nodes/SoNode.h>

#include <algorithm>
#include <set>
#include <vector>

namespace tourgen {
namespace {

struct Found {
  SoNode* shape;      // an SoVRMLIndexedShape (face set) or SoVRMLIndexedLine (line set)
  std::string owner;  // nearest DEF name above it (or its own)
};

/// Count of the array a vertex-attribute node holds; -1 when the node is absent.
int arraySize(const SoNode* n) {
  if (!n) return -1;
  if (n->isOfType(SoVRMLCoordinate::getClassTypeId())) return static_cast<const SoVRMLCoordinate*>(n)->point.getNum();
  if (n->isOfType(SoVRMLNormal::getClassTypeId())) return static_cast<const SoVRMLNormal*>(n)->vector.getNum();
  if (n->isOfType(SoVRMLColor::getClassTypeId())) return static_cast<const SoVRMLColor*>(n)->color.getNum();
  if (n->isOfType(SoVRMLTextureCoordinate::getClassTypeId()))
    return static_cast<const SoVRMLTextureCoordinate*>(n)->point.getNum();
  return 0;  // a node of the wrong kind holds nothing usable
}

struct Problem {
  std::string what;
};

/// First index of `indices` (skipping the -1 separators) outside [0, size), as text.
bool checkIndices(const SoMFInt32& indices, const char* list, int size, const char* array, Problem& p) {
  for (int i = 0; i < indices.getNum(); ++i) {
    const int32_t v = indices[i];
    if (v == -1) continue;
    if (v < -1 || v >= size) {
      p.what = std::string(list) + "[" + std::to_string(i) + "] = " + std::to_string(v) +
               " is out of range (its " + array + " has " + std::to_string(size) + " entries)";
      return false;
    }
  }
  return true;
}

int faceCount(const SoMFInt32& coord_index) {
  int faces = 0;
  bool open = false;
  for (int i = 0; i < coord_index.getNum(); ++i) {
    if (coord_index[i] == -1) {
      faces += open;
      open = false;
    } else {
      open = true;
    }
  }
  return faces + open;
}

/// One attribute (normal, color): per vertex through its index list or coordIndex; per
/// face through its index list or the face number.
bool checkAttribute(const SoMFInt32& coord_index, const SoNode* node, bool per_vertex,
                    const SoMFInt32& index, const char* index_name, const char* array, Problem& p) {
  const int n = arraySize(node);
  if (n < 0) return true;
  const int faces = faceCount(coord_index);
  if (per_vertex) {
    if (index.getNum() == 0) return checkIndices(coord_index, "coordIndex", n, array, p);
    // Per vertex, the index list follows coordIndex entry for entry (Coin reads it so, past
    // a shorter list's end: found by fuzz_load_vrml).
    if (index.getNum() < coord_index.getNum()) {
      p.what = std::string(index_name) + " has " + std::to_string(index.getNum()) + " entries but coordIndex has " +
               std::to_string(coord_index.getNum()) + " (per vertex, one for each)";
      return false;
    }
    return checkIndices(index, index_name, n, array, p);
  }
  if (index.getNum() > 0) {
    if (index.getNum() < faces) {
      p.what = std::string(index_name) + " has " + std::to_string(index.getNum()) + " entries for " +
               std::to_string(faces) + " faces (per face, one for each)";
      return false;
    }
    return checkIndices(index, index_name, n, array, p);
  }
  if (faces > n) {
    p.what = std::string("there are ") + std::to_string(faces) + " faces but its " + array + " has only " +
             std::to_string(n) + " entries (one per face)";
    return false;
  }
  return true;
}

/// A face or line set's coordinates: present when there are indices, every index inside.
bool checkCoordinates(const SoMFInt32& coord_index, const SoNode* coord, Problem& p) {
  if (coord_index.getNum() > 0 && (!coord || !coord->isOfType(SoVRMLCoordinate::getClassTypeId()))) {
    p.what = "has a coordIndex but no Coordinate node (coord)";
    return false;
  }
  return coord_index.getNum() == 0 || checkIndices(coord_index, "coordIndex", arraySize(coord), "Coordinate", p);
}

bool checkShape(const SoVRMLIndexedShape* s, Problem& p) {
  if (!checkCoordinates(s->coordIndex, s->coord.getValue(), p)) return false;
  if (s->coordIndex.getNum() == 0) return true;
  const bool face_set = s->isOfType(SoVRMLIndexedFaceSet::getClassTypeId());
  if (face_set) {
    const auto* fs = static_cast<const SoVRMLIndexedFaceSet*>(s);
    if (!checkAttribute(s->coordIndex, s->normal.getValue(), s->normalPerVertex.getValue(), fs->normalIndex,
                        "normalIndex", "Normal", p))
      return false;
    const SoNode* tex = s->texCoord.getValue();
    if (tex && !checkAttribute(s->coordIndex, tex, true, fs->texCoordIndex, "texCoordIndex", "TextureCoordinate", p))
      return false;
  }
  return checkAttribute(s->coordIndex, s->color.getValue(), s->colorPerVertex.getValue(), s->colorIndex, "colorIndex",
                        "Color", p);
}

/// An IndexedLineSet (Coin dereferenced its missing Coordinate: found by fuzz_load_x3d).
bool checkLines(const SoVRMLIndexedLine* s, Problem& p) {
  if (!checkCoordinates(s->coordIndex, s->coord.getValue(), p)) return false;
  return s->coordIndex.getNum() == 0 ||
         checkAttribute(s->coordIndex, s->color.getValue(), s->colorPerVertex.getValue(), s->colorIndex, "colorIndex",
                        "Color", p);
}

}  // namespace

bool validateVrmlGeometry(SoNode* root, const std::string& path, const std::string& bytes,
                          Diagnostics& diag) {
  std::set<SoNode*> visited;
  std::vector<Found> shapes;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string& owner) {
    if (n->isOfType(SoVRMLIndexedShape::getClassTypeId()) || n->isOfType(SoVRMLIndexedLine::getClassTypeId()))
      shapes.push_back({n, owner});
  });
  for (const Found& f : shapes) {
    Problem p;
    const bool ok = f.shape->isOfType(SoVRMLIndexedShape::getClassTypeId())
                        ? checkShape(static_cast<const SoVRMLIndexedShape*>(f.shape), p)
                        : checkLines(static_cast<const SoVRMLIndexedLine*>(f.shape), p);
    if (ok) continue;
    std::string type = f.shape->getTypeId().getName().getString();
    if (type.rfind("VRML", 0) == 0) type.erase(0, 4);
    int line = 0;
    if (!f.owner.empty()) {
      const std::size_t at = bytes.find("DEF " + f.owner);
      if (at != std::string::npos) line = 1 + static_cast<int>(std::count(bytes.begin(), bytes.begin() + at, '\n'));
    }
    diag.error(path, line, type + (f.owner.empty() ? std::string() : " in " + quoteUserText(f.owner)) + ": " +
                               p.what + "; fix the indices or the arrays");
    return false;
  }
  return true;
}

}  // namespace tourgen

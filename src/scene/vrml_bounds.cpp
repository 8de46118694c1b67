// Work bounds on a parsed VRML graph (vrml_bounds.h).
#include "vrml_bounds.h"

#include <Inventor/VRMLnodes/SoVRMLBox.h>
#include <Inventor/VRMLnodes/SoVRMLCone.h>
#include <Inventor/VRMLnodes/SoVRMLCoordinate.h>
#include <Inventor/VRMLnodes/SoVRMLCylinder.h>
#include <Inventor/VRMLnodes/SoVRMLElevationGrid.h>
#include <Inventor/VRMLnodes/SoVRMLExtrusion.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedFaceSet.h>
#include <Inventor/VRMLnodes/SoVRMLNormal.h>
#include <Inventor/VRMLnodes/SoVRMLSphere.h>
#include <Inventor/fields/SoMFInt32.h>
#include <Inventor/fields/SoMFNode.h>
#include <Inventor/fields/SoMFString.h>
#include <Inventor/fields/SoSFNode.h>
#include <Inventor/lists/SoFieldList.h>
#include <Inventor/misc/SoChildList.h>
#include <Inventor/nodes/SoShape.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>
#include <vector>

#include "vrml_walk.h"

namespace tourgen {
namespace {

/// Triangles of one geometry node, by itself [count].
double ownTriangles(SoNode* n) {
  if (n->isOfType(SoVRMLIndexedFaceSet::getClassTypeId())) {
    const SoMFInt32& ci = static_cast<SoVRMLIndexedFaceSet*>(n)->coordIndex;
    double tris = 0;
    int corners = 0;
    const int count = ci.getNum();
    const int32_t* v = ci.getValues(0);
    for (int i = 0; i < count; ++i) {
      if (v[i] < 0) {
        tris += std::max(0, corners - 2);
        corners = 0;
      } else {
        ++corners;
      }
    }
    return tris + std::max(0, corners - 2);
  }
  if (n->isOfType(SoVRMLElevationGrid::getClassTypeId())) {
    const auto* g = static_cast<SoVRMLElevationGrid*>(n);
    const double x = g->xDimension.getValue(), z = g->zDimension.getValue();
    return x > 1 && z > 1 ? 2.0 * (x - 1) * (z - 1) : 0.0;
  }
  if (n->isOfType(SoVRMLExtrusion::getClassTypeId())) {
    const auto* e = static_cast<SoVRMLExtrusion*>(n);
    const double spine = e->spine.getNum(), cross = e->crossSection.getNum();
    return 2.0 * std::max(0.0, spine - 1) * std::max(0.0, cross - 1) + 2.0 * cross;
  }
  if (n->isOfType(SoVRMLBox::getClassTypeId())) return 12;
  // Coin's tessellation of the round primitives at the default complexity stays far below.
  if (n->isOfType(SoVRMLSphere::getClassTypeId()) || n->isOfType(SoVRMLCylinder::getClassTypeId()) ||
      n->isOfType(SoVRMLCone::getClassTypeId()))
    return 2000;
  if (n->isOfType(SoShape::getClassTypeId())) {
    // Other shapes (VRML 1.0, Inventor): their coordIndex when they have one.
    if (SoField* f = n->getField("coordIndex"); f && f->isOfType(SoMFInt32::getClassTypeId()))
      return static_cast<SoMFInt32*>(f)->getNum();
    return 2000;
  }
  return 0;
}

/// What `n` holds, each as often as it is used: its node-valued fields (a VRML97 node's
/// children, choice, level, geometry, …), or, for a node without such fields (Inventor and
/// VRML 1.0 groups, an Inline's loaded file), its child list. Not both: Coin mirrors a
/// VRML97 node's fields into its child list, and counting both doubles every level.
template <class F>
void forEachUse(SoNode* n, F&& f) {
  SoFieldList fields;
  n->getFields(fields);
  bool has_node_fields = false;
  for (int i = 0; i < fields.getLength(); ++i) {
    SoField* field = fields[i];
    if (field->isOfType(SoSFNode::getClassTypeId())) {
      has_node_fields = true;
      if (SoNode* c = static_cast<SoSFNode*>(field)->getValue()) f(c);
    } else if (field->isOfType(SoMFNode::getClassTypeId())) {
      has_node_fields = true;
      auto* mf = static_cast<SoMFNode*>(field);
      for (int k = 0; k < mf->getNum(); ++k)
        if (SoNode* c = (*mf)[k]) f(c);
    }
  }
  if (has_node_fields) return;
  if (SoChildList* children = n->getChildren())
    for (int i = 0; i < children->getLength(); ++i) f((*children)[i]);
}

/// Post-order over the graph without recursion (the graph may be deep): the triangles of
/// each node's whole subtree, memoised per node.
double subtreeTriangles(SoNode* root) {
  std::unordered_map<SoNode*, double> done;
  struct Frame {
    SoNode* node;
    bool expanded;
  };
  std::vector<Frame> stack{{root, false}};
  while (!stack.empty()) {
    Frame f = stack.back();
    if (done.count(f.node)) {
      stack.pop_back();
      continue;
    }
    if (!f.expanded) {
      stack.back().expanded = true;
      forEachUse(f.node, [&](SoNode* c) {
        if (!done.count(c)) stack.push_back({c, false});
      });
      continue;
    }
    stack.pop_back();
    double sum = ownTriangles(f.node);
    forEachUse(f.node, [&](SoNode* c) {
      auto it = done.find(c);
      if (it != done.end()) sum += it->second;  // a cycle (none in Coin's graphs) adds nothing
    });
    done[f.node] = sum;
  }
  return done[root];
}

std::string ordinal(int k) {
  const int n = k + 1;
  const char* suffix = (n % 100 >= 11 && n % 100 <= 13) ? "th" : n % 10 == 1 ? "st" : n % 10 == 2 ? "nd" : n % 10 == 3 ? "rd" : "th";
  return std::to_string(n) + suffix;
}

}  // namespace

double estimateTriangles(SoNode* root) { return root ? subtreeTriangles(root) : 0.0; }

std::string checkElevationGrids(SoNode* root, int& index_out) {
  std::set<SoNode*> visited;
  std::vector<SoVRMLElevationGrid*> grids;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string&) {
    if (n->isOfType(SoVRMLElevationGrid::getClassTypeId())) grids.push_back(static_cast<SoVRMLElevationGrid*>(n));
  });
  for (std::size_t k = 0; k < grids.size(); ++k) {
    const SoVRMLElevationGrid* g = grids[k];
    const long long x = g->xDimension.getValue(), z = g->zDimension.getValue();
    const long long heights = g->height.getNum();
    const bool too_big = x > (1 << 20) || z > (1 << 20);
    if (x <= 0 || z <= 0) continue;  // an empty grid draws nothing (Coin skips it)
    if (!too_big && heights >= x * z) continue;
    index_out = static_cast<int>(k);
    const std::string name = g->getName().getLength() > 0 ? std::string(" (DEF ") + g->getName().getString() + ")" : "";
    return "the " + ordinal(static_cast<int>(k)) + " ElevationGrid" + name + " has " + std::to_string(heights) +
           " heights, needs xDimension x zDimension = " + std::to_string(x) + " x " + std::to_string(z) + " = " +
           std::to_string(x * z) + "; give one height per grid point";
  }
  return "";
}

std::string checkTextLengths(SoNode* root, std::string& type_out, int& index_out) {
  std::set<SoNode*> visited;
  std::map<std::string, int> seen;  // node type -> how many so far
  std::string problem;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string&) {
    if (!problem.empty() || !n->isOfType(SoShape::getClassTypeId())) return;
    SoField* f = n->getField("string");
    if (!f || !f->isOfType(SoMFString::getClassTypeId())) return;
    std::string type = n->getTypeId().getName().getString();
    if (type.rfind("VRML", 0) == 0) type.erase(0, 4);
    const int index = seen[type]++;
    const auto* strings = static_cast<SoMFString*>(f);
    double characters = 0;
    for (int i = 0; i < strings->getNum(); ++i) characters += (*strings)[i].getLength();
    if (characters <= kMaxTextCharacters) return;
    type_out = type;
    index_out = index;
    char count[32];
    std::snprintf(count, sizeof count, "%.0f", characters);
    problem = type + " holds " + count + " characters in its " + std::to_string(strings->getNum()) + " string" +
              (strings->getNum() == 1 ? "" : "s") + ", more than " + std::to_string(static_cast<int>(kMaxTextCharacters)) +
              " (laying out text takes time with its length; a label has tens); shorten it";
  });
  return problem;
}

int flattenOverSharedNormals(SoNode* root, std::set<const SoNode*>& changed, long& widest) {
  std::set<SoNode*> visited;
  std::vector<SoVRMLIndexedFaceSet*> sets;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string&) {
    if (n->isOfType(SoVRMLIndexedFaceSet::getClassTypeId())) sets.push_back(static_cast<SoVRMLIndexedFaceSet*>(n));
  });
  int count = 0;
  for (SoVRMLIndexedFaceSet* ifs : sets) {
    if (ifs->normal.getValue() != nullptr) continue;  // its own normals: Coin generates none
    SoNode* coord_node = ifs->coord.getValue();
    if (!coord_node || !coord_node->isOfType(SoVRMLCoordinate::getClassTypeId())) continue;
    const SoMFVec3f& points = static_cast<SoVRMLCoordinate*>(coord_node)->point;
    const int n_points = points.getNum();
    const int n_index = ifs->coordIndex.getNum();
    const int32_t* idx = ifs->coordIndex.getValues(0);
    std::vector<long> faces_at(static_cast<std::size_t>(std::max(n_points, 0)), 0);
    for (int i = 0; i < n_index; ++i)
      if (idx[i] >= 0 && idx[i] < n_points) ++faces_at[static_cast<std::size_t>(idx[i])];
    double work = 0;
    long most = 0;
    for (long f : faces_at) {
      most = std::max(most, f);
      if (f > kWideVertexFaces) work += static_cast<double>(f) * static_cast<double>(f);
    }
    if (work <= kWideSharingWork) continue;
    widest = std::max(widest, most);
    // One normal per face (Newell's method over its corners), in the face's order.
    const SbVec3f* p = points.getValues(0);
    std::vector<SbVec3f> normals;
    SbVec3f sum(0, 0, 0);
    int first = -1, prev = -1;
    auto close = [&]() {
      if (first >= 0 && prev >= 0) {
        const SbVec3f& a = p[prev];
        const SbVec3f& b = p[first];
        sum += SbVec3f((a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]), (a[0] - b[0]) * (a[1] + b[1]));
      }
      if (first >= 0) {
        if (!ifs->ccw.getValue()) sum = -sum;
        if (sum.length() > 0) sum.normalize();
        normals.push_back(sum);  // a zero normal: the scene builder uses the face's own
      }
      sum.setValue(0, 0, 0);
      first = prev = -1;
    };
    for (int i = 0; i < n_index; ++i) {
      const int v = idx[i];
      if (v < 0) {
        close();
        continue;
      }
      if (v >= n_points) continue;  // Coin reports the bad index itself
      if (first < 0) first = v;
      if (prev >= 0) {
        const SbVec3f& a = p[prev];
        const SbVec3f& b = p[v];
        sum += SbVec3f((a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]), (a[0] - b[0]) * (a[1] + b[1]));
      }
      prev = v;
    }
    close();
    auto* normal = new SoVRMLNormal;
    normal->vector.setValues(0, static_cast<int>(normals.size()), normals.data());
    ifs->normal.setValue(normal);
    ifs->normalPerVertex.setValue(FALSE);
    ifs->normalIndex.setNum(0);
    changed.insert(ifs);
    ++count;
  }
  return count;
}

}  // namespace tourgen

#pragma once
// Internal: every node of a Coin graph reachable through children and SFNode/MFNode
// fields, each once, with the nearest DEF name on the way down (its own included).
// (SoSearchAction's paths would need the SoPath -> SoFullPath downcast to reach nodes
// in fields such as Appearance.texture, which is undefined behaviour.)
#include <Inventor/fields/SoMFNode.h>
#include <Inventor/fields/SoSFNode.h>
#include <Inventor/lists/SoFieldList.h>
#include <Inventor/misc/SoChildList.h>
#include <Inventor/nodes/SoNode.h>

#include <set>
#include <string>

namespace tourgen {

template <class Visit>
void forEachNode(SoNode* node, std::string owner, std::set<SoNode*>& visited, Visit&& visit) {
  if (!node || !visited.insert(node).second) return;
  if (node->getName().getLength() > 0) owner = node->getName().getString();
  visit(node, owner);
  if (SoChildList* children = node->getChildren())
    for (int i = 0; i < children->getLength(); ++i) forEachNode((*children)[i], owner, visited, visit);
  SoFieldList fields;
  node->getFields(fields);
  for (int i = 0; i < fields.getLength(); ++i) {
    SoField* f = fields[i];
    if (f->isOfType(SoSFNode::getClassTypeId())) {
      forEachNode(static_cast<SoSFNode*>(f)->getValue(), owner, visited, visit);
    } else if (f->isOfType(SoMFNode::getClassTypeId())) {
      auto* mf = static_cast<SoMFNode*>(f);
      for (int k = 0; k < mf->getNum(); ++k) forEachNode((*mf)[k], owner, visited, visit);
    }
  }
}

}  // namespace tourgen

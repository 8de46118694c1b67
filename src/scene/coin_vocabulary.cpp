// Coin's node types and fields (coin_vocabulary.h).
#include "coin_vocabulary.h"

#include <Inventor/SbName.h>
#include <Inventor/SoType.h>
#include <Inventor/fields/SoField.h>
#include <Inventor/fields/SoMFEnum.h>
#include <Inventor/fields/SoMFNode.h>
#include <Inventor/fields/SoMFString.h>
#include <Inventor/fields/SoSFEnum.h>
#include <Inventor/fields/SoSFNode.h>
#include <Inventor/fields/SoSFString.h>
#include <Inventor/nodes/SoNode.h>

#include <map>
#include <string>

namespace tourgen {
namespace {

class CoinVocabulary final : public VrmlVocabulary {
 public:
  CoinVocabulary(bool vrml2, std::function<bool(const std::vector<std::string>&)> found)
      : vrml2_(vrml2), found_(std::move(found)) {}
  ~CoinVocabulary() override {
    for (auto& [name, node] : instances_)
      if (node) node->unref();
  }
  CoinVocabulary(const CoinVocabulary&) = delete;
  CoinVocabulary& operator=(const CoinVocabulary&) = delete;

  bool knowsNode(const std::string& type) const override { return !typeOf(type).isBad(); }

  bool leftOutSilently(const std::string& type) const override {
    // No geometry; Coin's Sound reports an error when sound support is off (it is here).
    return vrml2_ && (type == "Sound" || type == "AudioClip");
  }

  VrmlValue fieldOf(const std::string& type, const std::string& field) const override {
    SoNode* n = instance(type);
    if (!n) return VrmlValue::Other;
    SoField* f = n->getField(SbName(field.c_str()));
    if (!f) return VrmlValue::Unknown;
    if (f->isOfType(SoSFNode::getClassTypeId())) return VrmlValue::Node;
    if (f->isOfType(SoMFNode::getClassTypeId())) return VrmlValue::Nodes;
    if (f->isOfType(SoSFEnum::getClassTypeId()) || f->isOfType(SoMFEnum::getClassTypeId())) return VrmlValue::Word;
    if (f->isOfType(SoSFString::getClassTypeId()) || f->isOfType(SoMFString::getClassTypeId())) return VrmlValue::Text;
    return VrmlValue::Other;
  }

  bool isChildNode(const std::string& type) const override {
    // VRML97's nodes that belong in a node field of their own kind. Inventor nodes Coin
    // reads in VRML97 files stay children (Coin's own extension).
    if (!vrml2_) return true;
    const SoType t = typeOf(type);
    if (t.isBad() || std::string(t.getName().getString()).rfind("VRML", 0) != 0) return true;
    for (const char* kind : {"VRMLGeometry", "VRMLMaterial", "VRMLAppearance", "VRMLTexture", "VRMLTextureTransform",
                             "VRMLCoordinate", "VRMLColor", "VRMLNormal", "VRMLTextureCoordinate", "VRMLFontStyle"}) {
      const SoType k = SoType::fromName(SbName(kind));
      if (!k.isBad() && t.isDerivedFrom(k)) return false;
    }
    return true;
  }

  std::string fieldDefault(const std::string& type, const std::string& field) const override {
    SoNode* n = instance(type);
    SoField* f = n ? n->getField(SbName(field.c_str())) : nullptr;
    if (!f) return "";
    SbString value;
    f->get(value);
    std::string text = value.getString();
    if (text.find_first_not_of(" \t\n") == std::string::npos) text = "[ ]";  // an empty multiple-value field
    return text;
  }

  bool externProtoFound(const std::vector<std::string>& urls) const override { return found_(urls); }

 private:
  /// The node type Coin reads for `name` here (badType when none): in a VRML97 file
  /// "VRML" + name first, as Coin's reader does, then the name itself.
  SoType typeOf(const std::string& name) const {
    auto it = types_.find(name);
    if (it != types_.end()) return it->second;
    SoType t = SoType::badType();
    for (int k = vrml2_ ? 0 : 1; k < 2 && t.isBad(); ++k) {
      const SoType c = SoType::fromName(SbName((k == 0 ? "VRML" + name : name).c_str()));
      if (!c.isBad() && c.isDerivedFrom(SoNode::getClassTypeId()) && c.canCreateInstance()) t = c;
    }
    types_.emplace(name, t);
    return t;
  }
  SoNode* instance(const std::string& name) const {
    auto it = instances_.find(name);
    if (it != instances_.end()) return it->second;
    SoNode* n = nullptr;
    const SoType t = typeOf(name);
    if (!t.isBad()) n = static_cast<SoNode*>(t.createInstance());
    if (n) n->ref();
    instances_.emplace(name, n);
    return n;
  }

  bool vrml2_;
  std::function<bool(const std::vector<std::string>&)> found_;
  mutable std::map<std::string, SoType> types_;
  mutable std::map<std::string, SoNode*> instances_;
};

}  // namespace

std::unique_ptr<VrmlVocabulary> coinVocabulary(bool vrml2,
                                               std::function<bool(const std::vector<std::string>&)> extern_found) {
  return std::make_unique<CoinVocabulary>(vrml2, std::move(extern_found));
}

}  // namespace tourgen

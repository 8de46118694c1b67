// X3D DEF names made VRML97 names (x3d_names.h).
#include "x3d_names.h"

#include <vector>

namespace tourgen::x3d {
namespace {

/// A byte VRML97 and Coin read anywhere in a name, as it is: printable ASCII. (VRML97 takes
/// UTF-8 too, but Coin makes each byte of it a '_' as it reads the name.)
bool restByte(unsigned char c) {
  if (c <= 0x20 || c >= 0x7f) return false;
  switch (c) {
    case '"': case '#': case '\'': case ',': case '.': case '[': case '\\': case ']': case '{': case '}':
    case '(': case ')': case '|':
      return false;
    default:
      return true;
  }
}

/// A byte that may also begin a name.
bool firstByte(unsigned char c) { return restByte(c) && !(c >= '0' && c <= '9') && c != '+' && c != '-'; }

}  // namespace

bool isVrml97Name(std::string_view name) {
  if (name.empty() || !firstByte(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!restByte(static_cast<unsigned char>(c))) return false;
  return true;
}

std::string VrmlNames::of(const std::string& name, const pugi::xml_node& any_node) {
  auto known = vrml_of_.find(name);
  if (known != vrml_of_.end()) return known->second;
  if (isVrml97Name(name)) return name;
  if (!collected_) {
    std::vector<pugi::xml_node> stack{any_node.root()};  // every element, without recursion (a deep file)
    while (!stack.empty()) {
      const pugi::xml_node n = stack.back();
      stack.pop_back();
      if (const pugi::xml_attribute def = n.attribute("DEF")) taken_.insert(def.value());
      for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
        if (c.type() == pugi::node_element) stack.push_back(c);
    }
    collected_ = true;
  }
  std::string base;
  for (char c : name) base += restByte(static_cast<unsigned char>(c)) ? c : '_';
  if (base.empty() || !firstByte(static_cast<unsigned char>(base[0]))) base.insert(base.begin(), '_');
  std::string candidate = base;
  for (int k = 2; taken_.count(candidate); ++k) candidate = base + "_" + std::to_string(k);
  taken_.insert(candidate);
  if (!name.empty()) x3d_of_[candidate] = name;  // DEF="" names nothing: its object keeps "_"
  return vrml_of_[name] = candidate;
}

}  // namespace tourgen::x3d

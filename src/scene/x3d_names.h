#pragma once
// Internal: X3D DEF names as the VRML97 translation writes them (x3d_translate.h). X3D's
// XML encoding takes names VRML97 cannot (an xs:ID such as "Box.001", and in practice
// anything: "1st", "-a", "a b"); Coin refuses them after DEF or USE (and mangles non-ASCII
// ones). Such a name is
// written as a legal one, the same at every DEF and USE of it, that no other DEF name of
// the document has; object names are given back their X3D spelling after the load.
#include <map>
#include <pugixml.hpp>
#include <set>
#include <string>
#include <string_view>

namespace tourgen::x3d {

/// A name VRML97 reads after DEF and USE (ISO/IEC 14772-1 Annex A, IdFirstChar and
/// IdRestChars: no control characters or blanks, none of " # ' , . [ \ ] { }, no digit,
/// + or - first) that Coin also reads as it is (it refuses ( ) | too, and makes every byte
/// of a non-ASCII character a '_').
bool isVrml97Name(std::string_view name);

/// The DEF names of a translated document, in the order the translation meets them.
class VrmlNames {
 public:
  /// The VRML97 name of X3D name `name` of the document that holds `any_node`: the name
  /// itself when isVrml97Name(), else its illegal characters made '_' (and a '_' before a
  /// first character that may only follow), with "_2", "_3", ... after it when another
  /// name of the document (a DEF, or a name renamed before) already reads so.
  std::string of(const std::string& name, const pugi::xml_node& any_node);
  /// VRML97 name -> X3D name, for the names that were renamed (but the empty name).
  const std::map<std::string, std::string>& renamed() const { return x3d_of_; }

 private:
  bool collected_ = false;
  std::set<std::string> taken_;                 // every DEF name of the document, and the renamings
  std::map<std::string, std::string> vrml_of_;  // X3D name -> VRML97 name (renamed ones)
  std::map<std::string, std::string> x3d_of_;   // the other way
};

}  // namespace tourgen::x3d

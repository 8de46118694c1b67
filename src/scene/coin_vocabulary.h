#pragma once
// Internal: what Coin3D parses, for the lenient pre-pass (vrml_lenient.h): its node types
// (in a VRML97 file by their VRML97 names, which Coin registers as "VRML" + name) and each
// type's fields, from one instance of the type.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vrml_lenient.h"

namespace tourgen {

/// Coin's vocabulary for a VRML97 file (`vrml2`) or a VRML 1.0 / Inventor one;
/// `extern_found` answers VrmlVocabulary::externProtoFound. initCoin() must have run.
std::unique_ptr<VrmlVocabulary> coinVocabulary(bool vrml2,
                                               std::function<bool(const std::vector<std::string>&)> extern_found);

}  // namespace tourgen

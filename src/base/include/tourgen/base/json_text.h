#pragma once
// JSON text of a value whose strings may hold bytes that are not UTF-8 (a tour's label, a
// model's texture URL): such bytes become U+FFFD instead of nlohmann::json throwing
// type_error.316 at the end of a run. Header only; the caller links nlohmann_json.
#include <nlohmann/json.hpp>
#include <string>

namespace tourgen {

inline std::string jsonText(const nlohmann::json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tourgen

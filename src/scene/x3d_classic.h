#pragma once
// Internal: X3D's classic encoding (.x3dv, ISO/IEC 19776-2) rewritten as its XML encoding,
// so that one translator (x3d_translate.h) reads both and the same scene in either
// encoding gives the same Scene. The VRML97 reader (load_vrml.cpp) calls it for a file
// that is classic X3D, then reads the XML as it reads a .x3d.
//
// Each node's element starts on the line its node starts on in the classic text, so the
// translator's messages (and Coin's, mapped back) name the classic file's lines.
//
// Carried: the header (#X3D V3.0 to V4.x), PROFILE, COMPONENT, META (read, not needed),
// UNIT (as <unit> in <head>), nodes with DEF/USE, every field value (a node, a list of
// nodes, numbers, booleans, strings), IS, PROTO and EXTERNPROTO declarations and their
// instances (as ProtoDeclare / ExternProtoDeclare / ProtoInstance with fieldValues), PROTO
// statements inside a node or its list of nodes (known up to its end), a node's own field
// declarations (a Script's, a shader's: as <field>s, `... IS protoField` as <IS><connect>).
// ROUTE, IMPORT and EXPORT statements are read and left out: they add no geometry.
#include <string>

#include "tourgen/base/diagnostics.h"

namespace tourgen {

/// Rewrites classic X3D `text` (the file `path`, for messages) as X3D XML into `xml`.
/// False with one error in `diag` (at its line) when the header is not an X3D one, a
/// token is out of place, a string or a brace is not closed, a field has no value, or
/// nodes nest deeper than `max_depth`. The work is linear in the size of `text`.
bool classicToX3dXml(const std::string& text, const std::string& path, int max_depth, std::string& xml,
                     Diagnostics& diag);

/// True when `bytes` look like classic X3D (a "#X3D" header first).
bool looksLikeX3dClassic(const std::string& bytes);

}  // namespace tourgen

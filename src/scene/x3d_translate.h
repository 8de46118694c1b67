#pragma once
// Internal: X3D's XML encoding translated into VRML97 text for Coin3D (issue 16, first
// part). The VRML97 reader (load_vrml.cpp) calls it for a file that is X3D XML, then reads
// the text as it reads a .wrl: Inlines, textures and the pre-checks work the same, and
// every line of the text is mapped back to the line of the X3D element it came from.
//
// Carried: the VRML97 nodes as X3D writes them, DEF/USE, containerField (given or the
// node's default), Switch/LOD children, X3D nodes with a VRML97 equivalent (StaticGroup,
// CAD grouping, OrthoViewpoint, CoordinateDouble, ColorRGBA, TwoSidedMaterial,
// PhysicalMaterial and UnlitMaterial as a Material, an X3D 4.0 material's drawn texture as
// its Appearance's), X3D's composed geometry and Geometry2D's surfaces (x3d_geometry2d.h)
// as IndexedFaceSets, nodes with visible FALSE in a Switch that draws nothing, prototypes
// as PROTO / EXTERNPROTO (IS/connect, fieldValue, node-valued fields, the body's own DEF
// names; X3D field types as Coin reads them; a ProtoDeclare inside a node written before the
// statement that holds it; an external prototype's default containerField read from its
// file), X3D-only fields left out. Left out with a notice: prototype fields of types Coin
// cannot read with their IS and fieldValues, an IS to a field the VRML97 node has not, a
// fieldValue or IS of a field the prototype does not declare. Carried for the model's
// animation: TimeSensor (its X3D-only pauseTime, resumeTime, description left out with a
// notice), the Position, Orientation, Scalar, Color, Coordinate and Normal interpolators, and
// ROUTE (x3d_routes.cpp: checked against the DEFs and fields of its scope; one tourgen cannot
// carry is left out with a notice at its line). Skipped without a word: sensors, sequencers,
// triggers, Script, metadata. Skipped with a warning per type (count and first line): every
// other node.
//
// The translation's code: x3d_translator.h (the Translator, and which file holds what).
#include <map>
#include <string>
#include <vector>

#include "tourgen/base/diagnostics.h"
#include "x3d_names.h"

namespace tourgen {

class AssetRoot;

struct X3dTranslation {
  std::string vrml;                  ///< "#VRML V2.0 utf8" and the scene
  std::vector<int> x3d_line;         ///< per VRML line (index 0 = line 1): its X3D line
  struct Skipped {
    int count = 0, first_line = 0;
  };
  std::map<std::string, Skipped> skipped;  ///< node types left out with a warning
  std::map<std::string, Skipped> skipped_geometry;  ///< of those, the ones in a Shape (lost triangles)
  /// Attributes that are not fields of their node in X3D (misspellings, extensions): (node, attribute).
  std::map<std::pair<std::string, std::string>, Skipped> ignored;
  /// Anything else the translation left out or changed and the user should hear about, by
  /// its message (said once, with the count and the first X3D line): notice().
  std::map<std::string, Skipped> notices;
  /// Counts one occurrence of `message` at X3D line `x3d_line`. The message says what was
  /// left out and why, without a line (the warning adds count and first line).
  void notice(const std::string& message, int x3d_line);
  /// The DEF names as the VRML97 text writes them (x3d_names.h): those VRML97 cannot read
  /// renamed, consistently at every DEF and USE.
  x3d::VrmlNames names;
  /// The X3D line of VRML line `vrml_line` (1-based; 0 stays 0).
  int lineOf(int vrml_line) const;
};

/// Translates X3D XML `text` (the file `path`, for messages). False with one error in
/// `diag` (at its line) when the file is not well-formed XML, has no <X3D> root or
/// <Scene>, uses a name before its DEF or one never defined, places a node in a field
/// its parent does not have, or nests deeper than `max_depth` elements. An
/// ExternProtoDeclare's file (relative to `path`, inside `asset_root`; none is read when
/// null) is read, bounded, for the default containerField of its instances.
bool translateX3dXml(const std::string& text, const std::string& path, const AssetRoot* asset_root, int max_depth,
                     X3dTranslation& out, Diagnostics& diag);

/// True when `bytes` look like X3D XML (an <?xml declaration or an <X3D element first).
bool looksLikeX3dXml(const std::string& bytes);

}  // namespace tourgen

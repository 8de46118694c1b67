#pragma once
// Internal: bounds on the work a parsed VRML graph can cause, checked before the walk
// that generates its triangles (issue 15).
//  - estimateTriangles(): the triangles the walk would produce, counted over the graph
//    as Coin holds it (a DEF'd node once, times its uses), so that a 1 KB file whose
//    DEF/USE doubling expands to millions of copies is refused in microseconds;
//  - checkElevationGrids(): a grid's heights must cover xDimension x zDimension;
//  - flattenOverSharedNormals(): Coin's normal generator is quadratic in the faces
//    around one vertex (100,000 triangles on 3 vertices took 46 s); face sets with
//    vertices shared that widely get face normals of ours instead.
#include <set>
#include <string>

class SoNode;

namespace tourgen {

/// Upper bound on the triangles the walk produces [count] (double: a DEF/USE bomb's
/// count does not fit 64 bits). Switch and LOD count all their children.
double estimateTriangles(SoNode* root);

/// The limits estimateTriangles() is held to (tours/README.md "Limits"): beyond
/// kDefUseBombTriangles, at most kMaxTrianglesPerTextByte triangles per byte of the files
/// read (the 1M-triangle benchmark scene has 5.6, an instanced factory a few dozen); and
/// kBytesPerTriangle of memory each (the Scene's arrays, the layout's and the renderer's
/// copies) within the memory budget.
constexpr double kDefUseBombTriangles = 2e6;
constexpr double kMaxTrianglesPerTextByte = 1000;
constexpr double kBytesPerTriangle = 250;

/// The limits on the nodes a file's PROTO instances expand to, counted from its text
/// before parsing (vrml_cycles.h, protoExpansionNodes): beyond kProtoBombNodes, at most
/// kMaxProtoNodesPerTextByte nodes per byte of the file (an instance line of 30 bytes
/// that places a machine of 200 nodes makes 7); and kBytesPerCoinNode of Coin's memory each
/// (measured: 10^5 instanced Spheres in 1.1e5 nodes took 125 MB) within the memory budget.
constexpr double kProtoBombNodes = 1e5;
constexpr double kMaxProtoNodesPerTextByte = 100;
constexpr double kBytesPerCoinNode = 1000;

/// The first ElevationGrid with fewer heights than xDimension x zDimension (or a
/// dimension beyond 2^20), described for an error ("the 2nd ElevationGrid (DEF Hill) has
/// 4 heights, needs 20000 x 20000 = 400000000"); empty when all are fine. `index_out`:
/// which one (0-based), to find its line.
std::string checkElevationGrids(SoNode* root, int& index_out);

/// Text shapes (VRML97 Text, Inventor Text2, Text3, AsciiText: every shape with an
/// MFString field `string`) hold at most kMaxTextCharacters characters in all their
/// strings: Coin lays a 2 MB string out for minutes (a factory's labels have tens).
/// Returns the first one beyond, described for an error ("Text holds a string of 2000000
/// characters ..."), empty when all are within; `type_out` is its node type as the file
/// writes it ("Text") and `index_out` which of that type (0-based), to find its line.
constexpr double kMaxTextCharacters = 10000;
std::string checkTextLengths(SoNode* root, std::string& type_out, int& index_out);

/// Vertices shared by more than kWideVertexFaces faces make Coin's smooth-normal
/// generator quadratic. Every IndexedFaceSet without normals whose such vertices add up
/// to more than kWideSharingWork (sum of their face counts squared) gets per-face normals
/// computed here (what creaseAngle 0, VRML97's default, gives; faceted where it asked for
/// smoothing). Returns the number of face sets changed, and the biggest fan in `widest`;
/// the changed nodes go into `changed` (they keep their one-sidedness: vrml_scene_walk.cpp).
constexpr int kWideVertexFaces = 64;
constexpr double kWideSharingWork = 1e7;
int flattenOverSharedNormals(SoNode* root, std::set<const SoNode*>& changed, long& widest);

}  // namespace tourgen

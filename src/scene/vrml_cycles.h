#pragma once
// Internal: a VRML file's text checked before Coin parses it, for what would overflow its
// stack, loop or exhaust memory: deep nesting, a USE in its own DEF, PROTO cycles and bombs.
#include <map>
#include <string>
#include <vector>

#include "references.h"

namespace tourgen {

/// VRML text with its comments and strings blanked to spaces (newlines kept, so lines
/// still count): what the checks here scan.
std::string withoutCommentsAndStrings(std::string t);

/// The line where the nesting of { } and [ ] in blanked VRML text first goes beyond
/// `limit` (0 when it does not). Coin's parser recurses once per level: 10,000 nested
/// Transforms overflow its stack, so deeper files are refused before it sees them (real
/// models stay far below: the demo factory nests 20 deep, the external models of ../shared
/// at most 13).
constexpr int kMaxVrmlNesting = 2000;
int lineBeyondNesting(const std::string& t, int limit);

/// A node that contains a USE of itself (DEF A Group { children USE A }) makes the scene
/// graph a cycle, and Coin's traversal never ends. Returns the name and sets the line of
/// the first such USE, "" when there is none. `t` is blanked text
/// (withoutCommentsAndStrings); a name is any run of characters other than blanks, commas
/// and brackets, as VRML97's names are.
///
/// A USE that is the value of a Script's own SFNode or MFNode field (`field SFNode me USE
/// Me`, or an element of such a field's [ list ]) is a reference the script may follow,
/// not a child: no cycle of the scene (VRML97's createVrmlFromURL idiom names the Script
/// itself so). When it names a node still open, it goes into `back_references` instead
/// (when given; without it such a USE counts as a cycle): Coin would hold it as a cycle
/// of references, which its reference counts never free and a walk of node fields
/// never leaves, so the caller breaks it before parsing.
struct ScriptBackReference {
  std::size_t begin = 0, end = 0;  ///< the bytes of "USE name" in the text
  bool in_list = false;            ///< an element of an MFNode [ list ] (else an SFNode's value)
};
std::string useInsideItsOwnDef(const std::string& t, int& line_out,
                               std::vector<ScriptBackReference>* back_references = nullptr);

/// The PROTOs of a file as its text declares them (`t` blanked: withoutCommentsAndStrings):
/// for each, the node types its interface defaults and body instantiate, how often, and
/// its line; and the node types instantiated outside every PROTO. PROTO scopes are not
/// modelled (a name means the file's PROTO of that name; a PROTO nested in another counts
/// in both, which only overestimates).
struct ProtoUses {
  std::map<std::string, std::map<std::string, double>> uses;  ///< PROTO -> node type -> instances
  std::map<std::string, int> declared_at;                     ///< PROTO -> line
  std::map<std::string, double> top;                          ///< node type -> instances outside PROTOs
};
ProtoUses protoUses(const std::string& t);

/// A PROTO whose body instantiates itself, directly or through other PROTOs of the file,
/// makes Coin recurse until it crashes. Returns the cycle as text ("A -> B -> A") and the
/// line of its first PROTO, "" when there is none.
std::string protoCycle(const ProtoUses& p, int& line_out);

/// The nodes Coin creates for the file's PROTO instances when it parses it [count]:
/// each instance copies its PROTO's body, and a body's instances of other PROTOs copy
/// theirs (nested PROTOs multiply: 10 instances a level over 9 levels are 10^9 nodes from
/// 400 bytes). Counted from the text, before parsing. `p` has no cycle (protoCycle()).
/// `largest`/`largest_nodes` name the PROTO whose one instance expands most.
double protoExpansionNodes(const ProtoUses& p, const std::map<std::string, double>& external, std::string& largest,
                           double& largest_nodes);

/// The nodes one instance of each EXTERNPROTO of the file `bytes` (at `path`) creates,
/// counted from the text of the file its first usable URL names (as protoExpansionNodes()
/// counts a PROTO of the file itself), so that nested PROTOs in another file multiply in
/// the estimate too. A URL outside the asset root, not a regular file or unreadable counts
/// nothing here (the reader skips or refuses it). EXTERNPROTOs of that file count as plain
/// nodes (one level of files is followed).
std::map<std::string, double> externProtoNodes(const std::string& bytes, const std::string& path, const AssetRoot& root);

}  // namespace tourgen

// Index checks for VRML97 indexed geometry (VRML97 spec §6.23 IndexedFaceSet,
// §6.24 IndexedLineSet: which index list applies per vertex or per face).
#include "vrml_validate.h"
#include "vrml_walk.h"

#include <Inventor/VRMLnodes/SoVRMLColor.h>
#include <Inventor/VRMLnodes/SoVRMLCoordinate.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedFaceSet.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedLine.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedLineSet.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedShape.h>
#include <Inventor/VRMLnodes/SoVRMLNormal.h>
#include <Inventor/VRMLnodes/SoVRMLTextureCoordinate.h>
#include <Inventor/fields/SoMFNode.h>
#include <Inventor/fields/SoSFNode.h>
#include <Inventor/lists/SoFieldList.h>
#include <Inventor/misc/SoChildList.h>
#include <Inventor/nodes/SoNode.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <string_view>
#include <set>
#include <vector>

namespace tourgen {
namespace {

/// The index fields whose values checkIndexText() reads.
bool isIndexField(std::string_view w) {
  return w == "coordIndex" || w == "normalIndex" || w == "colorIndex" || w == "texCoordIndex";
}

/// Every value of every index list in blanked VRML text, in order:
/// visit(list, field, node_type, position, word, line) with `list` counting the lists from
/// 0 and `node_type` the word before the innermost open '{' (the node the field is of);
/// then ended(list, field, node_type, line) at each list's end. A field followed by IS
/// (a PROTO's) or by nothing that is a value has no list.
template <class Visit, class Ended>
void forEachIndexValue(std::string_view t, Visit&& visit, Ended&& ended) {
  auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) || c == ','; };
  auto delimiter = [&](char c) { return blank(c) || c == '{' || c == '}' || c == '[' || c == ']'; };
  std::vector<std::string_view> types;  // the node of each open '{'
  std::string_view previous;
  int line = 1, lists = 0;
  std::size_t i = 0;
  auto skipBlanks = [&]() {
    while (i < t.size() && blank(t[i])) {
      if (t[i] == '\n') ++line;
      ++i;
    }
  };
  auto word = [&]() {
    const std::size_t from = i;
    while (i < t.size() && !delimiter(t[i])) ++i;
    return t.substr(from, i - from);
  };
  while (i < t.size()) {
    const char c = t[i];
    if (blank(c)) {
      skipBlanks();
      continue;
    }
    if (c == '{') types.push_back(previous), previous = {}, ++i;
    else if (c == '}') {
      if (!types.empty()) types.pop_back();
      previous = {}, ++i;
    } else if (c == '[' || c == ']') previous = {}, ++i;
    else {
      const std::string_view w = word();
      previous = w;
      if (!isIndexField(w)) continue;
      const std::string_view type = types.empty() ? std::string_view() : types.back();
      skipBlanks();
      if (i >= t.size()) break;
      const int list = lists;
      if (t[i] == '[') {
        ++i, ++lists;
        for (int k = 0;; ++k) {
          skipBlanks();
          if (i >= t.size() || t[i] == ']' || t[i] == '[' || t[i] == '{' || t[i] == '}') break;
          visit(list, w, type, k, word(), line);
        }
        ended(list, w, type, line);
        if (i < t.size() && t[i] == ']') ++i;
      } else if (!delimiter(t[i])) {
        const std::size_t at = i;
        const int at_line = line;
        const std::string_view v = word();
        const char first = v.empty() ? 0 : v[0];
        if (std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+') {
          ++lists;
          visit(list, w, type, 0, v, at_line);
          ended(list, w, type, at_line);
        } else {
          i = at;  // IS, or the next field's name: not a value
        }
      }
      previous = {};
    }
  }
}

/// `w` as an SFInt32 written in VRML97 (decimal or 0x hexadecimal, an optional sign):
/// false when it is none, or beyond 32 bits.
bool indexValue(std::string_view w, long long& out) {
  std::size_t k = 0;
  bool negative = false;
  if (k < w.size() && (w[k] == '-' || w[k] == '+')) negative = w[k++] == '-';
  int base = 10;
  if (k + 1 < w.size() && w[k] == '0' && (w[k + 1] == 'x' || w[k + 1] == 'X')) base = 16, k += 2;
  if (k >= w.size()) return false;
  long long v = 0;
  for (; k < w.size(); ++k) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(w[k])));
    const int d = c >= '0' && c <= '9' ? c - '0' : base == 16 && c >= 'a' && c <= 'f' ? 10 + c - 'a' : -1;
    if (d < 0) return false;
    v = v * base + d;
    if (v > (1LL << 31)) return false;  // beyond any 32-bit value: stop before it could overflow
  }
  out = negative ? -v : v;
  return out >= INT32_MIN && out <= INT32_MAX;
}

/// The line that writes entry `position` = `value` of a `field` list in blanked text (the
/// first such list); 0 when none does (a PROTO's default, an Inline's file).
int lineOfIndexEntry(const std::string& blanked, const std::string& field, int position, long long value) {
  int found = 0;
  forEachIndexValue(
      blanked,
      [&](int, std::string_view f, std::string_view, int k, std::string_view w, int line) {
        long long v = 0;
        if (!found && k == position && f == field && indexValue(w, v) && v == value) found = line;
      },
      [](int, std::string_view, std::string_view, int) {});
  return found;
}

struct Found {
  SoNode* shape;      // an SoVRMLIndexedShape (face set) or SoVRMLIndexedLine (line set)
  std::string owner;  // nearest DEF name above it (or its own)
};

/// Count of the array a vertex-attribute node holds; -1 when the node is absent.
int arraySize(const SoNode* n) {
  if (!n) return -1;
  if (n->isOfType(SoVRMLCoordinate::getClassTypeId())) return static_cast<const SoVRMLCoordinate*>(n)->point.getNum();
  if (n->isOfType(SoVRMLNormal::getClassTypeId())) return static_cast<const SoVRMLNormal*>(n)->vector.getNum();
  if (n->isOfType(SoVRMLColor::getClassTypeId())) return static_cast<const SoVRMLColor*>(n)->color.getNum();
  if (n->isOfType(SoVRMLTextureCoordinate::getClassTypeId()))
    return static_cast<const SoVRMLTextureCoordinate*>(n)->point.getNum();
  return 0;  // a node of the wrong kind holds nothing usable
}

struct Problem {
  std::string what;
  std::string list;  ///< the index list holding the bad entry ("coordIndex"), when one does
  int position = -1;
  long long value = 0;
};

/// First index of `indices` (skipping the -1 separators) outside [0, size), as text.
bool checkIndices(const SoMFInt32& indices, const char* list, int size, const char* array, Problem& p) {
  for (int i = 0; i < indices.getNum(); ++i) {
    const int32_t v = indices[i];
    if (v == -1) continue;
    if (v < -1 || v >= size) {
      p.what = std::string(list) + "[" + std::to_string(i) + "] = " + std::to_string(v) +
               " is out of range (its " + array + " has " + std::to_string(size) + " entries)";
      p.list = list, p.position = i, p.value = v;
      return false;
    }
  }
  return true;
}

int faceCount(const SoMFInt32& coord_index) {
  int faces = 0;
  bool open = false;
  for (int i = 0; i < coord_index.getNum(); ++i) {
    if (coord_index[i] == -1) {
      faces += open;
      open = false;
    } else {
      open = true;
    }
  }
  return faces + open;
}

/// One attribute (normal, color): per vertex through its index list or coordIndex; per
/// face through its index list or the face number.
bool checkAttribute(const SoMFInt32& coord_index, const SoNode* node, bool per_vertex,
                    const SoMFInt32& index, const char* index_name, const char* array, Problem& p) {
  const int n = arraySize(node);
  if (n < 0) return true;
  const int faces = faceCount(coord_index);
  if (per_vertex) {
    if (index.getNum() == 0) return checkIndices(coord_index, "coordIndex", n, array, p);
    // Per vertex, the index list follows coordIndex entry for entry (Coin reads it so, past
    // a shorter list's end: found by fuzz_load_vrml).
    if (index.getNum() < coord_index.getNum()) {
      p.what = std::string(index_name) + " has " + std::to_string(index.getNum()) + " entries but coordIndex has " +
               std::to_string(coord_index.getNum()) + " (per vertex, one for each)";
      return false;
    }
    return checkIndices(index, index_name, n, array, p);
  }
  if (index.getNum() > 0) {
    if (index.getNum() < faces) {
      p.what = std::string(index_name) + " has " + std::to_string(index.getNum()) + " entries for " +
               std::to_string(faces) + " faces (per face, one for each)";
      return false;
    }
    return checkIndices(index, index_name, n, array, p);
  }
  if (faces > n) {
    p.what = std::string("there are ") + std::to_string(faces) + " faces but its " + array + " has only " +
             std::to_string(n) + " entries (one per face)";
    return false;
  }
  return true;
}

/// A face or line set's coordinates: present when there are indices, every index inside.
bool checkCoordinates(const SoMFInt32& coord_index, const SoNode* coord, Problem& p) {
  if (coord_index.getNum() > 0 && (!coord || !coord->isOfType(SoVRMLCoordinate::getClassTypeId()))) {
    p.what = "has a coordIndex but no Coordinate node (coord)";
    return false;
  }
  return coord_index.getNum() == 0 || checkIndices(coord_index, "coordIndex", arraySize(coord), "Coordinate", p);
}

bool checkShape(const SoVRMLIndexedShape* s, Problem& p) {
  if (!checkCoordinates(s->coordIndex, s->coord.getValue(), p)) return false;
  if (s->coordIndex.getNum() == 0) return true;
  const bool face_set = s->isOfType(SoVRMLIndexedFaceSet::getClassTypeId());
  if (face_set) {
    const auto* fs = static_cast<const SoVRMLIndexedFaceSet*>(s);
    if (!checkAttribute(s->coordIndex, s->normal.getValue(), s->normalPerVertex.getValue(), fs->normalIndex,
                        "normalIndex", "Normal", p))
      return false;
    const SoNode* tex = s->texCoord.getValue();
    if (tex && !checkAttribute(s->coordIndex, tex, true, fs->texCoordIndex, "texCoordIndex", "TextureCoordinate", p))
      return false;
  }
  return checkAttribute(s->coordIndex, s->color.getValue(), s->colorPerVertex.getValue(), s->colorIndex, "colorIndex",
                        "Color", p);
}

/// An IndexedLineSet (Coin dereferenced its missing Coordinate: found by fuzz_load_x3d).
bool checkLines(const SoVRMLIndexedLine* s, Problem& p) {
  if (!checkCoordinates(s->coordIndex, s->coord.getValue(), p)) return false;
  return s->coordIndex.getNum() == 0 ||
         checkAttribute(s->coordIndex, s->color.getValue(), s->colorPerVertex.getValue(), s->colorIndex, "colorIndex",
                        "Color", p);
}

}  // namespace

bool checkIndexText(const std::string& path, const std::string& blanked, int& short_face_line, Diagnostics& diag) {
  short_face_line = 0;
  bool ok = true;
  int corners = 0;  // of the face being read in an IndexedFaceSet's coordIndex
  auto faceEnds = [&](int line) {
    if (corners < 3 && short_face_line == 0) short_face_line = line;
    corners = 0;
  };
  forEachIndexValue(
      blanked,
      [&](int, std::string_view field, std::string_view type, int k, std::string_view w, int line) {
        if (!ok) return;
        long long v = 0;
        if (!indexValue(w, v)) {
          ok = false;
          diag.error(path, line, std::string(type.empty() ? "" : std::string(type) + " ") + std::string(field) +
                                     "[" + std::to_string(k) + "] = " + quoteUserText(std::string(w), 40) +
                                     " is not an index: indices are whole numbers from -1 to 2147483647 (a larger "
                                     "one would be cut to its low 32 bits); fix the index");
          return;
        }
        if (field != "coordIndex" || type != "IndexedFaceSet") return;
        if (k == 0) corners = 0;
        if (v == -1) faceEnds(line);
        else ++corners;
      },
      [&](int, std::string_view field, std::string_view type, int line) {
        if (field == "coordIndex" && type == "IndexedFaceSet" && corners > 0) faceEnds(line);
        corners = 0;
      });
  return ok;
}

namespace {

bool imageBlank(char c) { return std::isspace(static_cast<unsigned char>(c)) || c == ','; }
bool imageDelimiter(char c) { return imageBlank(c) || c == '{' || c == '}' || c == '[' || c == ']'; }

/// The SFImage fields of the PROTOs and EXTERNPROTOs `blanked` declares, as "Proto.field",
/// and the names of those PROTOs (`protos`): an instance's value of such a field is an image.
std::set<std::string> protoImageFields(std::string_view t, std::set<std::string>& protos) {
  std::set<std::string> fields;
  std::string_view name, previous;
  bool named = false;  // the word after PROTO/EXTERNPROTO is its name
  int depth = 0;       // of brackets inside the interface of `name` (0: outside)
  for (std::size_t i = 0; i < t.size();) {
    const char c = t[i];
    if (imageDelimiter(c)) {
      if (c == '[' && (depth > 0 || !name.empty())) ++depth;
      if (c == ']' && depth > 0 && --depth == 0) name = {};
      if (c == '{' && depth == 0) name = {};  // a PROTO body: its interface is over
      if (!imageBlank(c)) previous = {};
      ++i;
      continue;
    }
    const std::size_t from = i;
    while (i < t.size() && !imageDelimiter(t[i])) ++i;
    const std::string_view w = t.substr(from, i - from);
    if (named) name = w, protos.insert(std::string(w)), named = false;
    else if (w == "PROTO" || w == "EXTERNPROTO") named = depth == 0;
    else if (depth > 0 && previous == "SFImage") fields.insert(std::string(name) + "." + std::string(w));
    previous = w;
  }
  return fields;
}

/// The word of `length` characters at `at` made "0", blanks after it, in place (the text
/// keeps its length and lines, and views of it stay valid).
void zeroWord(std::string& text, std::size_t at, std::size_t length) {
  for (std::size_t k = 0; k < length; ++k) text[at + k] = k == 0 ? '0' : ' ';
}

}  // namespace

bool checkImageText(const std::string& path, std::string& bytes, std::string& blanked, Diagnostics& diag) {
  if (blanked.find("image") == std::string::npos && blanked.find("SFImage") == std::string::npos) return true;
  std::set<std::string> protos;
  const std::set<std::string> proto_images = protoImageFields(blanked, protos);
  const std::string_view t = blanked;
  std::string_view previous;       // the word before, for "SFImage name" and "Type {"
  std::vector<std::string> nodes;  // the node types of the braces around (PROTO bodies: "")
  int line = 1;
  std::size_t i = 0;
  auto skipBlanks = [&]() {
    while (i < t.size() && imageBlank(t[i])) line += t[i++] == '\n';
  };
  auto word = [&]() {
    const std::size_t from = i;
    while (i < t.size() && !imageDelimiter(t[i])) ++i;
    return t.substr(from, i - from);
  };
  while (i < t.size()) {
    if (imageDelimiter(t[i])) {
      if (t[i] == '{') nodes.emplace_back(previous);
      if (t[i] == '}' && !nodes.empty()) nodes.pop_back();
      if (!imageBlank(t[i])) previous = {};
      line += t[i++] == '\n';
      continue;
    }
    const std::string_view w = word();
    // An image: an SFImage declared with its value (a PROTO's, a Script's), an instance's
    // SFImage field, or the `image` of a built-in node (every such field is an SFImage).
    const std::string node = nodes.empty() ? std::string() : nodes.back();
    // A field declared with another type (SFVec3f image 0 0 1) is none.
    const bool declared = previous.size() > 2 && (previous.substr(0, 2) == "SF" || previous.substr(0, 2) == "MF");
    const bool image = declared ? previous == "SFImage"
                                : proto_images.count(node + "." + std::string(w)) > 0 ||
                                      (w == "image" && protos.count(node) == 0);
    previous = w;
    if (!image) continue;
    const int at_line = line;
    const std::size_t after_name = i;
    long long size[3] = {0, 0, 0};
    std::size_t at[3] = {0, 0, 0}, length[3] = {0, 0, 0};
    bool header = true;
    for (int k = 0; k < 3 && header; ++k) {
      skipBlanks();
      at[k] = i;
      header = i < t.size() && !imageDelimiter(t[i]) && indexValue(word(), size[k]) && size[k] >= 0;
      length[k] = i - at[k];
    }
    if (!header) {  // IS, another field, a bad value (Coin says so): not an image size here
      i = after_name, line = at_line;
      continue;
    }
    const std::string written =
        std::string(w) + " " + std::to_string(size[0]) + " " + std::to_string(size[1]) + " " + std::to_string(size[2]);
    if (size[2] > 4 || (size[2] == 0 && size[0] > 0 && size[1] > 0)) {
      diag.error(path, at_line,
                 written + ": " + (size[2] > 4 ? "an image has 0 to 4 components" : "an image with pixels has 1 to 4 "
                                                                                    "components") +
                     " (1 grey, 2 grey and alpha, 3 RGB, 4 RGBA; 0 only in the empty image 0 0 0); fix the third "
                     "number");
      return false;
    }
    if ((size[0] == 0 || size[1] == 0) && (size[0] | size[1] | size[2]) != 0) {
      // No pixels whatever its other numbers (Castle writes the empty image 0 0 1): the
      // empty image, which is the only one Coin reads without pixels.
      for (int k = 0; k < 3; ++k) zeroWord(bytes, at[k], length[k]), zeroWord(blanked, at[k], length[k]);
      previous = {};
      continue;
    }
    const double pixels = static_cast<double>(size[0]) * static_cast<double>(size[1]);
    const double room = static_cast<double>(t.size() - i + 1) / 2;  // a number and a separator each
    if (pixels > room) {
      char n[32], r[32];
      std::snprintf(n, sizeof n, "%.0f", pixels);
      std::snprintf(r, sizeof r, "%.0f", std::floor(room));
      diag.error(path, at_line,
                 written + " says " + n + " pixels (width x height), one number each, but the rest of the file has "
                     "room for at most " + r + ": refused before the image is allocated; fix its width and height");
      return false;
    }
    previous = {};
  }
  return true;
}

namespace {

/// Removes the runs (faces, polylines) of `coord_index` with fewer than `min_corners`
/// indices, and their entries in `per_vertex` (lists that follow coordIndex entry for
/// entry) and `per_run` (one entry per non-empty run, or none: then the run's own number
/// indexes its values, so an index list of the kept runs' numbers is made when `values` is
/// there). Returns the runs removed (an empty run between two -1 counts: Coin reads it).
long dropShortRuns(SoMFInt32& coord_index, int min_corners, const std::vector<SoMFInt32*>& per_vertex,
                   const std::vector<std::pair<SoMFInt32*, const SoNode*>>& per_run) {
  const int n = coord_index.getNum();
  const int32_t* ci = coord_index.getValues(0);
  // The runs [begin, end) of coordIndex; `number` counts the non-empty ones, as per-face
  // attributes count them (faceCount()).
  struct Run {
    int begin, end, number;
  };
  std::vector<Run> kept;
  long dropped = 0;
  int number = 0;
  for (int b = 0; b <= n;) {
    int e = b;
    while (e < n && ci[e] != -1) ++e;
    if (e < n || e > b) {  // a run closed by -1, or the last one when not empty
      if (e - b >= min_corners) kept.push_back({b, e, number});
      else ++dropped;
      if (e > b) ++number;
    }
    b = e + 1;
  }
  if (dropped == 0) return 0;
  const int runs = number;
  auto set = [](SoMFInt32& f, const std::vector<int32_t>& v) {
    f.setValues(0, static_cast<int>(v.size()), v.data());
    f.setNum(static_cast<int>(v.size()));
  };
  for (SoMFInt32* index : per_vertex) {
    if (index->getNum() < n) continue;  // empty (coordIndex serves), or refused by validateVrmlGeometry()
    std::vector<int32_t> out;
    for (const Run& r : kept) {
      for (int k = r.begin; k < r.end; ++k) out.push_back((*index)[k]);
      out.push_back(-1);
    }
    set(*index, out);
  }
  for (const auto& [index, values] : per_run) {
    std::vector<int32_t> out;
    if (index->getNum() >= runs) {
      for (const Run& r : kept) out.push_back((*index)[r.number]);
    } else if (index->getNum() == 0 && values) {
      for (const Run& r : kept) out.push_back(r.number);  // the run's own entry, by its number
    } else {
      continue;
    }
    set(*index, out);
  }
  std::vector<int32_t> out;
  for (const Run& r : kept) {
    out.insert(out.end(), ci + r.begin, ci + r.end);
    out.push_back(-1);
  }
  set(coord_index, out);
  return dropped;
}

/// Every node of type T in the graph below root, each once (DEF/USE shares are one node).
template <class T>
std::vector<T*> nodesOfType(SoNode* root) {
  std::set<SoNode*> visited;
  std::vector<T*> out;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string&) {
    if (n->isOfType(T::getClassTypeId())) out.push_back(static_cast<T*>(n));
  });
  return out;
}

}  // namespace

long dropShortFaces(SoNode* root, long& sets_out) {
  long dropped = 0;
  sets_out = 0;
  for (SoVRMLIndexedFaceSet* fs : nodesOfType<SoVRMLIndexedFaceSet>(root)) {
    std::vector<SoMFInt32*> per_vertex{&fs->texCoordIndex};
    std::vector<std::pair<SoMFInt32*, const SoNode*>> per_face;
    if (fs->normalPerVertex.getValue()) per_vertex.push_back(&fs->normalIndex);
    else per_face.push_back({&fs->normalIndex, fs->normal.getValue()});
    if (fs->colorPerVertex.getValue()) per_vertex.push_back(&fs->colorIndex);
    else per_face.push_back({&fs->colorIndex, fs->color.getValue()});
    if (const long d = dropShortRuns(fs->coordIndex, 3, per_vertex, per_face)) dropped += d, ++sets_out;
  }
  return dropped;
}

long dropShortPolylines(SoNode* root, long& sets_out) {
  long dropped = 0;
  sets_out = 0;
  for (SoVRMLIndexedLineSet* ls : nodesOfType<SoVRMLIndexedLineSet>(root)) {
    std::vector<SoMFInt32*> per_vertex;
    std::vector<std::pair<SoMFInt32*, const SoNode*>> per_line;
    if (ls->colorPerVertex.getValue()) per_vertex.push_back(&ls->colorIndex);
    else per_line.push_back({&ls->colorIndex, ls->color.getValue()});
    if (const long d = dropShortRuns(ls->coordIndex, 2, per_vertex, per_line)) dropped += d, ++sets_out;
  }
  return dropped;
}

bool validateVrmlGeometry(SoNode* root, const std::string& path, const std::string& blanked,
                          Diagnostics& diag) {
  std::set<SoNode*> visited;
  std::vector<Found> shapes;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string& owner) {
    if (n->isOfType(SoVRMLIndexedShape::getClassTypeId()) || n->isOfType(SoVRMLIndexedLine::getClassTypeId()))
      shapes.push_back({n, owner});
  });
  for (const Found& f : shapes) {
    Problem p;
    const bool ok = f.shape->isOfType(SoVRMLIndexedShape::getClassTypeId())
                        ? checkShape(static_cast<const SoVRMLIndexedShape*>(f.shape), p)
                        : checkLines(static_cast<const SoVRMLIndexedLine*>(f.shape), p);
    if (ok) continue;
    std::string type = f.shape->getTypeId().getName().getString();
    if (type.rfind("VRML", 0) == 0) type.erase(0, 4);
    int line = p.list.empty() ? 0 : lineOfIndexEntry(blanked, p.list, p.position, p.value);
    if (line == 0 && !f.owner.empty()) {
      const std::size_t at = blanked.find("DEF " + f.owner);
      if (at != std::string::npos) line = 1 + static_cast<int>(std::count(blanked.begin(), blanked.begin() + at, '\n'));
    }
    diag.error(path, line, type + (f.owner.empty() ? std::string() : " in " + quoteUserText(f.owner)) + ": " +
                               p.what + "; fix the indices or the arrays");
    return false;
  }
  return true;
}

}  // namespace tourgen

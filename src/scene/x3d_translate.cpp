// X3D XML -> VRML97 text (x3d_translate.h), with the tables of x3d_tables.h.
#include "x3d_translate.h"

#include <pugixml.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <utility>

#include <filesystem>
#include <optional>

#include "loaders.h"
#include "references.h"
#include "vrml_tokens.h"
#include "x3d_geometry2d.h"
#include "x3d_tables.h"

namespace tourgen {
namespace {

using x3d::FieldType;
using x3d::NodeKind;

std::string vrmlQuoted(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string trimmed(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

/// The whole numbers of an X3D list attribute; false when one is not a number.
bool integers(const std::string& text, std::vector<long long>& out) {
  out.clear();
  const char* p = text.c_str();
  while (*p) {
    while (*p && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
    if (!*p) break;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(p, &end, 10);
    if (end == p || (*end && !std::isspace(static_cast<unsigned char>(*end)) && *end != ',')) return false;
    if (errno == ERANGE || v < INT32_MIN || v > INT32_MAX) return false;  // not an index (Coin keeps 32 bits)
    out.push_back(v);
    p = end;
  }
  return true;
}

/// How many numbers an X3D list attribute holds (a Coordinate's point: three per point).
std::size_t numberCount(const std::string& text) {
  std::size_t n = 0;
  bool in = false;
  for (char c : text) {
    const bool sep = std::isspace(static_cast<unsigned char>(c)) || c == ',';
    if (!sep && !in) ++n;
    in = !sep;
  }
  return n;
}

bool isComposedGeometry(const std::string& name) {
  return name == "IndexedTriangleSet" || name == "TriangleSet" || name == "IndexedQuadSet" || name == "QuadSet" ||
         name == "IndexedTriangleStripSet" || name == "IndexedTriangleFanSet" || name == "TriangleStripSet" ||
         name == "TriangleFanSet";
}

/// The largest external prototype file read for its first node (a bounded read: the
/// file is read again, whole, by the VRML97 reader when its instances are drawn).
constexpr std::uintmax_t kMaxExternProtoBytes = 64u << 20;

/// Skips a balanced [ ... ] or { ... } whose opening token was just read.
void skipBalanced(vrml_text::Lexer& lex, vrml_text::Token::Kind open, vrml_text::Token::Kind close) {
  for (int depth = 1; depth > 0;) {
    const vrml_text::Token t = lex.next();
    if (t.kind == vrml_text::Token::End || t.kind == vrml_text::Token::Bad) return;
    if (t.kind == open) ++depth;
    else if (t.kind == close) --depth;
  }
}

/// The type of the first node of PROTO `wanted` (the file's first PROTO when empty) in
/// VRML97 or classic X3D text, nested PROTO statements passed over; empty when not found.
std::string textBodyFirstType(const std::string& text, const std::string& wanted) {
  using vrml_text::Token;
  vrml_text::Lexer lex(text);
  for (Token t = lex.next(); t.kind != Token::End && t.kind != Token::Bad; t = lex.next()) {
    if (t.kind != Token::Word || t.text != "PROTO") continue;
    const Token name = lex.next();
    if (name.kind != Token::Word || (!wanted.empty() && name.text != wanted)) continue;
    if (lex.next().kind != Token::LBracket) return "";
    skipBalanced(lex, Token::LBracket, Token::RBracket);
    if (lex.next().kind != Token::LBrace) return "";
    for (;;) {
      Token b = lex.next();
      if (b.kind != Token::Word) return "";
      if (b.text == "DEF") {
        lex.next();
        continue;
      }
      if (b.text != "PROTO" && b.text != "EXTERNPROTO") return b.text;
      lex.next();  // its name
      if (lex.next().kind != Token::LBracket) return "";
      skipBalanced(lex, Token::LBracket, Token::RBracket);
      const Token after = lex.next();
      if (after.kind == Token::LBrace) skipBalanced(lex, Token::LBrace, Token::RBrace);
      else if (after.kind == Token::LBracket) skipBalanced(lex, Token::LBracket, Token::RBracket);
    }
  }
  return "";
}

/// The default containerField of the instances of prototype `wanted` (the file's first when
/// empty) in `text`, a file of X3D XML, classic X3D or VRML97: that of its
/// body's first node, through instances of the file's other prototypes up to `hops`
/// times; empty when it cannot be told.
std::string bodyContainer(const std::string& text, std::string wanted, int hops) {
  const bool xml = looksLikeX3dXml(text);
  pugi::xml_document doc;
  if (xml && !doc.load_buffer(text.data(), text.size(), pugi::parse_default)) return "";
  for (; hops >= 0; --hops) {
    std::string type;
    if (xml) {
      const pugi::xml_node declared = doc.find_node([&](pugi::xml_node n) {
        return std::string_view(n.name()) == "ProtoDeclare" && (wanted.empty() || wanted == n.attribute("name").value());
      });
      for (pugi::xml_node c : declared.child("ProtoBody").children()) {
        const std::string_view cn = c.name();
        if (c.type() != pugi::node_element || cn == "ProtoDeclare" || cn == "ExternProtoDeclare") continue;
        if (cn == "ProtoInstance" && c.attribute("containerField")) return c.attribute("containerField").value();
        type = cn == "ProtoInstance" ? c.attribute("name").value() : std::string(cn);
        if (cn == "ProtoInstance") type = "#" + type;
        break;
      }
    } else {
      type = textBodyFirstType(text, wanted);
    }
    if (type.empty()) return "";
    if (type[0] == '#') type.erase(0, 1);  // another prototype's instance (XML)
    else if (x3d::nodeInfo(type).kind != NodeKind::Unknown) return std::string(x3d::nodeInfo(type).container);
    wanted = type;  // perhaps another prototype of the file
  }
  return "";
}

/// The default containerField of an ExternProtoDeclare's instances, read from the first of
/// its `urls` that names a readable file inside `root` (relative to `dir`); empty with
/// `why` when none does.
std::string externalContainer(const std::vector<std::string>& urls, const std::filesystem::path& dir,
                              const AssetRoot* root, std::string& why) {
  why = "none of its URLs names a file here";
  if (!root) {
    why = "its file is not read here";
    return "";
  }
  for (const std::string& url : urls) {
    const std::string local = localPathOfUrl(url, dir);
    if (local.empty() || !root->contains(local) || !notARegularFile(local).empty()) continue;
    std::error_code ec;
    if (std::filesystem::file_size(local, ec) > kMaxExternProtoBytes || ec) {
      why = "its file is over 64 MB or cannot be sized";
      continue;
    }
    std::string text, unread;
    if (!readFileMaybeGzip(local, text, unread)) {
      why = "its file cannot be read (" + unread + ")";
      continue;
    }
    const std::size_t hash = url.find('#');
    const std::string container = bodyContainer(text, hash == std::string::npos ? "" : url.substr(hash + 1), 8);
    if (!container.empty()) return container;
    why = "its file has no prototype of that name whose body starts with a node tourgen knows";
  }
  return "";
}

/// Collects the names of every ProtoDeclare and ExternProtoDeclare under a node.
struct ProtoNames : pugi::xml_tree_walker {
  std::set<std::string>& names;
  explicit ProtoNames(std::set<std::string>& to) : names(to) {}
  bool for_each(pugi::xml_node& n) override {
    const std::string_view name = n.name();
    if (name == "ProtoDeclare" || name == "ExternProtoDeclare") names.insert(n.attribute("name").value());
    return true;
  }
};

/// The DEFs of the nodes being written: a USE of the latest DEF of its name while that
/// node is still open is a cycle. A DEF on the list while this lives (none for "").
struct OpenDefs {
  std::vector<std::pair<std::string, long>> open;  // name, which DEF of it
  std::map<std::string, long> latest;              // name -> its latest DEF
  long serials = 0;
  bool isOpen(const std::string& name) const {
    auto it = latest.find(name);
    return it != latest.end() && std::find(open.begin(), open.end(), std::pair{name, it->second}) != open.end();
  }
};
struct OpenDef {
  OpenDefs& defs;
  const bool on;
  OpenDef(OpenDefs& d, const char* name) : defs(d), on(name && *name) {
    if (!on) return;
    defs.latest[name] = ++defs.serials;
    defs.open.push_back({name, defs.serials});
  }
  ~OpenDef() {
    if (on) defs.open.pop_back();
  }
  OpenDef(const OpenDef&) = delete;
  OpenDef& operator=(const OpenDef&) = delete;
};

struct Translator {
  const std::string& path;
  int max_depth;
  X3dTranslation& out;
  Diagnostics& diag;
  std::vector<std::size_t> newlines;  // offsets of '\n' in the X3D text
  std::set<std::string> defined;      // DEF names so far (X3D: a USE follows its DEF)
  std::set<std::string> skipped_defs; // of those, the ones on nodes left out
  OpenDefs open_defs;                 // the DEFs of the nodes being written (a USE of one is a cycle)
  std::map<std::string, std::size_t> points_of;  // DEF'd Coordinate -> its point count
  struct Proto {
    std::map<std::string, std::string> types;  // field -> VRML97 type
    std::set<std::string> dropped;             // fields of X3D types Coin cannot read: left out
    std::set<std::string> rgba;                // fields of X3D's RGBA types, written as RGB
    std::string container;                     // where an instance goes by default
    std::string vrml_name;                     // its PROTO's name in the VRML97 text
    std::vector<std::string> urls;             // an external one's, until its container is read
    std::string container_note;                // why an external one's container is not known
  };
  std::map<std::string, Proto> protos;           // declared so far (X3D: before their use)
  int line = 1;                       // the X3D line of what is being written
  bool failed = false;
  double length_unit = 1, angle_unit = 1;  // <unit> (X3D 3.3): metres, radians per file unit
  std::vector<Proto> bodies;                     // the prototypes whose bodies are being written
  std::set<std::string> written_proto_names;     // every PROTO name written so far
  std::set<std::string> declared_proto_names;    // every prototype name the file declares
  /// Where a PROTO declared inside a node goes: before the statement being written of the
  /// file's top or of the body being written (VRML97 has PROTOs only there).
  struct Scope {
    std::size_t text_mark = 0, line_mark = 0;  // the statement's start in out.vrml, out.x3d_line
    std::string text;                          // the PROTOs to put there
    std::vector<int> lines;
  };
  std::vector<Scope> scopes;  // the file's top, then the body being written
  /// The prototypes declared among a node's children: known until the node ends, when the
  /// ones of the same names outside come back.
  struct LocalProtos {
    std::map<std::string, Proto>& protos;
    std::map<std::string, std::optional<Proto>> hidden;  // name -> the one outside, if any
    void declaring(const std::string& n) {
      if (hidden.count(n)) return;
      auto it = protos.find(n);
      hidden[n] = it == protos.end() ? std::nullopt : std::optional<Proto>(it->second);
    }
    ~LocalProtos() {
      for (auto& [n, p] : hidden) {
        if (p) protos[n] = std::move(*p);
        else protos.erase(n);
      }
    }
  };
  const AssetRoot* asset_root;  // where an external prototype's file may lie (null: not read)

  /// The angles among the numbers of `raw` (all, or every fourth: a rotation's) in radians.
  std::string inRadians(const std::string& raw, bool every_fourth) const {
    if (angle_unit == 1) return raw;
    std::string o;
    std::size_t k = 0, i = 0;
    while (i < raw.size()) {
      if (std::isspace(static_cast<unsigned char>(raw[i])) || raw[i] == ',') {
        ++i;
        continue;
      }
      const std::size_t from = i;
      while (i < raw.size() && !std::isspace(static_cast<unsigned char>(raw[i])) && raw[i] != ',') ++i;
      std::string number = raw.substr(from, i - from);
      if (!every_fourth || k % 4 == 3) {
        char* end = nullptr;
        const double v = std::strtod(number.c_str(), &end);
        if (end && !*end) number = decimal(v * angle_unit);  // not a number: Coin's error at its line
      }
      o += (o.empty() ? "" : " ") + number;
      ++k;
    }
    return o;
  }
  static std::string decimal(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
  }
  /// "Transform { scale f f f children [": what puts a file's lengths (f = its unit) in metres.
  static std::string scaleOpen(double f) {
    const std::string v = decimal(f);
    return "Transform { scale " + v + " " + v + " " + v + " children [";
  }

  int lineOfOffset(std::ptrdiff_t offset) const {
    return 1 + static_cast<int>(std::upper_bound(newlines.begin(), newlines.end(), static_cast<std::size_t>(offset)) -
                                newlines.begin());
  }
  void emit(const std::string& text) {
    out.vrml += text;
    out.vrml += '\n';
    out.x3d_line.push_back(line);
  }
  bool fail(int at, const std::string& message) {
    if (!failed) diag.error(path, at, message);
    failed = true;
    return false;
  }

  /// One attribute as a VRML97 field value; false (and the error) when it cannot be.
  bool value(std::string_view x3d_node, std::string_view field, FieldType type, const std::string& raw,
             std::string& text) {
    const std::string v = trimmed(raw);
    auto boolean = [&](const std::string& token, std::string& to) {
      std::string t = token;
      for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (t == "true") to = "TRUE";
      else if (t == "false") to = "FALSE";
      else return false;
      return true;
    };
    switch (type) {
      case FieldType::SFString: text = vrmlQuoted(raw); return true;
      case FieldType::MFString:
        // X3D writes '"a" "b"' (VRML97's own syntax inside brackets); a bare word is one string.
        text = v.empty() ? "[ ]" : v[0] == '"' ? "[ " + v + " ]" : "[ " + vrmlQuoted(v) + " ]";
        return true;
      case FieldType::SFBool:
        if (boolean(v, text)) return true;
        return fail(line, "<" + std::string(x3d_node) + "> " + std::string(field) + "=\"" + v +
                              "\" is not true or false");
      case FieldType::MFBool: {
        std::istringstream in(v);
        text = "[";
        for (std::string t; in >> t;) {
          std::string b;
          if (!boolean(t, b))
            return fail(line, "<" + std::string(x3d_node) + "> " + std::string(field) + " holds \"" + t +
                                  "\", not true or false");
          text += " " + b;
        }
        text += " ]";
        return true;
      }
      case FieldType::MFOther: text = "[ " + v + " ]"; return true;
      case FieldType::SFOther: text = v; return true;
      default: return fail(line, "<" + std::string(x3d_node) + "> " + std::string(field) + " cannot be given as text");
    }
  }

  /// Every fourth number out: RGBA colours as VRML97's RGB.
  static std::string withoutAlpha(const std::string& v) {
    std::string o;
    std::string t;
    int k = 0;
    for (std::size_t i = 0; i <= v.size(); ++i) {
      const bool sep = i == v.size() || std::isspace(static_cast<unsigned char>(v[i])) || v[i] == ',';
      if (!sep) {
        t += v[i];
        continue;
      }
      if (t.empty()) continue;
      if (k++ % 4 != 3) o += (o.empty() ? "" : " ") + t;
      t.clear();
    }
    return o;
  }

  /// The points of the Coordinate (or CoordinateDouble) child of `e`; 0 when it has none,
  /// or USEs one this translation has not counted.
  std::size_t coordinatePoints(pugi::xml_node e) const {
    std::size_t points = 0;
    for (pugi::xml_node c : e.children()) {
      const std::string cn = c.name();
      if (cn != "Coordinate" && cn != "CoordinateDouble") continue;
      if (c.attribute("USE")) {
        auto it = points_of.find(c.attribute("USE").value());
        points = it == points_of.end() ? 0 : it->second;
      } else {
        points = numberCount(c.attribute("point").value()) / 3;
      }
    }
    return points;
  }

  /// The coordIndex of X3D's LineSet as an IndexedLineSet: one polyline per vertexCount
  /// value [Limit: each >= 2], over consecutive points of its Coordinate; false (and the
  /// error) when vertexCount is not whole numbers, holds one below 2, or asks for more
  /// points than the Coordinate has.
  bool lineSet(pugi::xml_node e) {
    std::vector<long long> counts;
    if (!integers(e.attribute("vertexCount").value(), counts))
      return fail(line, "<LineSet> vertexCount holds something that is not a whole number");
    const std::size_t points = coordinatePoints(e);
    std::size_t at = 0;
    std::string ci;
    for (long long n : counts) {
      if (n < 2 || static_cast<std::size_t>(n) > points - at)
        return fail(line, "<LineSet> vertexCount " + std::to_string(n) +
                              (n < 2 ? " is below 2 (a line needs two points)"
                                     : " needs more points than its Coordinate has left"));
      for (long long k = 0; k < n; ++k) ci += std::to_string(at + static_cast<std::size_t>(k)) + " ";
      ci += "-1 ";
      at += static_cast<std::size_t>(n);
    }
    emit("  coordIndex [ " + ci + "]");
    return true;
  }

  /// The coordIndex (and creaseAngle) of X3D's composed geometry as an IndexedFaceSet:
  /// triangles and quads from `index` or from consecutive points, strips and fans split
  /// into triangles (a strip's every other triangle turned, to keep its winding).
  /// Generated normals are smooth where normalPerVertex (the default) asks for them.
  bool composed(pugi::xml_node e, const std::string& name) {
    std::vector<long long> index, counts;
    const bool indexed = name.rfind("Indexed", 0) == 0;
    const char* count_field = name == "TriangleStripSet" ? "stripCount" : name == "TriangleFanSet" ? "fanCount" : nullptr;
    if (indexed && !integers(e.attribute("index").value(), index))
      return fail(line, "<" + name + "> index holds something that is not a whole number from -1 to 2147483647");
    if (count_field && !integers(e.attribute(count_field).value(), counts))
      return fail(line, "<" + name + "> " + count_field + " holds something that is not a whole number");
    if (!indexed) {  // the points of its Coordinate, in order
      const std::size_t points = coordinatePoints(e);
      for (std::size_t i = 0; i < points; ++i) index.push_back(static_cast<long long>(i));
    }
    std::vector<std::vector<long long>> runs;  // strips or fans
    if (name == "IndexedTriangleStripSet" || name == "IndexedTriangleFanSet") {
      runs.emplace_back();
      for (long long v : index) {
        if (v < 0) runs.emplace_back();
        else runs.back().push_back(v);
      }
    } else if (count_field) {
      std::size_t at = 0;
      for (long long n : counts) {
        if (n < 3 || static_cast<std::size_t>(n) > index.size() - at)
          return fail(line, "<" + name + "> " + count_field + " " + std::to_string(n) +
                                (n < 3 ? " is below 3" : " needs more points than its Coordinate has left"));
        runs.emplace_back(index.begin() + static_cast<std::ptrdiff_t>(at), index.begin() + static_cast<std::ptrdiff_t>(at + n));
        at += static_cast<std::size_t>(n);
      }
    }
    std::string ci;
    auto face = [&](std::initializer_list<long long> vs) {
      for (long long v : vs) ci += std::to_string(v) + " ";
      ci += "-1 ";
    };
    const bool quads = name == "IndexedQuadSet" || name == "QuadSet";
    const bool fans = name == "IndexedTriangleFanSet" || name == "TriangleFanSet";
    if (runs.empty()) {
      const std::size_t k = quads ? 4 : 3;
      for (std::size_t i = 0; i + k <= index.size(); i += k) {
        if (quads) face({index[i], index[i + 1], index[i + 2], index[i + 3]});
        else face({index[i], index[i + 1], index[i + 2]});
      }
    }
    for (const std::vector<long long>& r : runs)
      for (std::size_t k = 0; k + 2 < r.size(); ++k) {
        if (fans) face({r[0], r[k + 1], r[k + 2]});
        else if (k % 2 == 0) face({r[k], r[k + 1], r[k + 2]});
        else face({r[k + 1], r[k], r[k + 2]});
      }
    emit("  coordIndex [ " + ci + "]");
    colours_per_vertex = coloursPerVertex(e, name, index);
    const std::string npv = trimmed(e.attribute("normalPerVertex").value());
    if (npv != "false" && npv != "FALSE") emit("  creaseAngle 3.1416");
    return true;
  }

  // What the X3D 4.0 materials, Geometry2D and visible need (the methods below).
  std::set<pugi::xml_node> hoisted{};                        // material textures written as the Appearance's
  std::map<std::string, pugi::xml_node> material_texture{};  // DEF'd material -> its drawn texture (for a USE)
  bool appearance_textured = false;                          // the Appearance being written draws a texture
  std::set<std::string> hidden_defs{};                       // DEF names of nodes with visible FALSE
  std::unique_ptr<pugi::xml_document> scratch{};             // USE elements the translation makes (when needed)

  bool colours_per_vertex = false;  // composed geometry whose colorPerVertex FALSE is overridden

  /// X3D's composed geometry takes its colours per vertex whatever its colorPerVertex says
  /// (ISO/IEC 19775-1, the Rendering component's triangle and quad sets). True when `e`
  /// says FALSE and is to be written per vertex (colorPerVertex left out), said; a Color of
  /// fewer colours than the points `index` uses keeps its colours per face, as authored.
  bool coloursPerVertex(pugi::xml_node e, const std::string& name, const std::vector<long long>& index) {
    const std::string cpv = trimmed(e.attribute("colorPerVertex").value());
    if (cpv != "false" && cpv != "FALSE") return false;
    std::size_t colours = SIZE_MAX;  // a USE'd colour node: not counted here
    for (pugi::xml_node c : e.children()) {
      const std::string cn = c.name();
      if ((cn == "Color" || cn == "ColorRGBA") && !c.attribute("USE"))
        colours = numberCount(c.attribute("color").value()) / (cn == "Color" ? 3 : 4);
    }
    const long long points = index.empty() ? 0 : *std::max_element(index.begin(), index.end()) + 1;
    if (colours < static_cast<std::size_t>(points)) {
      out.notice("<" + name + "> colorPerVertex FALSE, which X3D ignores (its colours are per vertex), kept: its "
                 "colour node has fewer colours than points, so they are drawn one per face",
                 line);
      return false;
    }
    out.notice("<" + name + "> colorPerVertex FALSE is ignored: X3D's triangle and quad sets take their colours per vertex",
               line);
    return true;
  }

  /// A Geometry2D surface (x3d_geometry2d.h) of `e`; false when it is left out (said, or
  /// an error when a field is not a number).
  bool surface2DOf(pugi::xml_node e, const std::string& name, x3d::Surface2D& s) {
    std::string why;
    const auto field = [&](std::string_view f) { return std::string(e.attribute(std::string(f).c_str()).value()); };
    const x3d::Surface2DStatus status = x3d::surface2D(name, field, angle_unit, s, why);
    if (status == x3d::Surface2DStatus::NotANumber) return fail(line, why);
    if (status == x3d::Surface2DStatus::LeftOut) {
      out.notice("left out a Geometry2D node that has no surface: " + why, line);
      skipDefsOf(e);
      return false;
    }
    if (!why.empty()) out.notice(why, line);
    return true;
  }
  /// Surface `s` as the fields of an IndexedFaceSet: its points in z = 0, texture
  /// coordinates, faces and solid (X3D's default for Geometry2D: FALSE, two-sided).
  bool writeSurface2D(pugi::xml_node e, const std::string& name, const x3d::Surface2D& s) {
    std::string points, st, faces;
    for (std::size_t i = 0; i + 1 < s.xy.size(); i += 2) points += decimal(s.xy[i]) + " " + decimal(s.xy[i + 1]) + " 0 ";
    for (std::size_t i = 0; i + 1 < s.st.size(); i += 2) st += decimal(s.st[i]) + " " + decimal(s.st[i + 1]) + " ";
    for (std::size_t i = 0; i + 2 < s.triangles.size(); i += 3)
      faces += std::to_string(s.triangles[i]) + " " + std::to_string(s.triangles[i + 1]) + " " +
               std::to_string(s.triangles[i + 2]) + " -1 ";
    std::string solid = "FALSE";
    if (const pugi::xml_attribute a = e.attribute("solid"))
      if (!value(name, "solid", FieldType::SFBool, a.value(), solid)) return false;
    emit("  coord Coordinate { point [ " + points + "] }");
    emit("  texCoord TextureCoordinate { point [ " + st + "] }");
    emit("  coordIndex [ " + faces + "]");
    emit("  solid " + solid);
    return true;
  }

  static bool isX3dMaterial(const std::string& name) {
    return name == "Material" || name == "PhysicalMaterial" || name == "UnlitMaterial";
  }
  /// The field of an X3D 4.0 material whose texture the renderer draws (as the
  /// Appearance's texture): Material.diffuseTexture, PhysicalMaterial.baseTexture,
  /// UnlitMaterial.emissiveTexture.
  static std::string drawnTextureField(const std::string& material) {
    return material == "Material" ? "diffuseTexture" : material == "PhysicalMaterial" ? "baseTexture" : "emissiveTexture";
  }
  /// The texture material `m` draws (its element, or a USE of it), or none.
  pugi::xml_node drawnTexture(pugi::xml_node m) {
    const std::string name = m.name();
    if (const pugi::xml_attribute use = m.attribute("USE")) {
      auto it = material_texture.find(use.value());
      if (it == material_texture.end()) return {};
      const pugi::xml_attribute def = it->second.attribute("DEF");
      if (!def) return it->second;  // written once more
      if (!scratch) scratch = std::make_unique<pugi::xml_document>();
      pugi::xml_node u = scratch->append_child(it->second.name());
      u.append_attribute("USE") = def.value();
      return u;
    }
    if (!isX3dMaterial(name)) return {};
    pugi::xml_node texture;
    for (pugi::xml_node c : m.children())
      if (c.type() == pugi::node_element && drawnTextureField(name) == c.attribute("containerField").value()) texture = c;
    if (const pugi::xml_attribute def = m.attribute("DEF")) {
      if (texture) material_texture[def.value()] = texture;
      else material_texture.erase(def.value());
    }
    return texture;
  }
  /// X3D 4.0 keeps a material's textures inside it; VRML97 (and the renderer) has one
  /// texture, the Appearance's. An Appearance without a texture of its own takes its
  /// material's drawn texture (drawnTexture) as its texture. Sets appearance_textured.
  void hoistMaterialTexture(std::vector<std::pair<std::string, std::vector<pugi::xml_node>>>& fields) {
    auto field = [&](const char* f) {
      auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& x) { return x.first == f; });
      return it == fields.end() ? pugi::xml_node() : it->second.front();
    };
    const pugi::xml_node material = field("material");
    appearance_textured = field("texture") != pugi::xml_node();
    if (!material || appearance_textured) return;
    const pugi::xml_node texture = drawnTexture(material);
    if (!texture) return;
    hoisted.insert(texture);
    fields.push_back({"texture", {texture}});
    appearance_textured = true;
  }
  /// True when `c`, in field `container` of `material`, is one of an X3D 4.0 material's
  /// textures: not written there (VRML97's Material has none). The drawn one went to the
  /// Appearance (hoistMaterialTexture); any other is said, and its DEFs noted as skipped.
  bool materialTexture(const std::string& material, pugi::xml_node c, const std::string& container) {
    const std::string tail = "Texture";
    if (!isX3dMaterial(material) || container.size() <= tail.size() ||
        container.compare(container.size() - tail.size(), tail.size(), tail) != 0)
      return false;
    if (hoisted.count(c)) return true;
    skipDefsOf(c);
    out.notice("<" + material + "> " + container + " is not drawn: " +
                   (container == drawnTextureField(material)
                        ? std::string("the Appearance's own texture is drawn instead")
                        : "the renderer draws one texture, a material's diffuse (base) texture, and no " + container),
               lineOfOffset(c.offset_debug()));
    return true;
  }
  /// A field of an X3D material given as numbers: `defaults` when absent; false (and the error) when not numbers.
  bool materialNumbers(pugi::xml_node e, const char* field, std::vector<double> defaults, std::vector<double>& v) {
    const std::string text = e.attribute(field).value();
    v.clear();
    std::string blanks = text;
    std::replace(blanks.begin(), blanks.end(), ',', ' ');
    std::istringstream in(blanks);
    for (double x; in >> x;) v.push_back(x);
    if (!(in.eof() && (v.empty() || v.size() == defaults.size())))
      return fail(line, "<" + std::string(e.name()) + "> " + field + "=\"" + text + "\" is not " +
                            (defaults.size() == 1 ? "a number" : std::to_string(defaults.size()) + " numbers"));
    if (v.empty()) v = std::move(defaults);
    for (double& x : v) x = std::clamp(x, 0.0, 1.0);
    return true;
  }
  static std::string colour(const std::vector<double>& c) { return decimal(c[0]) + " " + decimal(c[1]) + " " + decimal(c[2]); }

  /// The VRML97 Material fields an X3D 4.0 PhysicalMaterial or UnlitMaterial implies beyond
  /// the ones written from its attributes (`given`: a VRML97 field written or connected).
  ///
  /// PhysicalMaterial (metallic m, roughness r, baseColor b; X3D defaults 1, 1, 1 1 1) under
  /// the renderer's Blinn-Phong lighting: diffuse = b (no environment to reflect, so a metal
  /// keeps its colour rather than going black); specular = F0 (1 - r), F0 = 0.04 (1 - m) + b m
  /// (glTF's reflectance at normal incidence), so a rough surface has no highlight;
  /// shininess = clamp((2 / a^2 - 2) / 128, 0, 1), a = r^2: the Blinn-Phong exponent that
  /// matches a GGX lobe of roughness a, over VRML97's 128.
  /// UnlitMaterial (emissiveColor e, default 1 1 1): black diffuse and specular, no ambient,
  /// glowing e; with a texture (the renderer textures only the diffuse colour) diffuse e, lit.
  bool materialFields(pugi::xml_node e, const std::string& name, const std::function<bool(std::string_view)>& given) {
    if (name == "PhysicalMaterial") {
      std::vector<double> base, metallic, roughness;
      if (!materialNumbers(e, "baseColor", {1, 1, 1}, base) || !materialNumbers(e, "metallic", {1}, metallic) ||
          !materialNumbers(e, "roughness", {1}, roughness))
        return false;
      if (!given("diffuseColor")) emit("  diffuseColor " + colour(base));
      const double m = metallic[0], r = roughness[0], a = r * r;
      std::vector<double> specular(3);
      for (int k = 0; k < 3; ++k) specular[k] = (0.04 * (1 - m) + base[k] * m) * (1 - r);
      emit("  specularColor " + colour(specular));
      emit("  shininess " + decimal(a > 0 ? std::clamp((2 / (a * a) - 2) / 128, 0.0, 1.0) : 1.0));
    }
    if (name == "UnlitMaterial") {
      std::vector<double> glow;
      if (!materialNumbers(e, "emissiveColor", {1, 1, 1}, glow)) return false;
      emit("  specularColor 0 0 0");
      if (appearance_textured) {
        out.notice("<UnlitMaterial> with a texture is drawn lit, its emissiveColor as the diffuse colour: the renderer "
                   "textures only the diffuse colour",
                   line);
        emit("  diffuseColor " + colour(glow));
        return true;
      }
      emit("  diffuseColor 0 0 0");
      emit("  ambientIntensity 0");
      if (!given("emissiveColor")) emit("  emissiveColor " + colour(glow));
    }
    return true;
  }
  /// X3D FontStyle's justify: FIRST as VRML97's BEGIN, which Coin draws it as.
  static std::string firstAsBegin(const std::string& raw) {
    std::string v = raw;
    for (std::size_t at; (at = v.find("\"FIRST\"")) != std::string::npos;) v.replace(at, 7, "\"BEGIN\"");
    return trimmed(v) == "FIRST" ? "BEGIN" : v;
  }

  /// True when `e` is not drawn: visible FALSE (X3D 4.0's X3DBoundedObject), or a USE of
  /// such a node. Notes `e`'s DEF as hidden, or as not any more.
  bool invisible(pugi::xml_node e) {
    if (const pugi::xml_attribute use = e.attribute("USE")) return hidden_defs.count(use.value()) > 0;
    const std::string name = e.name();
    const std::string v = trimmed(e.attribute("visible").value());
    // CADLayer's visible is one flag per child in X3D 3 (MFBool): not this field.
    const bool hide = (v == "false" || v == "FALSE") && name != "CADLayer" && x3d::isX3dField(name, "visible");
    if (const pugi::xml_attribute def = e.attribute("DEF")) {
      if (hide) hidden_defs.insert(def.value());
      else hidden_defs.erase(def.value());
    }
    return hide;
  }

  /// X3D's field type as the type the VRML97 text gives it: VRML97's own, the ones Coin
  /// reads beyond VRML97 (MFBool, SFVec4f, SFMatrix, ...), doubles as floats, RGBA as RGB
  /// (its alpha dropped: VRML97 colours have none). Empty for a type neither has.
  static std::string vrmlType(const std::string& t) {
    static const char* const kSame[] = {"SFBool", "SFColor", "SFFloat", "SFImage", "SFInt32", "SFNode", "SFRotation",
                                        "SFString", "SFTime", "SFVec2f", "SFVec3f", "MFColor", "MFFloat", "MFInt32",
                                        "MFNode", "MFRotation", "MFString", "MFTime", "MFVec2f", "MFVec3f",
                                        "MFBool", "SFVec4f", "MFVec4f"};
    for (const char* k : kSame)
      if (t == k) return t;
    static const char* const kAs[][2] = {
        {"SFDouble", "SFFloat"},    {"MFDouble", "MFFloat"},   {"SFVec3d", "SFVec3f"},    {"MFVec3d", "MFVec3f"},
        {"SFVec2d", "SFVec2f"},     {"MFVec2d", "MFVec2f"},    {"SFVec4d", "SFVec4f"},    {"MFVec4d", "MFVec4f"},
        {"SFColorRGBA", "SFColor"}, {"MFColorRGBA", "MFColor"}, {"SFMatrix4f", "SFMatrix"}, {"SFMatrix4d", "SFMatrix"},
        {"MFMatrix4f", "MFMatrix"}, {"MFMatrix4d", "MFMatrix"}};
    for (const auto& [x3d_type, vrml_type] : kAs)
      if (t == x3d_type) return vrml_type;
    return "";
  }
  /// X3D's field types that neither VRML97 nor Coin reads: such prototype fields are left out.
  static bool unreadableX3dType(const std::string& t) {
    return t == "SFMatrix3f" || t == "SFMatrix3d" || t == "MFMatrix3f" || t == "MFMatrix3d" || t == "MFImage";
  }
  static FieldType kindOf(const std::string& vrml_type) {
    if (vrml_type == "SFString") return FieldType::SFString;
    if (vrml_type == "MFString") return FieldType::MFString;
    if (vrml_type == "SFBool") return FieldType::SFBool;
    if (vrml_type == "MFBool") return FieldType::MFBool;
    if (vrml_type == "SFNode") return FieldType::SFNode;
    if (vrml_type == "MFNode") return FieldType::MFNode;
    return vrml_type[0] == 'M' ? FieldType::MFOther : FieldType::SFOther;
  }
  static std::string defaultValue(const std::string& vrml_type) {
    if (vrml_type[0] == 'M') return "[ ]";
    if (vrml_type == "SFBool") return "FALSE";
    if (vrml_type == "SFString") return "\"\"";
    if (vrml_type == "SFColor" || vrml_type == "SFVec3f") return "0 0 0";
    if (vrml_type == "SFVec2f") return "0 0";
    if (vrml_type == "SFVec4f") return "0 0 0 0";
    if (vrml_type == "SFMatrix") return "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
    if (vrml_type == "SFRotation") return "0 0 1 0";
    if (vrml_type == "SFImage") return "0 0 0";
    if (vrml_type == "SFNode") return "NULL";
    return "0";
  }
  /// A value of prototype field `field` as X3D writes it, made the VRML97 text's: its
  /// rotations' angles in radians, an RGBA colour's alpha dropped.
  std::string protoFieldText(const Proto& proto, const std::string& field, const std::string& raw) const {
    auto t = proto.types.find(field);
    const std::string vrml_type = t == proto.types.end() ? std::string() : t->second;
    if (proto.rgba.count(field)) return withoutAlpha(raw);
    return vrml_type == "SFRotation" || vrml_type == "MFRotation" ? inRadians(raw, true) : raw;
  }
  /// The <IS> connections of `e`: nodeField -> protoField.
  std::vector<std::pair<std::string, std::string>> connections(pugi::xml_node e) {
    std::vector<std::pair<std::string, std::string>> out;
    for (pugi::xml_node c : e.child("IS").children("connect"))
      out.push_back({c.attribute("nodeField").value(), c.attribute("protoField").value()});
    return out;
  }
  /// True (and said) when `proto_field` is a field of the prototype being written that
  /// was left out: an <IS> to it is left out too.
  bool toDroppedField(const std::string& proto_field) {
    if (bodies.empty() || !bodies.back().dropped.count(proto_field)) return false;
    out.notice("an <IS> connects a prototype field that was left out (X3D's type, which Coin cannot read): "
               "the connection is left out too", line);
    return true;
  }
  /// The field a ProtoInstance goes into by default: its prototype's first node's; an
  /// external prototype's read from its file, once, when an instance first asks. When that
  /// cannot be read: the instance's containerField if it gives one, else "children".
  std::string instanceContainer(pugi::xml_node c) {
    auto it = protos.find(c.attribute("name").value());
    if (it == protos.end()) return "children";
    Proto& p = it->second;
    if (p.container.empty() && !p.urls.empty()) {
      p.container = externalContainer(p.urls, std::filesystem::path(path).parent_path(), asset_root, p.container_note);
      if (!p.container.empty()) p.container_note.clear();
      p.urls.clear();
    }
    if (!p.container.empty()) return p.container;
    return !p.container_note.empty() && c.attribute("containerField") ? c.attribute("containerField").value() : "children";
  }
  /// Why the instance `c` of an external prototype has no known default field ("" when it
  /// has one, or is not such an instance), for the message when "children" does not fit.
  std::string containerNote(pugi::xml_node c) const {
    if (std::string_view(c.name()) != "ProtoInstance") return "";
    auto it = protos.find(c.attribute("name").value());
    if (it == protos.end() || it->second.container_note.empty()) return "";
    return " (the ExternProtoDeclare " + it->first + " gives no default: " + it->second.container_note + ")";
  }
  /// Marks the start of a statement of the innermost scope (Scope).
  void statementStart() {
    scopes.back().text_mark = out.vrml.size();
    scopes.back().line_mark = out.x3d_line.size();
  }
  /// Puts the PROTOs declared inside the statement just written before it.
  void statementEnd() {
    Scope& s = scopes.back();
    if (s.text.empty()) return;
    out.vrml.insert(s.text_mark, s.text);
    out.x3d_line.insert(out.x3d_line.begin() + static_cast<std::ptrdiff_t>(s.line_mark), s.lines.begin(), s.lines.end());
    s.text.clear();
    s.lines.clear();
  }
  /// A <ProtoDeclare> or <ExternProtoDeclare> `c` among the nodes of a field: written
  /// before the statement being written (Scope) under a name no PROTO written before has,
  /// known in `local` (the nodes after it and deeper).
  bool hoistedProto(pugi::xml_node c, int depth, LocalProtos& local) {
    const std::string n = c.attribute("name").value();
    local.declaring(n);
    std::string text;
    std::vector<int> lines;
    text.swap(out.vrml), lines.swap(out.x3d_line);
    const bool ok = protoDeclare(c, depth, std::string_view(c.name()) == "ExternProtoDeclare");
    text.swap(out.vrml), lines.swap(out.x3d_line);
    scopes.back().text += text;
    scopes.back().lines.insert(scopes.back().lines.end(), lines.begin(), lines.end());
    return ok;
  }
  /// A node-valued value: the element children of `holder`, for a field of kind `type`.
  bool nodeValue(pugi::xml_node holder, const std::string& field, FieldType type, int depth) {
    std::vector<pugi::xml_node> nodes;
    LocalProtos local{protos, {}};
    for (pugi::xml_node c : holder.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string_view cn = c.name();
      if (cn == "ProtoDeclare" || cn == "ExternProtoDeclare") {
        if (!hoistedProto(c, depth + 1, local)) return false;
        continue;
      }
      nodes.push_back(c);
    }
    if (type == FieldType::SFNode && nodes.size() > 1)
      return fail(lineOfOffset(nodes[1].offset_debug()), "the field \"" + field + "\" takes one node, and gets another here");
    emit("  " + field + (type == FieldType::MFNode ? " [" : ""));
    bool any = false;
    for (pugi::xml_node c : nodes) {
      bool w = false;
      if (!node(c, depth + 1, w)) return false;
      any |= w;
    }
    if (type == FieldType::MFNode) emit("  ]");
    else if (!any) emit("  NULL");
    return true;
  }

  /// <ProtoDeclare> / <ExternProtoDeclare> as VRML97's PROTO / EXTERNPROTO statement, named
  /// as in X3D unless a PROTO of that name was written before (Coin keeps a name's first
  /// PROTO; X3D's later declaration hides the earlier one): then as NAME_k, a name the file
  /// does not declare. A field of a type Coin cannot read is left out (and said), with
  /// every IS to it and every fieldValue of it.
  bool protoDeclare(pugi::xml_node e, int depth, bool external) {
    const std::string n = e.attribute("name").value();
    if (n.empty()) return fail(line, std::string("<") + e.name() + "> has no name");
    Proto proto;
    proto.vrml_name = n;
    auto taken = [&](const std::string& v, bool renamed) {
      return written_proto_names.count(v) || (renamed && declared_proto_names.count(v));
    };
    for (int k = 2; taken(proto.vrml_name, k > 2); ++k) proto.vrml_name = n + "_" + std::to_string(k);
    written_proto_names.insert(proto.vrml_name);
    emit(std::string(external ? "EXTERNPROTO " : "PROTO ") + proto.vrml_name + " [");
    const pugi::xml_node fields = external ? e : e.child("ProtoInterface");
    for (pugi::xml_node f : fields.children("field")) {
      line = lineOfOffset(f.offset_debug());
      const std::string fname = f.attribute("name").value(), xtype = f.attribute("type").value();
      const std::string type = vrmlType(xtype);
      if (!fname.empty() && unreadableX3dType(xtype)) {
        out.notice("a prototype field of type " + xtype + " (X3D's; neither VRML97 nor Coin has it) is left out, "
                   "with every <IS> to it and <fieldValue> of it",
                   line);
        proto.dropped.insert(fname);
        continue;
      }
      if (fname.empty() || type.empty())
        return fail(line, "<field name=\"" + fname + "\" type=\"" + xtype + "\"> of " + n +
                              ": a field needs a name and a type VRML97 has (SFFloat, MFVec3f, SFNode, ...)");
      const std::string access = f.attribute("accessType").value();
      const std::string kw = access == "inputOnly" ? "eventIn" : access == "outputOnly" ? "eventOut"
                             : access == "initializeOnly" ? "field" : "exposedField";
      proto.types[fname] = type;
      if (xtype == "SFColorRGBA" || xtype == "MFColorRGBA") proto.rgba.insert(fname);
      if (external || kw == "eventIn" || kw == "eventOut") {
        emit("  " + kw + " " + type + " " + fname);
        continue;
      }
      const FieldType kind = kindOf(type);
      if (kind == FieldType::SFNode || kind == FieldType::MFNode) {
        emit("  " + kw + " " + type);
        if (!nodeValue(f, fname, kind, depth)) return false;
        continue;
      }
      std::string text = defaultValue(type);
      if (const pugi::xml_attribute v = f.attribute("value"))
        if (!value(n, fname, kind, protoFieldText(proto, fname, v.value()), text)) return false;
      emit("  " + kw + " " + type + " " + fname + " " + text);
    }
    line = lineOfOffset(e.offset_debug());
    if (external) {
      std::string urls;
      if (!value(n, "url", FieldType::MFString, e.attribute("url").value(), urls)) return false;
      emit("] " + urls);
      std::istringstream listed(urls);  // its file is read for its first node when an instance needs it
      for (std::string u; std::getline(listed, u, '"');) {
        if (trimmed(u).empty() || trimmed(u) == "[" || trimmed(u) == "]") continue;
        proto.urls.push_back(u);
      }
      protos[n] = proto;
      return true;
    }
    emit("] {");
    // The body has its own DEF names (X3D, as VRML97), and its own place for PROTOs declared inside its nodes.
    std::set<std::string> outer_defined, outer_skipped;
    outer_defined.swap(defined), outer_skipped.swap(skipped_defs);
    protos[n] = proto;  // an instance of itself inside is caught by the VRML97 pre-check
    bodies.push_back(proto);
    scopes.emplace_back();
    bool first = true;
    for (pugi::xml_node c : e.child("ProtoBody").children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string_view cn = c.name();
      if (first && cn != "ProtoDeclare" && cn != "ExternProtoDeclare") {
        protos[n].container = cn == "ProtoInstance" ? instanceContainer(c) : std::string(x3d::nodeInfo(cn).container);
        first = false;
      }
      bool w = false;
      statementStart();
      if (!node(c, depth + 1, w)) return false;
      statementEnd();
    }
    scopes.pop_back();
    bodies.pop_back();
    defined.swap(outer_defined), skipped_defs.swap(outer_skipped);
    line = lineOfOffset(e.offset_debug());
    emit("}");
    return true;
  }

  /// The DEF names on `e` and on every element inside it, which is left out: defined (a
  /// later USE of one is no error) and skipped (a later USE is left out too, with a notice).
  /// Iterative: the subtree may be as deep as the file.
  void skipDefsOf(pugi::xml_node e) {
    std::vector<pugi::xml_node> todo{e};
    while (!todo.empty()) {
      const pugi::xml_node n = todo.back();
      todo.pop_back();
      if (const pugi::xml_attribute def = n.attribute("DEF")) defined.insert(def.value()), skipped_defs.insert(def.value());
      for (pugi::xml_node c : n.children())
        if (c.type() == pugi::node_element) todo.push_back(c);
    }
  }

  /// "[DEF name] Type {": a node's first line; its DEF name is defined from here on.
  void emitHead(pugi::xml_node e, const std::string& type) {
    std::string head = type + " {";
    if (const pugi::xml_attribute def = e.attribute("DEF")) {
      head = "DEF " + out.names.of(def.value(), e) + " " + head;  // a name VRML97 reads
      defined.insert(def.value());
    }
    emit(head);
  }

  /// <ProtoInstance> as an instance of its PROTO, with its fieldValues and IS connections;
  /// those of fields the prototype does not declare, or left out, are left out (and said).
  bool protoInstance(pugi::xml_node e, int depth, bool& wrote) {
    const std::string n = e.attribute("name").value();
    auto it = protos.find(n);
    if (it == protos.end())
      return fail(line, "<ProtoInstance name=\"" + n + "\"> has no ProtoDeclare or ExternProtoDeclare before it");
    const Proto proto = it->second;
    const OpenDef open(open_defs, e.attribute("DEF").value());
    emitHead(e, proto.vrml_name);
    wrote = true;
    for (pugi::xml_node fv : e.children("fieldValue")) {
      line = lineOfOffset(fv.offset_debug());
      const std::string f = fv.attribute("name").value();
      auto t = proto.types.find(f);
      if (proto.dropped.count(f)) {
        out.notice("a <fieldValue> of a prototype field that was left out (X3D's type, which Coin cannot read) is left out",
                   line);
        continue;
      }
      if (t == proto.types.end()) {
        out.notice("<fieldValue name=\"" + f + "\"> is left out: the prototype " + n + " declares no field \"" + f + "\"",
                   line);
        continue;
      }
      const FieldType kind = kindOf(t->second);
      if (kind == FieldType::SFNode || kind == FieldType::MFNode) {
        if (!nodeValue(fv, f, kind, depth)) return false;
        continue;
      }
      std::string text;
      if (!value(n, f, kind, protoFieldText(proto, f, fv.attribute("value").value()), text)) return false;
      emit("  " + f + " " + text);
    }
    line = lineOfOffset(e.offset_debug());
    for (const auto& [node_field, proto_field] : connections(e)) {
      if (proto.dropped.count(node_field)) {
        out.notice("an <IS> connects a prototype field that was left out (X3D's type, which Coin cannot read): "
                   "the connection is left out too", line);
        continue;
      }
      if (!proto.types.count(node_field)) {
        out.notice("an <IS> connects \"" + node_field + "\", which the prototype " + n +
                       " does not declare: the connection is left out", line);
        continue;
      }
      if (!toDroppedField(proto_field)) emit("  " + node_field + " IS " + proto_field);
    }
    line = lineOfOffset(e.offset_debug());
    emit("}");
    return true;
  }

  /// The attributes of `e` (X3D node `name`, VRML97 node `vrml`) as VRML97 fields, those
  /// `connected` by IS left out, and the fields its X3D 4.0 material implies (materialFields).
  bool attributes(pugi::xml_node e, const std::string& name, std::string_view vrml,
                  const std::function<bool(std::string_view)>& connected) {
    for (pugi::xml_attribute a : e.attributes()) {
      const std::string field = a.name();
      if (field == "DEF" || field == "USE" || field == "containerField" || field == "class" || field == "id" ||
          field == "style" || field.rfind("xmlns", 0) == 0 || field.find(':') != std::string::npos)
        continue;
      const std::string_view to = x3d::vrmlFieldName(name, field);
      if (to.empty() && !x3d::isX3dField(name, field)) {  // a misspelling or an extension: said
        X3dTranslation::Skipped& s = out.ignored[{name, field}];
        if (s.count++ == 0) s.first_line = line;
      }
      if (to.empty() || connected(to)) continue;  // an X3D-only field (left out), or given by IS
      if (name == "UnlitMaterial" && to == "emissiveColor" && appearance_textured) continue;  // materialFields
      if (to == "colorPerVertex" && colours_per_vertex && isComposedGeometry(name)) continue;  // coloursPerVertex
      const FieldType type = x3d::fieldType(vrml, to);
      std::string raw = a.value();
      if (name == "ColorRGBA" && to == "color") raw = withoutAlpha(raw);
      if (name == "FontStyle" && to == "justify") raw = firstAsBegin(raw);
      if (const x3d::AngleValues angles = x3d::angleValues(vrml, to); angles != x3d::AngleValues::None)
        raw = inRadians(raw, angles == x3d::AngleValues::EveryFourth);
      std::string text;
      if (!value(name, to, type, raw, text)) return false;
      emit("  " + std::string(to) + " " + text);
    }
    const auto given = [&](std::string_view f) {  // a VRML97 field written above
      if (connected(f)) return true;
      for (pugi::xml_attribute a : e.attributes())
        if (x3d::vrmlFieldName(name, a.name()) == f) return true;
      return false;
    };
    if (!materialFields(e, name, given)) return false;
    return true;
  }

  /// The "field IS protoField" lines of built-in node `e` (X3D type `name`, VRML97 type
  /// `vrml`); returns the connections written. One to a field the VRML97 node has not (an
  /// X3D-only field, or none of the node's at all) or to a prototype field left out is
  /// left out, and said.
  std::vector<std::pair<std::string, std::string>> isLines(pugi::xml_node e, const std::string& name,
                                                           std::string_view vrml) {
    std::vector<std::pair<std::string, std::string>> is;
    for (const auto& [node_field, proto_field] : connections(e)) {
      if (toDroppedField(proto_field)) continue;
      const std::string_view to = x3d::vrmlFieldName(name, node_field);
      if (to.empty()) {
        out.notice(x3d::isX3dField(name, node_field)
                       ? "an <IS> connects " + name + "." + node_field + ", which VRML97's " + std::string(vrml) +
                             " has not: the connection is left out"
                       : "an <IS> connects \"" + node_field + "\", which " + name + " has not: the connection is left out",
                   line);
        continue;
      }
      is.push_back({node_field, proto_field});
      emit("  " + std::string(to) + " IS " + proto_field);
    }
    return is;
  }

  /// Writes element `e` as a VRML97 node; `wrote` says whether it wrote anything (a node
  /// left out writes nothing). False after an error. An Inline in a file with a length
  /// unit is put back in the inlined file's own units (its file has its own <unit>s).
  bool node(pugi::xml_node e, int depth, bool& wrote) {
    if (invisible(e)) {  // kept for its DEFs, in a Switch that draws none of its choices
      line = lineOfOffset(e.offset_debug());
      out.notice("drew nothing of the nodes with visible FALSE (X3D 4.0): they are not drawn and not an obstacle",
                 line);
      emit("Switch { whichChoice -1 choice [");
      bool w = false;
      if (!nodeInUnits(e, depth, w)) return false;
      emit("] }");
      wrote = true;
      return true;
    }
    return nodeInUnits(e, depth, wrote);
  }
  bool nodeInUnits(pugi::xml_node e, int depth, bool& wrote) {
    if (length_unit == 1 || std::string_view(e.name()) != "Inline") return nodeItself(e, depth, wrote);
    line = lineOfOffset(e.offset_debug());
    emit(scaleOpen(1 / length_unit));
    if (!nodeItself(e, depth, wrote)) return false;
    emit("] }");
    wrote = true;
    return true;
  }

  bool nodeItself(pugi::xml_node e, int depth, bool& wrote) {
    wrote = false;
    if (failed) return false;
    line = lineOfOffset(e.offset_debug());
    if (depth > max_depth)
      return fail(line, "elements nest more than " + std::to_string(max_depth) +
                            " levels deep here; tourgen refuses such files (flatten the hierarchy)");
    const std::string name = e.name();
    const x3d::NodeInfo info = x3d::nodeInfo(name);
    if (info.kind == NodeKind::Skipped) return true;
    if (name == "ProtoDeclare" || name == "ExternProtoDeclare") return protoDeclare(e, depth, name[0] == 'E');
    if (name == "ProtoInstance" && !e.attribute("USE")) return protoInstance(e, depth, wrote);
    if (const pugi::xml_attribute use = e.attribute("USE")) {
      const std::string u = use.value();
      if (!defined.count(u))
        return fail(line, "<" + name + " USE=\"" + u + "\"> names no node DEF'd before it; DEF it first (X3D reads in order)");
      if (open_defs.isOpen(u))
        return fail(line, "<" + name + " USE=\"" + u + "\"> is inside the node DEF=\"" + u +
                              "\" itself: a node cannot contain itself (the scene would never end)");
      if (info.kind == NodeKind::Unknown && name != "ProtoInstance") return true;  // left out (and said so)
      if (skipped_defs.count(u)) {  // its node was left out, or stood inside one that was
        out.notice("left out the USEs of nodes DEF'd on or inside a node the X3D front end skips", line);
        return true;
      }
      emit("USE " + out.names.of(u, e));
      wrote = true;
      return true;
    }
    if (info.kind == NodeKind::Unknown) {
      X3dTranslation::Skipped& s = out.skipped[name];
      if (s.count++ == 0) s.first_line = line;
      skipDefsOf(e);
      return true;
    }
    if (x3d::isLines2D(name)) {
      out.notice("skipped <" + name + ">: Geometry2D lines and points have no surface", line);
      skipDefsOf(e);
      return true;
    }
    x3d::Surface2D surface;
    if (x3d::isSurface2D(name) && !surface2DOf(e, name, surface)) return !failed;  // left out, and said
    const OpenDef open(open_defs, e.attribute("DEF").value());
    emitHead(e, std::string(info.vrml));
    wrote = true;
    if (x3d::isSurface2D(name) && !writeSurface2D(e, name, surface)) return false;
    if ((name == "Coordinate" || name == "CoordinateDouble") && e.attribute("DEF"))
      points_of[e.attribute("DEF").value()] = numberCount(e.attribute("point").value()) / 3;
    if (isComposedGeometry(name) && !composed(e, name)) return false;
    if (name == "LineSet" && !lineSet(e)) return false;
    const auto is = isLines(e, name, info.vrml);  // inside a ProtoBody: fields taken from the prototype's
    auto connected = [&](std::string_view f) {
      return std::any_of(is.begin(), is.end(), [&](const auto& c) { return x3d::vrmlFieldName(name, c.first) == f; });
    };
    if (!attributes(e, name, info.vrml, connected)) return false;
    // Children, by the field they go into, in their order.
    std::vector<std::pair<std::string, std::vector<pugi::xml_node>>> fields;
    LocalProtos local{protos, {}};
    for (pugi::xml_node c : e.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string cname = c.name();
      if (cname == "IS") continue;  // written above
      if (cname == "ProtoDeclare" || cname == "ExternProtoDeclare") {  // known to the nodes after it, and deeper
        if (!hoistedProto(c, depth + 1, local)) return false;
        continue;
      }
      x3d::NodeInfo ci = x3d::nodeInfo(cname);
      std::string proto_container;
      if (cname == "ProtoInstance") {
        proto_container = instanceContainer(c);
        ci = {NodeKind::Same, "", proto_container};
      }
      if (ci.kind == NodeKind::Skipped) continue;
      const pugi::xml_attribute cf = c.attribute("containerField");
      const std::string container = cf ? cf.value() : std::string(ci.container);
      if (materialTexture(name, c, container)) continue;  // an X3D 4.0 material's texture
      std::string field(x3d::vrmlFieldName(name, container));
      const FieldType type = field.empty() ? FieldType::Absent : x3d::fieldType(info.vrml, field);
      if (ci.kind == NodeKind::Unknown) {  // left out wherever it goes: counted, its DEF noted
        bool ignored = false;
        if (!node(c, depth + 1, ignored)) return false;
        if (info.vrml == "Shape" && (!cf || container == "geometry") && !c.attribute("USE")) {  // its geometry
          X3dTranslation::Skipped& s = out.skipped_geometry[cname];
          if (s.count++ == 0) s.first_line = lineOfOffset(c.offset_debug());
        }
        continue;
      }
      // A node fits a field that is its own kind: a geometry node in "geometry", a Material in
      // "material", any child node (its default field is "children") in a grouping field.
      // Coin crashed on a Box given as a Shape's appearance.
      const bool grouping = field == "children" || field == "choice" || field == "level" || field == "proxy";
      if ((type == FieldType::SFNode || type == FieldType::MFNode) && !c.attribute("USE") &&
          (grouping ? ci.container != "children" : ci.container != field)) {
        line = lineOfOffset(c.offset_debug());
        return fail(line, "<" + std::string(c.name()) + "> cannot be the " + field + " of <" + name + ">" +
                              (cf ? " (its containerField)" : "") + "; it belongs in a field \"" +
                              std::string(ci.container) + "\"");
      }
      if (type != FieldType::SFNode && type != FieldType::MFNode) {
        line = lineOfOffset(c.offset_debug());
        return fail(line, "<" + std::string(c.name()) + "> cannot go into <" + name + ">: " +
                              (cf ? "containerField=\"" + container + "\" is" : "its default field \"" + container + "\" is") +
                              " not a node field of " + name + (cf ? "" : "; give it a containerField") + containerNote(c));
      }
      auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.first == field; });
      if (it == fields.end()) fields.push_back({field, {c}});
      else it->second.push_back(c);
    }
    const bool outer_textured = appearance_textured;
    if (name == "Appearance") hoistMaterialTexture(fields);
    for (const auto& [field, nodes] : fields) {
      const bool many = x3d::fieldType(info.vrml, field) == FieldType::MFNode;
      if (!many && nodes.size() > 1) {
        line = lineOfOffset(nodes[1].offset_debug());
        return fail(line, "<" + name + "> takes one node in its field \"" + field + "\", and gets another <" +
                              nodes[1].name() + "> here");
      }
      line = lineOfOffset(nodes[0].offset_debug());
      const std::size_t text_mark = out.vrml.size(), line_mark = out.x3d_line.size();
      emit("  " + field + (many ? " [" : ""));
      bool any = false;
      for (pugi::xml_node c : nodes) {
        bool w = false;
        if (!node(c, depth + 1, w)) return false;
        any |= w;
      }
      if (!any) {  // every node of the field was left out (a USE of one): no field at all
        out.vrml.resize(text_mark);
        out.x3d_line.resize(line_mark);
      } else if (many) {
        emit("  ]");
      }
    }
    appearance_textured = outer_textured;
    line = lineOfOffset(e.offset_debug());
    emit("}");
    return !failed;
  }
};

}  // namespace

void X3dTranslation::notice(const std::string& message, int x3d_line) {
  Skipped& s = notices[message];
  if (s.count++ == 0) s.first_line = x3d_line;
}

int X3dTranslation::lineOf(int vrml_line) const {
  if (vrml_line <= 0) return 0;
  if (static_cast<std::size_t>(vrml_line) > x3d_line.size()) return x3d_line.empty() ? 0 : x3d_line.back();
  return x3d_line[static_cast<std::size_t>(vrml_line) - 1];
}

bool looksLikeX3dXml(const std::string& bytes) {
  std::size_t i = 0;
  if (bytes.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // a UTF-8 byte order mark
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  return bytes.compare(i, 5, "<?xml") == 0 || bytes.compare(i, 4, "<X3D") == 0 || bytes.compare(i, 9, "<!DOCTYPE") == 0;
}

bool translateX3dXml(const std::string& text, const std::string& path, const AssetRoot* asset_root, int max_depth,
                     X3dTranslation& out, Diagnostics& diag) {
  Translator t{path, max_depth, out, diag, {}, {}, {}, {}, {}, {}, 1, false, 1, 1, {}, {}, {}, {}, asset_root};
  t.scopes.emplace_back();  // the file's top
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') t.newlines.push_back(i);
  // Entities: X3D files need none, pugixml would not expand them (so a billion-laughs bomb
  // could not go off), and a file that declares them is refused rather than read half-right.
  const std::size_t root_at = text.find("<X3D");
  const std::size_t entity = text.find("<!ENTITY");
  if (entity != std::string::npos && (root_at == std::string::npos || entity < root_at))
    return t.fail(t.lineOfOffset(static_cast<std::ptrdiff_t>(entity)),
                  "the DOCTYPE declares entities (<!ENTITY ...>): X3D files need none, and tourgen refuses them "
                  "(an entity bomb expands a few lines into gigabytes)");
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size(), pugi::parse_default);
  if (!parsed)
    return t.fail(t.lineOfOffset(parsed.offset), std::string("not well-formed XML: ") + parsed.description());
  const pugi::xml_node root = doc.document_element();
  if (std::string(root.name()) != "X3D") {
    // Named only when it is one of X3D's own elements (a <Scene> without its <X3D>): the
    // file may be any XML a model names, whose words are not for the messages.
    const std::string name = root.name();
    const bool x3d_word = name == "Scene" || name == "head" || x3d::nodeInfo(name).kind != x3d::NodeKind::Unknown;
    return t.fail(t.lineOfOffset(root.offset_debug()),
                  x3d_word ? "the root element is <" + name + ">, not <X3D>: not an X3D file"
                           : "the root element is not <X3D>: not an X3D file (the file holds " +
                                 describeWithoutQuoting(text) + " that tourgen does not read)");
  }
  const pugi::xml_node scene = root.child("Scene");
  if (!scene) return t.fail(t.lineOfOffset(root.offset_debug()), "<X3D> has no <Scene>: there is nothing to load");
  out.vrml.clear();
  out.x3d_line.clear();
  ProtoNames names(t.declared_proto_names);
  pugi::xml_node(scene).traverse(names);
  // <unit> (X3D 3.3): lengths by a Transform around the scene's nodes, angles where written.
  for (pugi::xml_node u : root.child("head").children("unit")) {
    const std::string category = u.attribute("category").value();
    const std::string factor = u.attribute("conversionFactor").value();
    char* end = nullptr;
    const double v = std::strtod(factor.c_str(), &end);
    if (factor.empty() || *end || !(v > 0) || v > 1e30 || v < 1e-30)
      return t.fail(t.lineOfOffset(u.offset_debug()), "<unit category=\"" + category + "\"> conversionFactor=\"" + factor +
                                                          "\" is not a positive number");
    if (category == "length") t.length_unit = v;
    if (category == "angle") t.angle_unit = v;  // mass and force change no geometry
  }
  t.line = t.lineOfOffset(root.offset_debug());
  t.emit("#VRML V2.0 utf8");
  for (pugi::xml_node c : scene.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view name = c.name();
    const bool scaled = t.length_unit != 1 && name != "ProtoDeclare" && name != "ExternProtoDeclare";
    t.line = t.lineOfOffset(c.offset_debug());
    t.statementStart();
    if (scaled) t.emit(Translator::scaleOpen(t.length_unit));
    bool wrote = false;
    if (!t.node(c, 1, wrote)) return false;
    if (scaled) t.emit("] }");
    t.statementEnd();
  }
  return true;
}

}  // namespace tourgen

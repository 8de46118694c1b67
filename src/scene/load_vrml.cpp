// VRML97 (and Open Inventor) front end over Coin3D.
// Coin parses the file (SoDB::readAll) after the text checks of vrml_cycles.h; we resolve
// Inline nodes ourselves so that URLs are taken relative to the including file and cycles
// are caught, check the graph, then walk it into the Scene (vrml_scene_walk.h).
#include <Inventor/SbImage.h>
#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/VRMLnodes/SoVRMLImageTexture.h>
#include <Inventor/VRMLnodes/SoVRMLInline.h>
#include <Inventor/VRMLnodes/SoVRMLPixelTexture.h>
#include <Inventor/VRMLnodes/SoVRMLTexture.h>
#include <Inventor/misc/SoChildList.h>
#include <Inventor/misc/SoProto.h>
#include <Inventor/nodes/SoFile.h>
#include <Inventor/nodes/SoSeparator.h>
#include <Inventor/nodes/SoTexture2.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "coin_messages.h"
#include "coin_vocabulary.h"
#include "loaders.h"
#include "references.h"
#include "tourgen/base/limits.h"
#include "vrml_bounds.h"
#include "vrml_cycles.h"
#include "vrml_lenient.h"
#include "vrml_animation.h"
#include "vrml_scene_walk.h"
#include "vrml_validate.h"
#include "vrml_walk.h"
#include "x3d_classic.h"
#include "x3d_translate.h"

namespace fs = std::filesystem;

namespace tourgen {

void (*g_vrml_parsed_hook)(const std::string& path, SoNode* root) = nullptr;

namespace {

/// Coin's hooks that open files a model names (an Inventor File node, an image); defined
/// with the reader's context below.
void* createContainedFile();
void* createContainedImageTexture();
void* createContainedTexture2();
SbBool onReadImage(const SbString& filename, SbImage* image, void* closure);

}  // namespace

void initCoin() {
  static bool done = false;
  if (done) return;
  // Coin would look for a shared library lib<Type>.so for a node type it does not know and
  // run its code: a model must not load code. (Read once, at the first type lookup.)
  setenv("COIN_NO_SOTYPE_DYNLOAD", "1", 1);
  SoDB::init();
  installCoinMessageHandlers();
  // Textures are the renderer's business: Coin must not decode images. The prequalify
  // hook replaces Coin's image read; resolveTextureUrls() checks the files instead.
  SoVRMLImageTexture::setDelayFetchURL(TRUE);
  SoVRMLImageTexture::setPrequalifyFileCallBack(
      [](const SbString&, void*, SoVRMLImageTexture*) -> SbBool { return TRUE; }, nullptr);
  // Inlines are resolved by resolveInlines(), relative to the including file.
  SoVRMLInline::setReadAsSoFile(FALSE);
  // An Inventor File node reads its file only from inside the asset root (ContainedFile).
  SoType::overrideType(SoFile::getClassTypeId(), createContainedFile);
  // Nor does Coin look for an image while it reads (its search opens each candidate):
  // resolveTextureUrls() checks VRML97's, ContainedTexture2 a Texture2's, and no image is
  // ever decoded (onReadImage(), for Image and the rest, after Coin's search).
  SoType::overrideType(SoVRMLImageTexture::getClassTypeId(), createContainedImageTexture);
  SoType::overrideType(SoTexture2::getClassTypeId(), createContainedTexture2);
  SbImage::addReadImageCB(onReadImage, nullptr);
  done = true;
}

namespace {

// ---- Reading one file with its Inlines -----------------------------------------------

/// Owns one reference to a Coin node.
struct CoinRef {
  SoNode* node;
  explicit CoinRef(SoNode* n) : node(n) { node->ref(); }
  CoinRef(CoinRef&& o) noexcept : node(std::exchange(o.node, nullptr)) {}
  CoinRef(const CoinRef&) = delete;
  CoinRef& operator=(const CoinRef&) = delete;
  CoinRef& operator=(CoinRef&&) = delete;
  ~CoinRef() {
    if (node) node->unref();
  }
};

struct ReadContext {
  std::vector<std::string> stack;            // canonical paths being read (cycle check)
  std::vector<std::string> paths;            // the same files as named (for relative URLs)
  std::vector<CoinRef> keep;                 // every root read, released with the context
  std::map<std::string, SoSeparator*> inlined;  // canonical path -> its root: each Inlined file read once
  std::string root_header;                   // first line of the top-level file
  double text_bytes = 0;                     // of every file read, for the expansion check
  int skipped_geometry_nodes = 0;            // of every file read, by the lenient pre-pass
  std::map<std::string, std::string> x3d_names;  // DEF names the X3D translation renamed -> the X3D name
  VrmlTextIndex routes;                      // the ROUTE statements and DEF names of every file read
  Diagnostics* diag = nullptr;
  const AssetRoot* root = nullptr;           // where the files the model names may lie
};

/// The load being read, for Coin's hooks (global, as its message handlers are); null
/// between loads.
ReadContext* g_reading = nullptr;

/// RAII: `ctx` is the load Coin's hooks serve while this lives.
struct ReadingScope {
  ReadContext* previous;
  explicit ReadingScope(ReadContext& ctx) : previous(g_reading) { g_reading = &ctx; }
  ~ReadingScope() { g_reading = previous; }
  ReadingScope(const ReadingScope&) = delete;
  ReadingScope& operator=(const ReadingScope&) = delete;
};

/// The line Coin's reader is at, from its location text (0 when it names none).
int lineIn(SoInput* in) {
  SbString where;
  in->getLocationString(where);
  return lineOf(where.getString());
}

/// `found` (a path Coin's search made) as the file being read would name it: relative to
/// its folder when that is shorter to read, for a warning that names what the model wrote.
std::string asNamedByTheFile(const std::string& found) {
  if (!g_reading || g_reading->paths.empty()) return found;
  std::error_code ec;
  const fs::path dir = fs::absolute(fs::path(g_reading->paths.back()).parent_path(), ec);
  const fs::path abs = fs::absolute(found, ec).lexically_normal();
  const fs::path rel = abs.lexically_relative(dir);
  return ec || rel.empty() ? found : rel.string();
}

/// Where a file that the file Coin is reading names lies, found without Coin's search
/// (which opens each candidate, in every search folder, the working folder among them):
/// absolute as written, else relative to that file's folder (a File's own file is pushed
/// on `in`; the loader's file is read from memory).
std::string nameInTheReadFile(SoInput* in, const std::string& name) {
  std::error_code ec;
  const fs::path p(name);
  if (p.is_absolute()) return p.lexically_normal().string();
  const char* current = in ? in->getCurFileName() : nullptr;
  fs::path dir;
  if (current && *current && fs::is_regular_file(current, ec)) dir = fs::absolute(current, ec).parent_path();
  else if (g_reading && !g_reading->paths.empty()) dir = fs::absolute(fs::path(g_reading->paths.back()).parent_path(), ec);
  return (dir / p).lexically_normal().string();
}

SoSeparator* readOne(const std::string& path, ReadContext& ctx);
std::string canonicalPath(const std::string& p);

/// An Inventor File node that reads its file only from inside the asset root, only when
/// it is a regular file (stat first: a FIFO or /dev/zero is never opened) and an Inventor
/// or VRML 1.0 file: Coin's own reads whatever it finds in its search folders (the working
/// folder among them) and quotes the words of a file that is no model in its errors
/// ("Unknown node type 'root:x:0:0:…'"). The file is then read as an Inline's is
/// (readOne(): its nesting, PROTOs, indices and own references checked; a cycle refused;
/// read once however often it is named), never by Coin reopening the name. A file outside
/// the root or of another kind is a warning at the File's line; a missing one, or one that
/// is no regular file, is an error, as Coin's was for a missing one.
class ContainedFile : public SoFile {
 protected:
  SbBool readNamedFile(SoInput* in) override {
    const std::string file_name = this->name.getValue().getString();
    if (!g_reading || !g_reading->root || file_name.empty()) return SoFile::readNamedFile(in);
    const std::string full = nameInTheReadFile(in, file_name);
    auto say = [&](bool is_error, const std::string& text) -> SbBool {
      if (g_messages) g_messages->push_back({is_error, lineIn(in), text});
      return TRUE;  // read on after the File, without its children
    };
    std::error_code ec;
    (void)fs::weakly_canonical(full, ec);  // a name no file can have (too long, a loop) is not found
    if (!ec && !g_reading->root->contains(full))
      return say(false, g_reading->root->outside("File", file_name) + "; skipped");
    const std::string kind = ec ? std::string("not found") : notARegularFile(full);
    if (kind == "not found")
      return say(true, "file " + quoteUserText(file_name) +
                           " not found (looked relative to the including file's folder); fix the URL or add the file");
    if (!kind.empty())  // never opened: a FIFO or a device would block the read
      return say(true, "File " + quoteUserText(file_name) + " names " + kind +
                           ", not a regular file: not read; name an Inventor file");
    std::string bytes, why;
    if (!readFileMaybeGzip(full, bytes, why))
      return say(false, "File " + quoteUserText(file_name) + " cannot be read (" + why + "); skipped");
    if (bytes.rfind("#Inventor V", 0) != 0 && bytes.rfind("#VRML V1.0", 0) != 0)
      return say(false, "File " + quoteUserText(file_name) + " is not an Inventor file (it holds " +
                            describeWithoutQuoting(bytes) + ", without the '#Inventor V2.1 ascii' header); skipped");
    const std::string canonical = canonicalPath(full);
    if (std::find(g_reading->stack.begin(), g_reading->stack.end(), canonical) != g_reading->stack.end()) {
      say(true, "File " + quoteUserText(file_name) + " includes itself (cycle through " + full +
                    "); remove the File or point it at another file");
      return FALSE;
    }
    ReadContext& ctx = *g_reading;
    auto cached = ctx.inlined.find(canonical);
    SoSeparator* root = cached != ctx.inlined.end() ? cached->second : readOne(full, ctx);
    if (!root) return FALSE;  // readOne said why
    ctx.inlined.emplace(canonical, root);
    SoChildList* children = this->getChildren();
    children->truncate(0);
    for (int i = 0; i < root->getNumChildren(); ++i) children->append(root->getChild(i));  // as Coin's File holds them
    return TRUE;
  }
};

void* createContainedFile() { return new ContainedFile; }

/// A VRML97 ImageTexture that does not look for its image while it is read: Coin's
/// searches every search folder for it, opening each candidate (/etc/shadow, a FIFO that
/// would block), before resolveTextureUrls() can check the URL. That function then sets
/// the URL it checked (absolute), or none, and Coin schedules its read (never done:
/// tourgen draws its textures itself).
class ContainedImageTexture : public SoVRMLImageTexture {
 protected:
  SbBool readInstance(SoInput* in, unsigned short flags) override {
    const SbBool notify = this->url.isNotifyEnabled();
    this->url.enableNotify(FALSE);  // the url's sensor would look for the image
    const SbBool ok = SoVRMLTexture::readInstance(in, flags);  // the fields, not SoVRMLImageTexture's search
    this->url.enableNotify(notify);
    this->setReadStatus(ok ? 1 : 0);
    return ok;
  }
};

void* createContainedImageTexture() { return new ContainedImageTexture; }

/// The warning for a VRML 1.0 or Inventor image `name` (as the file wrote it) at `full`:
/// tourgen draws none (onShape() takes VRML97's ImageTexture), so none is decoded; one
/// outside the asset root is not opened at all.
std::string inventorTextureWarning(const std::string& name, const std::string& full) {
  std::error_code ec;
  if (g_reading && g_reading->root && !g_reading->root->contains(full))
    return g_reading->root->outside("texture", name) + "; the model is drawn without it";
  const std::string kind = notARegularFile(full);
  if (kind == "not found") return "texture " + quoteUserText(name) + " not found; the model is drawn without it";
  if (!kind.empty())
    return "texture " + quoteUserText(name) + " names " + kind + ", not a regular file: not read; the model is drawn without it";
  return "texture " + quoteUserText(name) +
         " not drawn: tourgen draws VRML97 ImageTexture images, not VRML 1.0 or Inventor textures; the model is drawn "
         "without it";
}

/// A VRML 1.0 / Inventor Texture2 that does not look for its image (Coin's search opens
/// each candidate) nor decode it: a warning at its line instead (inventorTextureWarning).
class ContainedTexture2 : public SoTexture2 {
 protected:
  SbBool readInstance(SoInput* in, unsigned short flags) override {
    const SbBool notify = this->filename.isNotifyEnabled();
    this->filename.enableNotify(FALSE);  // the filename's sensor would read the image
    const SbBool ok = SoTexture::readInstance(in, flags);  // the fields, not SoTexture2's image read
    this->filename.enableNotify(notify);
    const std::string name = this->filename.getValue().getString();
    if (ok && !name.empty() && g_messages)
      g_messages->push_back({false, lineIn(in), inventorTextureWarning(name, nameInTheReadFile(in, name))});
    return ok;
  }
};

void* createContainedTexture2() { return new ContainedTexture2; }

/// Coin's image read for the other nodes that name an image file (Image, Texture3, ...;
/// Coin has searched its folders for it already): decoded never, see inventorTextureWarning().
/// (With a callback installed, Coin says nothing of a missing image itself.)
SbBool onReadImage(const SbString& filename, SbImage*, void*) {
  if (!g_messages) return TRUE;
  const std::string name = filename.getString();
  g_messages->push_back({false, 0, inventorTextureWarning(asNamedByTheFile(name), name)});
  return TRUE;  // "read": nothing, so Coin decodes nothing
}

int lineOfText(const std::string& bytes, const std::string& needle) {
  std::size_t at = bytes.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(bytes.begin(), bytes.begin() + at, '\n'));
}

/// The line of the k-th (0-based) occurrence of `word` as a whole word in blanked text;
/// 0 when there are fewer (a PROTO body or an Inline can hold the node instead).
int lineOfNthToken(const std::string& blanked, const std::string& word, int k) {
  auto isId = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  int seen = 0;
  for (std::size_t at = blanked.find(word); at != std::string::npos; at = blanked.find(word, at + 1)) {
    const bool whole = (at == 0 || !isId(blanked[at - 1])) &&
                       (at + word.size() >= blanked.size() || !isId(blanked[at + word.size()]));
    if (whole && seen++ == k) return 1 + static_cast<int>(std::count(blanked.begin(), blanked.begin() + at, '\n'));
  }
  return 0;
}

// std::filesystem without exceptions: a URL from a broken file may be no valid path.
bool isFile(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string canonicalPath(const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p : c.string();
}

std::string absolutePath(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  return ec ? p : a.lexically_normal().string();
}

bool headerOk(const std::string& bytes, std::string& first_line) {
  std::size_t eol = bytes.find('\n');
  first_line = bytes.substr(0, std::min<std::size_t>(eol == std::string::npos ? bytes.size() : eol, 60));
  for (char& c : first_line)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return bytes.rfind("#VRML V2.0", 0) == 0 || bytes.rfind("#VRML V1.0", 0) == 0 ||
         bytes.rfind("#Inventor V", 0) == 0;
}

/// RAII: `path` is on the context's stacks (being read) while this lives.
struct FileBeingRead {
  ReadContext& ctx;
  FileBeingRead(ReadContext& c, const std::string& path) : ctx(c) {
    ctx.stack.push_back(canonicalPath(path));
    ctx.paths.push_back(path);
  }
  ~FileBeingRead() {
    ctx.stack.pop_back();
    ctx.paths.pop_back();
  }
  FileBeingRead(const FileBeingRead&) = delete;
  FileBeingRead& operator=(const FileBeingRead&) = delete;
};

/// RAII: `dir` is first in Coin's (global) search folders while this lives.
struct SearchFolder {
  std::string dir;
  explicit SearchFolder(std::string d) : dir(std::move(d)) {
    if (!dir.empty()) SoInput::addDirectoryFirst(dir.c_str());
  }
  ~SearchFolder() {
    if (!dir.empty()) SoInput::removeDirectory(dir.c_str());
  }
  SearchFolder(const SearchFolder&) = delete;
  SearchFolder& operator=(const SearchFolder&) = delete;
};

SoProto* onExternProto(SoInput* in, const SbString* urls, const int num_urls, void* closure);

/// RAII: Coin's (global) EXTERNPROTO fetch goes to onExternProto() with `ctx` while this
/// lives, and back to Coin's own afterwards, whichever way the read ends.
struct ExternProtoHook {
  explicit ExternProtoHook(ReadContext& ctx) { SoProto::setFetchExternProtoCallback(onExternProto, &ctx); }
  ~ExternProtoHook() { SoProto::setFetchExternProtoCallback(nullptr, nullptr); }
  ExternProtoHook(const ExternProtoHook&) = delete;
  ExternProtoHook& operator=(const ExternProtoHook&) = delete;
};

SoSeparator* readOne(const std::string& path, ReadContext& ctx);

/// Every node of `type` reachable from `root`, each once.
std::vector<SoNode*> nodesOfType(SoNode* root, const SoType& type) {
  std::set<SoNode*> visited;
  std::vector<SoNode*> out;
  forEachNode(root, "", visited, [&](SoNode* n, const std::string&) {
    if (n->isOfType(type)) out.push_back(n);
  });
  return out;
}

/// Makes every ImageTexture URL of this file absolute (relative to the file), so that
/// textures of inlined files resolve however deep the Inline; warns about missing images
/// and about images outside `asset_root`, which stay relative (so untextured).
void resolveTextureUrls(SoSeparator* root, const std::string& path, const std::string& bytes,
                        const AssetRoot& asset_root, Diagnostics& diag) {
  const fs::path dir = fs::path(path).parent_path();
  for (SoNode* node : nodesOfType(root, SoVRMLImageTexture::getClassTypeId())) {
    auto* tex = static_cast<SoVRMLImageTexture*>(node);
    if (tex->url.getNum() == 0) continue;
    std::string found, refused, special, special_kind;
    for (int u = 0; u < tex->url.getNum() && found.empty(); ++u) {
      std::string local = localPathOfUrl(tex->url[u].getString(), dir);
      if (local.empty()) continue;
      if (!asset_root.contains(local)) {
        if (refused.empty()) refused = tex->url[u].getString();
        continue;
      }
      const std::string kind = notARegularFile(local);  // stat only: a FIFO is never opened
      if (kind.empty()) found = local;
      else if (kind != "not found" && special.empty()) special = tex->url[u].getString(), special_kind = kind;
    }
    if (found.empty()) {
      const std::string named = !refused.empty() ? refused : !special.empty() ? special : std::string(tex->url[0].getString());
      const int line = lineOfText(bytes, "\"" + named + "\"");
      tex->url.setValue("");  // not absolute: onShape() leaves the shape untextured
      if (!refused.empty()) {
        diag.warning(path, line, asset_root.outside("texture", refused) + "; the model is drawn without it");
      } else if (!special.empty()) {
        diag.warning(path, line, "texture " + quoteUserText(special) + " names " + special_kind +
                                     ", not a regular file: not read (a FIFO or a device would block the render); the "
                                     "model is drawn without it");
      } else {
        diag.warning(path, line, "texture " + quoteUserText(named) + " not found; the model is drawn without it");
      }
      continue;
    }
    tex->url.setValue(absolutePath(found).c_str());
  }
}

/// PixelTextures (of one pixel or more) are read and not drawn (the Scene's materials name image files, which
/// the renderer reads): one warning with their count and the first line writing one
/// (`shown` gives the line a message names, as for warnAboutSkipped()).
void warnAboutPixelTextures(SoSeparator* root, const std::string& path, const std::string& blanked,
                            const std::function<int(int)>& shown, Diagnostics& diag) {
  std::size_t n = 0;  // those with pixels: an empty image (the default 0 0 0) is no texture
  for (SoNode* t : nodesOfType(root, SoVRMLPixelTexture::getClassTypeId())) {
    SbVec2s size;
    int components = 0;
    static_cast<SoVRMLPixelTexture*>(t)->image.getValue(size, components);
    n += size[0] > 0 && size[1] > 0;
  }
  if (n == 0) return;
  const int line = lineOfNthToken(blanked, "PixelTexture", 0);
  diag.warning(path, line,
               "PixelTexture is not drawn (the renderer draws image files, as ImageTexture names them): " +
                   std::to_string(n) + " PixelTexture node" + (n == 1 ? "" : "s") +
                   (line > 0 ? ", first at line " + std::to_string(shown(line)) : std::string()) +
                   "; their shapes render untextured");
}

bool resolveInlines(SoSeparator* root, const std::string& path, const std::string& bytes,
                    ReadContext& ctx) {
  const fs::path dir = fs::path(path).parent_path();
  std::vector<SoVRMLInline*> inlines;
  for (SoNode* n : nodesOfType(root, SoVRMLInline::getClassTypeId()))
    inlines.push_back(static_cast<SoVRMLInline*>(n));
  for (SoVRMLInline* inl : inlines) {
    if (inl->url.getNum() == 0) continue;
    std::string found, tried, refused, special;
    for (int u = 0; u < inl->url.getNum() && found.empty(); ++u) {
      std::string url = inl->url[u].getString();
      std::string local = localPathOfUrl(url, dir);
      if (!tried.empty()) tried += ", ";
      tried += quoteUserText(url);
      if (local.empty()) continue;
      if (!ctx.root->contains(local)) {  // never opened, whatever it is
        if (refused.empty()) refused = url;
        continue;
      }
      const std::string kind = notARegularFile(local);  // stat only: a FIFO is never opened
      if (kind.empty()) found = local;
      else if (kind != "not found" && special.empty()) special = quoteUserText(url) + " names " + kind;
    }
    std::string first_url = inl->url[0].getString();
    int line = lineOfText(bytes, "\"" + first_url + "\"");
    if (found.empty() && !refused.empty()) {
      ctx.diag->warning(path, lineOfText(bytes, "\"" + refused + "\""), ctx.root->outside("Inline", refused) + "; skipped");
      continue;
    }
    if (found.empty() && !special.empty()) {
      ctx.diag->warning(path, line, "Inline " + special + ", not a regular file: not read; skipped");
      continue;
    }
    if (found.empty()) {
      ctx.diag->warning(path, line, "Inline " + tried +
                                        " not found (looked relative to " +
                                        (dir.empty() ? std::string(".") : dir.string()) +
                                        "); skipped");
      continue;
    }
    std::string canonical = canonicalPath(found);
    for (const std::string& open : ctx.stack) {
      if (open == canonical) {
        ctx.diag->error(path, line, "Inline " + quoteUserText(first_url) + " includes itself (cycle through " +
                                        found + "); remove the Inline or point it at another file");
        return false;
      }
    }
    // A file Inlined again (a DAG of Inlines: 14 files each inlining the next 4 times are
    // 4^13 uses) is read once and its graph shared, as a USE is: the triangle estimate
    // then counts its uses without Coin reading it 67 million times.
    auto cached = ctx.inlined.find(canonical);
    SoSeparator* child = cached != ctx.inlined.end() ? cached->second : readOne(found, ctx);
    if (!child) return false;
    ctx.inlined.emplace(canonical, child);
    inl->setChildData(child);
  }
  return true;
}


/// True when `path` ends in `e` (lower case), whatever the case of the path.
bool pathEndsIn(const std::string& path, const char* e) {
  std::string lower = path;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::size_t n = std::strlen(e);
  return lower.size() >= n && lower.compare(lower.size() - n, n, e) == 0;
}

/// True for the names of X3D XML files: .x3d, .x3dz, .x3d.gz.
bool isX3dXmlPath(const std::string& path) {
  return pathEndsIn(path, ".x3d") || pathEndsIn(path, ".x3dz") || pathEndsIn(path, ".x3d.gz");
}

/// True for the names of classic X3D files: .x3dv, .x3dvz, .x3dv.gz.
bool isX3dClassicPath(const std::string& path) {
  return pathEndsIn(path, ".x3dv") || pathEndsIn(path, ".x3dvz") || pathEndsIn(path, ".x3dv.gz");
}

/// RAII: the diagnostics this file adds while this lives get the lines of its X3D text
/// instead of those of its VRML97 translation (a no-op for a VRML97 file).
struct X3dLines {
  Diagnostics& diag;
  const std::string& path;
  const X3dTranslation& x3d;
  std::size_t from;  ///< the first item to remap (those before it name X3D lines already)
  bool active = false;
  X3dLines(Diagnostics& d, const std::string& p, const X3dTranslation& t) : diag(d), path(p), x3d(t), from(d.items().size()) {}
  ~X3dLines() {
    if (active) diag.remapLines(from, path, [this](int line) { return x3d.lineOf(line); });
  }
  X3dLines(const X3dLines&) = delete;
  X3dLines& operator=(const X3dLines&) = delete;
};

/// The lenient pre-pass's warnings: one per kind, with its count and first line, in the
/// order of those lines. `shown` gives the line a message names (the X3D line of a line
/// of its translation); the warnings' own lines are the text's, mapped later.
void warnAboutSkipped(const LenientReport& r, const std::string& path, const std::function<int(int)>& shown,
                      Diagnostics& diag) {
  std::vector<std::pair<int, std::string>> said;
  auto plural = [](int n, const std::string& one) { return std::to_string(n) + " " + one + (n == 1 ? "" : "s"); };
  auto first = [&shown](int line) { return ", first at line " + std::to_string(shown(line)); };
  for (const auto& [type, c] : r.nodes) {
    auto g = r.geometry.find(type);
    const int in_geometry = g == r.geometry.end() ? 0 : g->second.count;
    if (in_geometry > 0)
      said.push_back({g->second.first_line, "skipped " + plural(in_geometry, type + " geometry node") +
                                                first(g->second.first_line) + ": a node type the VRML reader does not know, "
                                                "so the model lacks " + (in_geometry == 1 ? "its" : "their") + " triangles"});
    if (c.count > in_geometry)
      said.push_back({c.first_line, "skipped " + plural(c.count - in_geometry, type + " node") + first(c.first_line) +
                                        " (a node type the VRML reader does not know)"});
  }
  for (const auto& [key, c] : r.fields)
    said.push_back({c.first_line, "ignored field " + key.second + " on " + key.first + " " +
                                      (c.count == 1 ? std::string("once") : std::to_string(c.count) + " times") +
                                      first(c.first_line) + " (" + key.first + " has no such field)"});
  for (const auto& [name, c] : r.extern_protos)
    said.push_back({c.first_line, "EXTERNPROTO " + name + " at line " + std::to_string(shown(c.first_line)) +
                                      ": none of its URLs names a file here; skipped " + plural(c.count, "instance") +
                                      " of it"});
  for (const auto& [keyword, c] : r.statements)
    said.push_back({c.first_line, "skipped " + plural(c.count, keyword + " statement") + first(c.first_line) +
                                      " (X3D's, not VRML97's; they add no geometry)"});
  for (const auto& [type, c] : r.non_children)
    said.push_back({c.first_line, "left out " + plural(c.count, type + " node") + " in a grouping node's children" +
                                      first(c.first_line) + ": a " + type +
                                      " is not a child node (it belongs in a node field of its own kind)"});
  if (r.uses.count > 0)
    said.push_back({r.uses.first_line, "left out " + plural(r.uses.count, "USE") +
                                           " of nodes DEF'd on or inside a node skipped here" + first(r.uses.first_line)});
  std::stable_sort(said.begin(), said.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [line, text] : said) diag.warning(path, line, text);
}

/// The X3D front end's own warnings, which name X3D lines (said before X3dLines remaps):
/// the node types it skipped, those in a geometry field counted apart, the fields it
/// ignored, and its notices.
void warnAboutX3dSkips(const X3dTranslation& x3d, const std::string& path, ReadContext& ctx) {
  std::vector<std::pair<int, std::string>> said;
  for (const auto& [type, s] : x3d.skipped) {
    auto g = x3d.skipped_geometry.find(type);
    const int in_shape = g == x3d.skipped_geometry.end() ? 0 : g->second.count;
    ctx.skipped_geometry_nodes += in_shape;
    if (in_shape > 0)
      said.push_back({g->second.first_line,
                        "skipped " + std::to_string(in_shape) + " <" + type + "> geometry node" + (in_shape == 1 ? "" : "s") +
                            ", first at line " + std::to_string(g->second.first_line) +
                            ": the X3D front end does not read this node type, so the model lacks " +
                            (in_shape == 1 ? "its" : "their") + " triangles"});
    if (s.count > in_shape)
      said.push_back({s.first_line,
                        "skipped " + std::to_string(s.count - in_shape) + " <" + type + "> node" +
                            (s.count - in_shape == 1 ? "" : "s") + " (first at line " + std::to_string(s.first_line) +
                            "): the X3D front end does not read " + (s.count - in_shape == 1 ? "it" : "them") + " yet"});
  }
  for (const auto& [key, s] : x3d.ignored)
    said.push_back({s.first_line,
                      "ignored field " + key.second + " on " + key.first + " " +
                          (s.count == 1 ? std::string("once") : std::to_string(s.count) + " times") + ", first at line " +
                          std::to_string(s.first_line) + " (not an X3D field of " + key.first + ")"});
  for (const auto& [message, s] : x3d.notices)
    said.push_back({s.first_line,
                      message + " (" + (s.count == 1 ? std::string("once") : std::to_string(s.count) + " times") +
                          ", first at line " + std::to_string(s.first_line) + ")"});
  // In the order of their lines, as the lenient pass says its own (--strict names the first).
  std::stable_sort(said.begin(), said.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [line, text] : said) ctx.diag->warning(path, line, text);
}

/// The text of `path` as VRML97 (or VRML 1.0, Inventor) text in `bytes`: read whole and
/// inflated, X3D's classic encoding rewritten as its XML encoding, X3D's XML encoding
/// translated (into `x3d`; `x3d_lines` active from then on). False with one error.
bool readVrmlText(const std::string& path, ReadContext& ctx, std::string& bytes, X3dTranslation& x3d,
                  X3dLines& x3d_lines) {
  std::string why;
  if (!readFileMaybeGzip(path, bytes, why)) {
    ctx.diag->error(path, 0, "cannot read the file (" + why + ")");
    return false;
  }
  if (bytes.empty()) {
    ctx.diag->error(path, 0, "the file is empty; a VRML97 file starts with '#VRML V2.0 utf8'");
    return false;
  }
  // X3D's classic encoding: rewritten as its XML encoding first (x3d_classic.h), each node
  // on its classic line.
  // A .x3dv that says "#VRML V2.0 utf8" is read as the VRML97 it is.
  const bool classic = looksLikeX3dClassic(bytes) || (isX3dClassicPath(path) && bytes.compare(0, 5, "#VRML") != 0);
  if (classic) {
    std::string xml;
    if (!classicToX3dXml(bytes, path, kMaxVrmlNesting / 2, xml, *ctx.diag)) return false;
    bytes.swap(xml);
  }
  // X3D's XML encoding: translated into VRML97 text first (x3d_translate.h), then read as
  // a .wrl is; every message this file gets from here on names its X3D line.
  if (classic || isX3dXmlPath(path) || looksLikeX3dXml(bytes)) {
    if (!translateX3dXml(bytes, path, ctx.root, kMaxVrmlNesting / 2, x3d, *ctx.diag)) return false;  // 2 levels each
    bytes.swap(x3d.vrml);
    x3d_lines.active = true;
    // The front end's own warnings name X3D lines: said before the remapping starts.
    warnAboutX3dSkips(x3d, path, ctx);
    x3d_lines.from = ctx.diag->items().size();
    if (ctx.stack.empty()) ctx.root_header = "X3D";
  }
  return true;
}

/// The checks of the text before Coin parses it (vrml_cycles.h): its nesting, PROTO
/// cycles, the nodes its PROTO instances would make, a USE inside its own DEF (a Script
/// field's USE of a node around it is none: it goes into `back_references`). `blanked`:
/// `bytes` without comments and strings; an empty image is made 0 0 0 in both
/// (checkImageText()). False with one error.
bool checkBeforeParsing(const std::string& path, std::string& bytes, std::string& blanked,
                        const X3dTranslation& x3d, bool x3d_lines_active, ReadContext& ctx,
                        std::vector<ScriptBackReference>& back_references) {
  if (const int deep = lineBeyondNesting(blanked, kMaxVrmlNesting)) {
    ctx.diag->error(path, deep, "nodes nest more than " + std::to_string(kMaxVrmlNesting) +
                                    " levels deep here (braces and brackets); tourgen refuses such files before "
                                    "parsing them (the parser would run out of stack); flatten the hierarchy");
    return false;
  }
  if (!checkImageText(path, bytes, blanked, *ctx.diag)) return false;  // empty images made 0 0 0
  int line = 0;
  const ProtoUses protos = protoUses(blanked);
  const std::string cycle = protoCycle(protos, line);
  if (!cycle.empty()) {
    ctx.diag->error(path, line, "PROTO " + cycle + " instantiates itself; the parser would recurse without end");
    return false;
  }
  // Bounded work: the nodes the PROTO instances create, counted before Coin creates them.
  std::string largest;
  double largest_nodes = 0;
  const double proto_nodes = protoExpansionNodes(protos, externProtoNodes(bytes, path, *ctx.root), largest, largest_nodes);
  std::string why;
  char count[64], one[64];
  std::snprintf(count, sizeof count, "%.3g", proto_nodes);
  std::snprintf(one, sizeof one, "%.3g", largest_nodes);
  const int largest_line = protos.declared_at.count(largest) ? protos.declared_at.at(largest) : 0;
  const std::string which =
      largest_line > 0 ? " (one instance of PROTO " + largest + ", line " +
                             std::to_string(x3d_lines_active ? x3d.lineOf(largest_line) : largest_line) + ", makes " +
                             one + ")"  // the diagnostic's own line is mapped to X3D's by X3dLines
                       : " (one instance of EXTERNPROTO " + largest + " makes " + one + ")";
  if (proto_nodes > kProtoBombNodes && proto_nodes > kMaxProtoNodesPerTextByte * static_cast<double>(bytes.size())) {
    ctx.diag->error(path, protos.declared_at.count(largest) ? protos.declared_at.at(largest) : 0,
                    "the PROTO instances of this file would expand its " + describeBytes(static_cast<double>(bytes.size())) +
                        " of text to about " + count + " nodes" + which + ", more than " +
                        std::to_string(static_cast<int>(kMaxProtoNodesPerTextByte)) +
                        " per byte of text: refused as an instancing bomb before parsing");
    return false;
  }
  if (!fitsMemoryBudget(proto_nodes * kBytesPerCoinNode, why)) {
    ctx.diag->error(path, protos.declared_at.count(largest) ? protos.declared_at.at(largest) : 0,
                    std::string("the PROTO instances of this file would make about ") + count + " nodes" + which +
                        "; parsing them " + why);
    return false;
  }
  const std::string itself = useInsideItsOwnDef(blanked, line, &back_references);
  if (!itself.empty()) {
    ctx.diag->error(path, line, "USE " + itself + " is inside the node DEF " + itself +
                                    " names: a node cannot contain itself (the scene would never end)");
    return false;
  }
  return true;
}

/// A Script field's USE of the Script itself or of a node around it, made NULL (an element
/// of a list: blanked) in `bytes` and `blanked`, lines kept, so that Coin's graph holds no
/// cycle: a node walk over the fields would go round it and the reference counts would
/// never free it. Nothing is lost for a tour: tourgen runs no scripts, and the scene the
/// Script stands in is the same.
void breakScriptBackReferences(const std::vector<ScriptBackReference>& back_references, std::string& bytes,
                               std::string& blanked) {
  for (const ScriptBackReference& r : back_references) {
    for (std::size_t i = r.begin; i < r.end; ++i)
      if (bytes[i] != '\n') bytes[i] = blanked[i] = ' ';
    if (!r.in_list) bytes.replace(r.begin, 4, "NULL"), blanked.replace(r.begin, 4, "NULL");
  }
}

/// What Coin cannot parse but a browser skips (unknown nodes and fields, EXTERNPROTOs
/// that are not here) blanked out of `bytes`, lines kept (vrml_lenient.h), and `blanked`
/// made again when anything went; what went is reported, to be said after the parse.
/// `first_line`: the file's header line.
LenientReport stripWhatCoinCannotParse(const std::string& path, const std::string& first_line, std::string& bytes,
                                       std::string& blanked, ReadContext& ctx) {
  LenientReport lenient;
  if (bytes.rfind("#VRML V2.0", 0) == 0 || bytes.rfind("#VRML V1.0 ascii", 0) == 0 ||
      (bytes.rfind("#Inventor V", 0) == 0 && first_line.find("ascii") != std::string::npos)) {
    const fs::path dir = fs::path(path).parent_path();
    // An EXTERNPROTO whose files lie outside the asset root is not found: the pass leaves it
    // out with its instances, and a warning names the URL.
    std::set<std::string> refused;
    const auto vocabulary = coinVocabulary(bytes.rfind("#VRML V2.0", 0) == 0, [&](const std::vector<std::string>& urls) {
      std::string outside;
      for (const std::string& url : urls) {
        const std::string local = localPathOfUrl(url, dir);
        if (local.empty()) continue;
        if (!ctx.root->contains(local)) {
          if (outside.empty()) outside = url;
          continue;
        }
        if (isFile(local)) return true;
      }
      if (!outside.empty() && refused.insert(outside).second)
        ctx.diag->warning(path, lineOfText(bytes, "\"" + outside + "\""),
                          ctx.root->outside("EXTERNPROTO", outside) + "; its instances are skipped");
      return false;
    });
    stripUnknownVrml(bytes, *vocabulary, kMaxVrmlNesting, lenient);
    if (!lenient.empty()) blanked = withoutCommentsAndStrings(bytes);
  }
  return lenient;
}

/// One error for `path`, unless a file read on its behalf (an EXTERNPROTO's) said what
/// went wrong already. False, for `return errorUnlessSaid(...)`.
bool errorUnlessSaid(ReadContext& ctx, const std::string& path, int line, const std::string& text) {
  if (!ctx.diag->hasErrors()) ctx.diag->error(path, line, text);
  return false;
}

/// Coin's messages on parsing `path`: its first error, or its first message when it read
/// nothing (`root` null), is the file's one error (false then); the rest are warnings, a
/// texture's at the line of `bytes` that names its image.
bool reportParseMessages(const std::vector<CoinMessage>& messages, const SoSeparator* root, const std::string& path,
                         const std::string& bytes, ReadContext& ctx) {
  for (const CoinMessage& m : messages)
    if (m.is_error || !root) return errorUnlessSaid(ctx, path, m.line, m.text);
  if (!root) return errorUnlessSaid(ctx, path, 0, "Coin3D could not read the file (no message given)");
  for (const CoinMessage& m : messages) {
    // A texture's message has no line: the line that names the image.
    int line = m.line;
    const std::size_t q = m.text.find('"');
    if (line == 0 && m.text.rfind("texture \"", 0) == 0 && q != std::string::npos)
      line = lineOfText(bytes, m.text.substr(q + 1, m.text.find('"', q + 1) - q - 1));
    ctx.diag->warning(path, line, m.text);
  }
  return true;
}

/// The checks of the graph Coin made from `path`, which it cannot generate triangles from
/// safely otherwise (vrml_validate.h, vrml_bounds.h); faces and polylines too short to
/// draw dropped with a warning. `blanked` and `short_face_line` as for checkIndexText().
/// False with one error.
bool checkParsedGraph(SoSeparator* root, const std::string& path, const std::string& blanked, int short_face_line,
                      ReadContext& ctx) {
  if (!validateVrmlGeometry(root, path, blanked, *ctx.diag)) return false;
  long sets = 0;
  if (const long dropped = dropShortFaces(root, sets))
    ctx.diag->warning(path, short_face_line,
                      "dropped " + std::to_string(dropped) + " face" + (dropped == 1 ? "" : "s") + " of fewer than 3 " +
                          "indices in " + std::to_string(sets) + " IndexedFaceSet" + (sets == 1 ? "" : "s") +
                          (short_face_line > 0 ? " (the first at this line)" : "") +
                          ": a face needs at least 3 vertices (an empty one, or one of 1 or 2, has no surface)");
  if (const long dropped = dropShortPolylines(root, sets))
    ctx.diag->warning(path, 0,
                      "dropped " + std::to_string(dropped) + " polyline" + (dropped == 1 ? "" : "s") +
                          " of fewer than 2 indices in " + std::to_string(sets) + " IndexedLineSet" +
                          (sets == 1 ? "" : "s") + ": a line needs at least 2 vertices");
  int which = -1;
  const std::string bad_grid = checkElevationGrids(root, which);
  if (!bad_grid.empty()) return errorUnlessSaid(ctx, path, lineOfNthToken(blanked, "ElevationGrid", which), bad_grid);
  std::string text_type;
  const std::string long_text = checkTextLengths(root, text_type, which);
  if (!long_text.empty()) return errorUnlessSaid(ctx, path, lineOfNthToken(blanked, text_type, which), long_text);
  return true;
}

/// Reads `path` and its Inlines; nullptr (one error in ctx.diag) on failure.
SoSeparator* readOne(const std::string& path, ReadContext& ctx) {
  std::string bytes;
  X3dTranslation x3d;
  X3dLines x3d_lines(*ctx.diag, path, x3d);
  if (!readVrmlText(path, ctx, bytes, x3d, x3d_lines)) return nullptr;
  std::string first_line;
  if (!headerOk(bytes, first_line)) {
    // Not quoted: the file may be anything a model names (/etc/shadow, a CI job's environment).
    ctx.diag->error(path, 1, "not a VRML97 file: the first line must be '#VRML V2.0 utf8'; the file holds " +
                                 describeWithoutQuoting(bytes) +
                                 (bytes.rfind("#VRML", 0) == 0 ? " under a VRML header of a version tourgen does not read"
                                                               : std::string(", not a model tourgen reads")));
    return nullptr;
  }
  std::string blanked = withoutCommentsAndStrings(bytes);
  std::vector<ScriptBackReference> back_references;
  if (!checkBeforeParsing(path, bytes, blanked, x3d, x3d_lines.active, ctx, back_references)) return nullptr;
  breakScriptBackReferences(back_references, bytes, blanked);
  const LenientReport lenient = stripWhatCoinCannotParse(path, first_line, bytes, blanked, ctx);
  if (ctx.stack.empty() && !x3d_lines.active) ctx.root_header = first_line;
  int short_face_line = 0;
  if (!checkIndexText(path, blanked, short_face_line, *ctx.diag)) return nullptr;  // before Coin cuts them to 32 bits
  MessageScope scope;
  SoInput in;
  in.setBuffer(bytes.data(), bytes.size());
  const FileBeingRead being_read(ctx, path);
  SoSeparator* root = nullptr;
  {
    // Coin looks for ImageTexture files in its search folders (it only checks them: the
    // prequalify hook keeps it from decoding); EXTERNPROTOs come back through onExternProto().
    const SearchFolder folder(fs::path(path).parent_path().string());
    root = SoDB::readAll(&in);
    if (root) ctx.keep.push_back(CoinRef(root));  // released with ctx, however the load ends
    if (g_vrml_parsed_hook) g_vrml_parsed_hook(path, root);
  }
  if (!reportParseMessages(scope.messages, root, path, bytes, ctx)) return nullptr;
  warnAboutSkipped(lenient, path, [&](int line) { return x3d_lines.active ? x3d.lineOf(line) : line; }, *ctx.diag);
  ctx.skipped_geometry_nodes += lenient.geometryNodes();
  if (!checkParsedGraph(root, path, blanked, short_face_line, ctx)) return nullptr;
  ctx.text_bytes += static_cast<double>(bytes.size());
  ctx.x3d_names.insert(x3d.names.renamed().begin(), x3d.names.renamed().end());
  collectRouteStatements(path, blanked, [&](int line) { return x3d_lines.active ? x3d.lineOf(line) : line; }, ctx.routes);

  resolveTextureUrls(root, path, bytes, *ctx.root, *ctx.diag);
  warnAboutPixelTextures(root, path, blanked, [&](int line) { return x3d_lines.active ? x3d.lineOf(line) : line; },
                         *ctx.diag);
  return resolveInlines(root, path, bytes, ctx) ? root : nullptr;
}

/// Coin's EXTERNPROTO hook: finds the PROTO in a local file relative to the file being
/// read. (Coin's own fetch passes the URL to a printf-style format when the file is
/// missing — a URL with "%s" in it crashed it — and looks in the working folder.)
SoProto* onExternProto(SoInput* in, const SbString* urls, const int num_urls, void* closure) {
  ReadContext& ctx = *static_cast<ReadContext*>(closure);
  const std::string including = ctx.paths.empty() ? std::string() : ctx.paths.back();
  const fs::path dir = fs::path(including).parent_path();
  SbString where;
  in->getLocationString(where);
  const int line = lineOf(where.getString());
  std::string tried;
  for (int u = 0; u < num_urls; ++u) {
    std::string url = urls[u].getString();
    std::string name;
    const std::size_t hash = url.find('#');
    if (hash != std::string::npos) name = url.substr(hash + 1);
    const std::string local = localPathOfUrl(url, dir);  // drops the #fragment
    tried += (tried.empty() ? "" : ", ") + quoteUserText(url);
    if (local.empty()) continue;
    if (!ctx.root->contains(local)) {  // the lenient pass left such EXTERNPROTOs out already
      ctx.diag->error(including, line, ctx.root->outside("EXTERNPROTO", url));
      return nullptr;
    }
    if (!isFile(local)) continue;
    const std::string canonical = canonicalPath(local);
    if (std::find(ctx.stack.begin(), ctx.stack.end(), canonical) != ctx.stack.end()) {
      ctx.diag->error(including, line, "EXTERNPROTO " + quoteUserText(url) + " refers back to a file being read (a cycle)");
      return nullptr;
    }
    SoSeparator* root = readOne(local, ctx);
    if (!root) return nullptr;  // readOne said why
    for (SoNode* n : nodesOfType(root, SoProto::getClassTypeId())) {
      auto* proto = static_cast<SoProto*>(n);
      if (name.empty() || name == proto->getProtoName().getString()) return proto;
    }
    ctx.diag->error(including, line, "EXTERNPROTO " + quoteUserText(url) + ": " + local + " has no PROTO" +
                                         (name.empty() ? std::string() : " named " + quoteUserText(name)));
    return nullptr;
  }
  ctx.diag->error(including, line, "EXTERNPROTO file " + tried + " not found (looked relative to " +
                                       (dir.empty() ? std::string(".") : dir.string()) + ")");
  return nullptr;
}


}  // namespace

bool loadVrmlFile(const std::string& path, const AssetRoot& asset_root, Scene& scene, Diagnostics& diag) {
  initCoin();
  ReadContext ctx;  // holds the roots until the walk below is done
  ctx.diag = &diag;
  ctx.root = &asset_root;
  SoSeparator* root = nullptr;
  {
    const ExternProtoHook hook(ctx);
    const ReadingScope reading(ctx);
    root = readOne(path, ctx);
  }
  if (!root) return false;

  const std::string& h = ctx.root_header;
  scene.format = h == "X3D"                        ? "X3D"
                 : h.rfind("#Inventor", 0) == 0 ? "Open Inventor"
                 : h.rfind("#VRML V1.0", 0) == 0 ? "VRML 1.0"
                                                 : "VRML97";
  scene.skipped_geometry_nodes = ctx.skipped_geometry_nodes;

  // Bounded work: the triangles the walk would make, counted over the graph before it runs.
  const double estimate_triangles = estimateTriangles(root);
  {
    std::string why;
    char count[64];
    std::snprintf(count, sizeof count, "%.3g", estimate_triangles);
    if (estimate_triangles > kDefUseBombTriangles && estimate_triangles > kMaxTrianglesPerTextByte * ctx.text_bytes) {
      diag.error(path, 0, std::string("the model's DEF/USE and PROTO instances would expand its ") +
                              describeBytes(ctx.text_bytes) + " of text to about " + count +
                              " triangles (more than " + std::to_string(static_cast<int>(kMaxTrianglesPerTextByte)) +
                              " per byte: a real model stays below 100); refused as an instancing bomb");
      return false;
    }
    if (!fitsMemoryBudget(estimate_triangles * kBytesPerTriangle, why)) {
      diag.error(path, 0, std::string("the model would make about ") + count + " triangles, which " + why);
      return false;
    }
  }
  const VrmlAnimation animation = extractVrmlAnimation(root, ctx.routes, path, diag);
  walkVrmlGraph(root, path, scene, diag, &animation);
  // Objects named by a DEF the X3D translation renamed take their X3D name back. (A name
  // of another file, in its Inline, that reads as a renamed one would take it too: the
  // renamings end in '_' and a number or hold '_' where the X3D name has a character
  // VRML97 lacks, which other files rarely name so.)
  if (!ctx.x3d_names.empty()) {
    auto x3dName = [&](std::string& name) {
      if (auto it = ctx.x3d_names.find(name); it != ctx.x3d_names.end()) name = it->second;
    };
    for (SceneObject& o : scene.objects) x3dName(o.name);
    AnimationSet& a = scene.animation;  // the animation's names too, for its messages
    for (AnimClock& c : a.clocks) x3dName(c.name);
    for (AnimCurve& c : a.curves) x3dName(c.name);
    for (AnimNode& n : a.nodes) x3dName(n.name);
    for (AnimSwitch& w : a.switches) x3dName(w.name);
  }
  return true;
}

}  // namespace tourgen

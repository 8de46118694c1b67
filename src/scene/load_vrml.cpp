// VRML97 (and Open Inventor) front end over Coin3D.
// Coin parses the file (SoDB::readAll); we resolve Inline nodes ourselves so that URLs
// are taken relative to the including file and cycles are caught, then walk the graph
// with SoCallbackAction, whose triangle callback hands us every generated triangle
// with its model matrix and material.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <Inventor/SbMatrix.h>
#include <Inventor/SbRotation.h>
#include <Inventor/SoDB.h>
#include <functional>
#include <Inventor/SbImage.h>
#include <Inventor/SoInput.h>
#include <Inventor/SoPath.h>
#include <Inventor/SoPrimitiveVertex.h>
#include <Inventor/VRMLnodes/SoVRMLAppearance.h>
#include <Inventor/VRMLnodes/SoVRMLBackground.h>
#include <Inventor/VRMLnodes/SoVRMLNavigationInfo.h>
#include <Inventor/VRMLnodes/SoVRMLDirectionalLight.h>
#include <Inventor/VRMLnodes/SoVRMLImageTexture.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedLineSet.h>
#include <Inventor/VRMLnodes/SoVRMLInline.h>
#include <Inventor/VRMLnodes/SoVRMLBox.h>
#include <Inventor/VRMLnodes/SoVRMLCone.h>
#include <Inventor/VRMLnodes/SoVRMLCylinder.h>
#include <Inventor/VRMLnodes/SoVRMLElevationGrid.h>
#include <Inventor/VRMLnodes/SoVRMLExtrusion.h>
#include <Inventor/VRMLnodes/SoVRMLIndexedFaceSet.h>
#include <Inventor/VRMLnodes/SoVRMLPointLight.h>
#include <Inventor/VRMLnodes/SoVRMLSphere.h>
#include <Inventor/VRMLnodes/SoVRMLPointSet.h>
#include <Inventor/VRMLnodes/SoVRMLShape.h>
#include <Inventor/VRMLnodes/SoVRMLSpotLight.h>
#include <Inventor/VRMLnodes/SoVRMLText.h>
#include <Inventor/VRMLnodes/SoVRMLTexture.h>
#include <Inventor/VRMLnodes/SoVRMLViewpoint.h>
#include <Inventor/actions/SoCallbackAction.h>
#include <Inventor/actions/SoGetPrimitiveCountAction.h>
#include <Inventor/fields/SoMFNode.h>
#include <Inventor/fields/SoSFNode.h>
#include <Inventor/lists/SoFieldList.h>
#include <Inventor/misc/SoChildList.h>
#include <Inventor/errors/SoDebugError.h>
#include <Inventor/errors/SoReadError.h>
#include <Inventor/misc/SoProto.h>
#include <Inventor/misc/SoProtoInstance.h>
#include <Inventor/lists/SbStringList.h>
#include <Inventor/nodes/SoFile.h>
#include <Inventor/nodes/SoTexture2.h>
#include <Inventor/nodes/SoSeparator.h>
#include <Inventor/nodes/SoShape.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>
#include <string_view>
#include <utility>
#include <vector>

#include "loaders.h"
#include "scene_builder.h"
#include "tourgen/base/limits.h"
#include "tourgen/base/regular_file.h"
#include "coin_vocabulary.h"
#include "references.h"
#include "vrml_bounds.h"
#include "vrml_lenient.h"
#include "vrml_validate.h"
#include "vrml_tokens.h"
#include "x3d_classic.h"
#include "x3d_translate.h"
#include "vrml_walk.h"

namespace fs = std::filesystem;

namespace tourgen {

void (*g_vrml_parsed_hook)(const std::string& path, SoNode* root) = nullptr;

bool readFileMaybeGzip(const std::string& path, std::string& bytes, std::string& why) {
  // Opened without waiting, and read only as a regular file: a FIFO or a device put where
  // a model's file was would block the reader until its timeout (/dev/zero: for ever).
  const RegularFile file = openRegularFile(path);
  if (file.fd < 0) {
    why = whyNotOpened(file);
    return false;
  }
  const int fd = file.fd;
  const double packed = static_cast<double>(file.size_bytes);
  gzFile f = gzdopen(fd, "rb");  // reads plain files unchanged; closes fd
  if (!f) {
    why = "cannot read it (zlib)";
    ::close(fd);
    return false;
  }
  const bool compressed = gzdirect(f) == 0;
  bytes.clear();
  char buf[1 << 16];
  for (;;) {
    int n = gzread(f, buf, sizeof buf);
    if (n < 0) {
      int err = 0;
      why = gzerror(f, &err);
      gzclose(f);
      return false;
    }
    if (n == 0) {
      int err = Z_OK;
      gzerror(f, &err);
      if (compressed && err == Z_BUF_ERROR) {  // the stream ended before its end marker
        why = "the compressed data is cut short (an incomplete copy or download?)";
        gzclose(f);
        return false;
      }
      break;
    }
    bytes.append(buf, static_cast<std::size_t>(n));
    const double unpacked = static_cast<double>(bytes.size());
    if (compressed && unpacked > kMinGzipBombBytes && unpacked > kMaxGzipRatio * packed) {
      why = "it unpacks to more than " + std::to_string(static_cast<int>(kMaxGzipRatio)) + " times its " +
            describeBytes(packed) + " (a real .wrz packs 5 to 20 times): refused as a compression bomb";
      gzclose(f);
      return false;
    }
    std::string budget;
    if (compressed && !fitsMemoryBudget(unpacked * kParseBytesPerTextByte, budget)) {
      why = "unpacked beyond " + describeBytes(unpacked) + ", reading it " + budget;
      gzclose(f);
      return false;
    }
  }
  gzclose(f);
  return true;
}

namespace {

// ---- Coin's messages ---------------------------------------------------------------

struct CoinMessage {
  bool is_error;
  int line;
  std::string text;
};

std::vector<CoinMessage>* g_messages = nullptr;  // Coin's handlers are global

/// The number after blanks at s[i], when there is one and it fits an int.
bool numberAfterBlanks(const std::string& s, std::size_t i, int& out) {
  const std::size_t start = i;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  if (i == start) return false;
  long long v = 0;
  std::size_t digits = 0;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, ++digits)
    if (v <= INT_MAX) v = 10 * v + (s[i] - '0');  // stops growing once too big
  if (digits == 0 || v > INT_MAX) return false;
  out = static_cast<int>(v);
  return true;
}

/// The line Coin names in its text: its "Occurred at line N", else the first "line N";
/// 0 when none fits an int. By hand, not with std::regex or std::stoi: Coin quotes the
/// file's own text (a File node's name), which may be of any length (the regex recursed
/// once per character) or read "line 99999999999" (std::stoi threw).
int lineOf(const std::string& s) {
  int line = 0;
  const char* kOccurred = "Occurred at line";
  const std::size_t occurred = s.rfind(kOccurred);
  if (occurred != std::string::npos && numberAfterBlanks(s, occurred + std::strlen(kOccurred), line)) return line;
  for (std::size_t at = s.find("line"); at != std::string::npos; at = s.find("line", at + 1))
    if (numberAfterBlanks(s, at + 4, line)) return line;
  return 0;
}

/// Coin's text minus its "Coin read error: " prefix and location suffix; its
/// "Could not find 'X' in any of the following directories …" said shortly.
std::string cleanCoinText(std::string s) {
  const std::string not_found = "Could not find '", in_dirs = "' in any of the following directories";
  const std::size_t name_at = s.find(not_found);
  const std::size_t name_end = name_at == std::string::npos ? name_at : s.find(in_dirs, name_at + not_found.size());
  if (name_end != std::string::npos)
    return "file " + quoteUserText(s.substr(name_at + not_found.size(), name_end - name_at - not_found.size())) +
           " not found (looked relative to the including file's folder); fix the URL or add the file";
  for (const char* prefix : {"Coin read error: ", "Coin error in ", "Coin warning in "}) {
    if (s.rfind(prefix, 0) == 0) s.erase(0, std::strlen(prefix));
  }
  std::size_t occ = s.find("Occurred at line");
  if (occ != std::string::npos) s.erase(occ);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  for (char& c : s)
    if (c == '\n' || c == '\t') c = ' ';
  return s;
}

void onCoinReadError(const SoError* error, void*) {
  if (!g_messages) return;
  std::string s = error->getDebugString().getString();
  // A missing image is not a read error for us: resolveTextureUrls() warns about it.
  if (s.find("Could not read texture file") != std::string::npos) return;
  g_messages->push_back({true, lineOf(s), cleanCoinText(s)});
}

void onCoinDebugError(const SoError* error, void*) {
  if (!g_messages) return;
  std::string s = error->getDebugString().getString();
  bool is_error = false;
  if (error->isOfType(SoDebugError::getClassTypeId()))
    is_error = static_cast<const SoDebugError*>(error)->getSeverity() == SoDebugError::ERROR;
  // An image a VRML 1.0 / Inventor texture names that is missing or unreadable: the model
  // is drawn without it, as for a VRML97 ImageTexture (resolveTextureUrls()).
  if (s.find("SbImage::readFile") != std::string::npos) {
    // "SbImage::readFile(): couldn't find 'NAME'." (or another complaint about 'NAME')
    const std::size_t r = s.rfind('\''), q = r == std::string::npos || r == 0 ? std::string::npos : s.rfind('\'', r - 1);
    const std::string image = q == std::string::npos ? std::string() : s.substr(q + 1, r - q - 1);
    g_messages->push_back({false, lineOf(s),
                           image.empty() ? cleanCoinText(s) + " (the model is drawn without this texture)"
                                         : "texture " + quoteUserText(image) +
                                               (s.find("couldn't find") != std::string::npos ? " not found" : " unreadable") +
                                               "; the model is drawn without it"});
    return;
  }
  g_messages->push_back({is_error, lineOf(s), cleanCoinText(s)});
}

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
  SoReadError::setHandlerCallback(onCoinReadError, nullptr);
  SoDebugError::setHandlerCallback(onCoinDebugError, nullptr);
  SoError::setHandlerCallback(onCoinDebugError, nullptr);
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

/// RAII: collect Coin's messages while reading one file.
struct MessageScope {
  std::vector<CoinMessage> messages;
  std::vector<CoinMessage>* previous;
  MessageScope() : previous(g_messages) { g_messages = &messages; }
  ~MessageScope() { g_messages = previous; }
};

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

/// Reads `path` and its Inlines; nullptr (one error in ctx.diag) on failure.
/// VRML text with its comments and strings blanked to spaces (newlines kept, so lines
/// still count): what the pre-checks below scan.
std::string withoutCommentsAndStrings(std::string t) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '#') {
      while (i < t.size() && t[i] != '\n') t[i++] = ' ';
    } else if (t[i] == '"') {
      t[i++] = ' ';
      for (; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] == '\\' && i + 1 < t.size()) t[i++] = ' ';
        if (t[i] != '\n') t[i] = ' ';
      }
      if (i < t.size()) t[i] = ' ';
    }
  }
  return t;
}

/// The line where the nesting of { } and [ ] in blanked VRML text first goes beyond
/// `limit` (0 when it does not). Coin's parser recurses once per level: 10,000 nested
/// Transforms overflow its stack, so deeper files are refused before it sees them (real
/// models stay far below: the demo factory nests 20 deep, the external models of ../shared
/// at most 13).
constexpr int kMaxVrmlNesting = 2000;
int lineBeyondNesting(const std::string& t, int limit) {
  int depth = 0, line = 1;
  for (const char c : t) {
    if (c == '\n') ++line;
    else if (c == '{' || c == '[') {
      if (++depth > limit) return line;
    } else if (c == '}' || c == ']') {
      depth = std::max(0, depth - 1);
    }
  }
  return 0;
}

/// A node that contains a USE of itself (DEF A Group { children USE A }) makes the scene
/// graph a cycle, and Coin's traversal never ends. Returns the name and sets the line of
/// the first such USE, "" when there is none. `t` is blanked text
/// (withoutCommentsAndStrings); a name is any run of characters other than blanks, commas
/// and brackets, as VRML97's names are.
std::string useInsideItsOwnDef(const std::string& t, int& line_out) {
  // A USE names the latest DEF of that name (a name may be DEF'd again, even inside
  // itself: Castle's graz.wrl); it is a cycle only when that DEF's node is still open.
  // Words are views of the text: only DEF and USE names are kept (a file is mostly numbers).
  struct Open {
    std::string_view name;
    long serial;  // which DEF of the name
    int depth;    // its brace depth
  };
  std::vector<Open> open;
  std::map<std::string_view, long> latest;  // name -> serial of its latest DEF
  long serials = 0;
  std::string_view pending;                 // a DEF name whose '{' is still to come
  int depth = 0, line = 1;
  std::string_view previous;                // the word before this one
  const std::string_view text(t);
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c == '{') {
      ++depth;
      if (!pending.empty()) open.push_back({pending, latest[pending], depth}), pending = {};
    } else if (c == '}') {
      if (!open.empty() && open.back().depth == depth) open.pop_back();
      --depth;
    }
    if (std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == '{' || c == '}' || c == '[' || c == ']') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) && text[j] != ',' && text[j] != '{' &&
           text[j] != '}' && text[j] != '[' && text[j] != ']')
      ++j;
    const std::string_view word = text.substr(i, j - i);
    if (previous == "DEF") {
      pending = word;
      latest[word] = ++serials;
    }
    if (previous == "USE") {
      auto it = latest.find(word);
      if (it != latest.end())
        for (const Open& o : open)
          if (o.name == word && o.serial == it->second) {
            line_out = line;
            return std::string(word);
          }
    }
    previous = word;
    i = j;
  }
  return "";
}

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

ProtoUses protoUses(const std::string& t) {
  // Its words and braces.
  struct Tok {
    std::string text;
    int line;
  };
  std::vector<Tok> toks;
  int line = 1;
  auto idStart = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  auto idChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') ++line;
    else if (c == '{' || c == '}' || c == '[' || c == ']') toks.push_back({std::string(1, c), line});
    else if (idStart(c)) {
      std::size_t j = i;
      while (j < t.size() && idChar(t[j])) ++j;
      toks.push_back({t.substr(i, j - i), line});
      i = j - 1;
    }
  }
  ProtoUses out;
  // Where each PROTO's declaration ends (the token after its body's '}'), by its start.
  std::map<std::size_t, std::size_t> span_end;
  for (std::size_t k = 0; k + 1 < toks.size(); ++k) {
    if (toks[k].text != "PROTO") continue;
    const std::string name = toks[k + 1].text;
    std::size_t m = k + 2;
    int depth = 0;
    // The interface [ … ] (its SFNode defaults count as the PROTO's), then the body { … }.
    std::map<std::string, double> used;
    for (; m < toks.size(); ++m) {
      if (toks[m].text == "[") ++depth;
      else if (toks[m].text == "]" && --depth == 0) break;
      else if (m + 1 < toks.size() && toks[m + 1].text == "{") used[toks[m].text] += 1;
    }
    if (m + 1 >= toks.size() || toks[m + 1].text != "{") continue;
    depth = 0;
    std::size_t q = m + 1;
    for (; q < toks.size(); ++q) {
      if (toks[q].text == "{") ++depth;
      else if (toks[q].text == "}" && --depth == 0) break;
      else if (q + 1 < toks.size() && toks[q + 1].text == "{" && toks[q].text != "PROTO") used[toks[q].text] += 1;
    }
    out.uses[name] = std::move(used);
    out.declared_at.emplace(name, toks[k].line);
    span_end[k] = q + 1;
  }
  for (std::size_t k = 0; k < toks.size(); ++k) {
    auto span = span_end.find(k);
    if (span != span_end.end()) {
      k = span->second - 1;  // past this PROTO (and those nested in it)
      continue;
    }
    if (k + 1 < toks.size() && toks[k + 1].text == "{" && toks[k].text != "PROTO") out.top[toks[k].text] += 1;
  }
  return out;
}

/// A PROTO whose body instantiates itself, directly or through other PROTOs of the file,
/// makes Coin recurse until it crashes. Returns the cycle as text ("A -> B -> A") and the
/// line of its first PROTO, "" when there is none.
std::string protoCycle(const ProtoUses& p, int& line_out) {
  // A cycle among the PROTOs (depth-first, colours).
  std::map<std::string, int> colour;  // 0 new, 1 on the path, 2 done
  std::vector<std::string> path;
  std::string found;
  std::function<bool(const std::string&)> visit = [&](const std::string& v) -> bool {
    colour[v] = 1;
    path.push_back(v);
    for (const auto& [w, count] : p.uses.at(v)) {
      if (!p.uses.count(w)) continue;  // a built-in node type
      if (colour[w] == 1) {
        const auto from = std::find(path.begin(), path.end(), w);
        for (auto it = from; it != path.end(); ++it) found += *it + " -> ";
        found += w;
        line_out = p.declared_at.at(w);
        return true;
      }
      if (colour[w] == 0 && visit(w)) return true;
    }
    path.pop_back();
    colour[v] = 2;
    return false;
  };
  for (const auto& [name, used] : p.uses)
    if (colour[name] == 0 && visit(name)) return found;
  return "";
}

/// The nodes Coin creates for the file's PROTO instances when it parses it [count]:
/// each instance copies its PROTO's body, and a body's instances of other PROTOs copy
/// theirs (nested PROTOs multiply: 10 instances a level over 9 levels are 10^9 nodes from
/// 400 bytes). Counted from the text, before parsing. `p` has no cycle (protoCycle()).
/// `largest`/`largest_nodes` name the PROTO whose one instance expands most.
double protoExpansionNodes(const ProtoUses& p, const std::map<std::string, double>& external, std::string& largest,
                           double& largest_nodes) {
  std::map<std::string, double> nodes;  // PROTO -> nodes one instance creates
  auto instanceNodes = [&](const std::string& type) -> double {  // what one instance of `type` adds below itself
    auto it = nodes.find(type);
    if (it != nodes.end()) return it->second;
    auto e = external.find(type);
    return e != external.end() ? e->second : 0.0;
  };
  // Post-order without recursion (a file may chain thousands of PROTOs).
  for (const auto& [name, used] : p.uses) {
    std::vector<std::pair<std::string, bool>> stack{{name, false}};
    while (!stack.empty()) {
      auto [v, expanded] = stack.back();
      if (nodes.count(v)) {
        stack.pop_back();
        continue;
      }
      const auto& uses = p.uses.at(v);
      if (!expanded) {
        stack.back().second = true;
        for (const auto& [w, count] : uses)
          if (p.uses.count(w) && !nodes.count(w)) stack.push_back({w, false});
        continue;
      }
      stack.pop_back();
      double sum = 0;
      for (const auto& [w, count] : uses) sum += count * (1 + instanceNodes(w));
      nodes[v] = sum;
    }
  }
  largest_nodes = 0;
  for (const auto& [name, n] : nodes)
    if (n > largest_nodes) largest = name, largest_nodes = n;
  for (const auto& [name, n] : external)
    if (n > largest_nodes) largest = name, largest_nodes = n;
  double total = 0;
  for (const auto& [type, count] : p.top) total += count * instanceNodes(type);
  return total;
}

/// The nodes one instance of each EXTERNPROTO of the file `bytes` (at `path`) creates,
/// counted from the text of the file its first usable URL names (as protoExpansionNodes()
/// counts a PROTO of the file itself), so that nested PROTOs in another file multiply in
/// the estimate too. A URL outside the asset root, not a regular file or unreadable counts
/// nothing here (the reader skips or refuses it). EXTERNPROTOs of that file count as plain
/// nodes (one level of files is followed).
std::map<std::string, double> externProtoNodes(const std::string& bytes, const std::string& path, const AssetRoot& root) {
  std::map<std::string, double> out;
  if (bytes.find("EXTERNPROTO") == std::string::npos) return out;
  const fs::path dir = fs::path(path).parent_path();
  vrml_text::Lexer lex(bytes);
  for (vrml_text::Token t = lex.next(); t.kind != vrml_text::Token::End && t.kind != vrml_text::Token::Bad; t = lex.next()) {
    if (t.kind != vrml_text::Token::Word || t.text != "EXTERNPROTO") continue;
    const vrml_text::Token name = lex.next();
    if (name.kind != vrml_text::Token::Word || lex.peek().kind != vrml_text::Token::LBracket) continue;
    for (int depth = 0;;) {  // the interface [ … ]
      const vrml_text::Token i = lex.next();
      if (i.kind == vrml_text::Token::End || i.kind == vrml_text::Token::Bad) return out;
      if (i.kind == vrml_text::Token::LBracket) ++depth;
      else if (i.kind == vrml_text::Token::RBracket && --depth == 0) break;
    }
    std::vector<std::string> urls;
    if (lex.peek().kind == vrml_text::Token::String) {
      urls.push_back(lex.next().text);
    } else if (lex.peek().kind == vrml_text::Token::LBracket) {
      lex.next();
      while (lex.peek().kind == vrml_text::Token::String) urls.push_back(lex.next().text);
    }
    for (const std::string& url : urls) {
      const std::string local = localPathOfUrl(url, dir);
      if (local.empty() || !root.contains(local) || !notARegularFile(local).empty()) continue;
      std::string text, why;
      if (!readFileMaybeGzip(local, text, why)) break;
      const ProtoUses theirs = protoUses(withoutCommentsAndStrings(text));
      const std::size_t hash = url.find('#');
      std::string wanted = hash == std::string::npos ? std::string() : url.substr(hash + 1);
      if (wanted.empty() && !theirs.declared_at.empty()) {  // the first PROTO of the file
        int first_line = INT_MAX;
        for (const auto& [proto, line] : theirs.declared_at)
          if (line < first_line) first_line = line, wanted = proto;
      }
      ProtoUses one = theirs;
      one.top.clear();
      one.top[wanted] = 1;
      std::string unused;
      double unused_nodes = 0;
      if (theirs.uses.count(wanted)) out[name.text] = protoExpansionNodes(one, {}, unused, unused_nodes);
      break;
    }
  }
  return out;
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
  std::stable_sort(said.begin(), said.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [line, text] : said) diag.warning(path, line, text);
}

SoSeparator* readOne(const std::string& path, ReadContext& ctx) {
  std::string bytes, why;
  if (!readFileMaybeGzip(path, bytes, why)) {
    ctx.diag->error(path, 0, "cannot read the file (" + why + ")");
    return nullptr;
  }
  if (bytes.empty()) {
    ctx.diag->error(path, 0, "the file is empty; a VRML97 file starts with '#VRML V2.0 utf8'");
    return nullptr;
  }
  // X3D's classic encoding: rewritten as its XML encoding first (x3d_classic.h), each node
  // on its classic line.
  // A .x3dv that says "#VRML V2.0 utf8" is read as the VRML97 it is.
  const bool classic = looksLikeX3dClassic(bytes) || (isX3dClassicPath(path) && bytes.compare(0, 5, "#VRML") != 0);
  if (classic) {
    std::string xml;
    if (!classicToX3dXml(bytes, path, kMaxVrmlNesting / 2, xml, *ctx.diag)) return nullptr;
    bytes.swap(xml);
  }
  // X3D's XML encoding: translated into VRML97 text first (x3d_translate.h), then read as
  // a .wrl is; every message this file gets from here on names its X3D line.
  X3dTranslation x3d;
  X3dLines x3d_lines(*ctx.diag, path, x3d);
  if (classic || isX3dXmlPath(path) || looksLikeX3dXml(bytes)) {
    if (!translateX3dXml(bytes, path, kMaxVrmlNesting / 2, x3d, *ctx.diag)) return nullptr;  // 2 levels each
    bytes.swap(x3d.vrml);
    x3d_lines.active = true;
    // The front end's own warnings name X3D lines: said before the remapping starts.
    for (const auto& [type, s] : x3d.skipped) {
      auto g = x3d.skipped_geometry.find(type);
      const int in_shape = g == x3d.skipped_geometry.end() ? 0 : g->second.count;
      ctx.skipped_geometry_nodes += in_shape;
      if (in_shape > 0)
        ctx.diag->warning(path, g->second.first_line,
                          "skipped " + std::to_string(in_shape) + " <" + type + "> geometry node" + (in_shape == 1 ? "" : "s") +
                              ", first at line " + std::to_string(g->second.first_line) +
                              ": the X3D front end does not read this node type, so the model lacks " +
                              (in_shape == 1 ? "its" : "their") + " triangles");
      if (s.count > in_shape)
        ctx.diag->warning(path, s.first_line,
                          "skipped " + std::to_string(s.count - in_shape) + " <" + type + "> node" +
                              (s.count - in_shape == 1 ? "" : "s") + " (first at line " + std::to_string(s.first_line) +
                              "): the X3D front end does not read " + (s.count - in_shape == 1 ? "it" : "them") + " yet");
    }
    for (const auto& [key, s] : x3d.ignored)
      ctx.diag->warning(path, s.first_line,
                        "ignored field " + key.second + " on " + key.first + " " +
                            (s.count == 1 ? std::string("once") : std::to_string(s.count) + " times") + ", first at line " +
                            std::to_string(s.first_line) + " (not an X3D field of " + key.first + ")");
    x3d_lines.from = ctx.diag->items().size();
    if (ctx.stack.empty()) ctx.root_header = "X3D";
  }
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
  if (const int deep = lineBeyondNesting(blanked, kMaxVrmlNesting)) {
    ctx.diag->error(path, deep, "nodes nest more than " + std::to_string(kMaxVrmlNesting) +
                                    " levels deep here (braces and brackets); tourgen refuses such files before "
                                    "parsing them (the parser would run out of stack); flatten the hierarchy");
    return nullptr;
  }
  {
    int line = 0;
    const ProtoUses protos = protoUses(blanked);
    const std::string cycle = protoCycle(protos, line);
    if (!cycle.empty()) {
      ctx.diag->error(path, line, "PROTO " + cycle + " instantiates itself; the parser would recurse without end");
      return nullptr;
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
                               std::to_string(x3d_lines.active ? x3d.lineOf(largest_line) : largest_line) + ", makes " +
                               one + ")"  // the diagnostic's own line is mapped to X3D's by X3dLines
                         : " (one instance of EXTERNPROTO " + largest + " makes " + one + ")";
    if (proto_nodes > kProtoBombNodes && proto_nodes > kMaxProtoNodesPerTextByte * static_cast<double>(bytes.size())) {
      ctx.diag->error(path, protos.declared_at.count(largest) ? protos.declared_at.at(largest) : 0,
                      "the PROTO instances of this file would expand its " + describeBytes(static_cast<double>(bytes.size())) +
                          " of text to about " + count + " nodes" + which + ", more than " +
                          std::to_string(static_cast<int>(kMaxProtoNodesPerTextByte)) +
                          " per byte of text: refused as an instancing bomb before parsing");
      return nullptr;
    }
    if (!fitsMemoryBudget(proto_nodes * kBytesPerCoinNode, why)) {
      ctx.diag->error(path, protos.declared_at.count(largest) ? protos.declared_at.at(largest) : 0,
                      std::string("the PROTO instances of this file would make about ") + count + " nodes" + which +
                          "; parsing them " + why);
      return nullptr;
    }
    const std::string itself = useInsideItsOwnDef(blanked, line);
    if (!itself.empty()) {
      ctx.diag->error(path, line, "USE " + itself + " is inside the node DEF " + itself +
                                      " names: a node cannot contain itself (the scene would never end)");
      return nullptr;
    }
  }
  // What Coin cannot parse but a browser skips (unknown nodes and fields, EXTERNPROTOs
  // that are not here) is blanked first, lines kept (vrml_lenient.h); said after the parse.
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

  auto fail = [&](int line, const std::string& text) -> SoSeparator* {
    // A file read on our behalf (an EXTERNPROTO's) may have said what went wrong already.
    if (!ctx.diag->hasErrors()) ctx.diag->error(path, line, text);
    return nullptr;
  };
  for (const CoinMessage& m : scope.messages)
    if (m.is_error || !root) return fail(m.line, m.text);
  if (!root) return fail(0, "Coin3D could not read the file (no message given)");
  for (const CoinMessage& m : scope.messages) {
    // A texture's message has no line: the line that names the image.
    int line = m.line;
    const std::size_t q = m.text.find('"');
    if (line == 0 && m.text.rfind("texture \"", 0) == 0 && q != std::string::npos)
      line = lineOfText(bytes, m.text.substr(q + 1, m.text.find('"', q + 1) - q - 1));
    ctx.diag->warning(path, line, m.text);
  }
  warnAboutSkipped(lenient, path, [&](int line) { return x3d_lines.active ? x3d.lineOf(line) : line; }, *ctx.diag);
  ctx.skipped_geometry_nodes += lenient.geometryNodes();
  if (!validateVrmlGeometry(root, path, blanked, *ctx.diag)) return nullptr;
  {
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
  }
  {
    int which = -1;
    const std::string bad_grid = checkElevationGrids(root, which);
    if (!bad_grid.empty()) return fail(lineOfNthToken(blanked, "ElevationGrid", which), bad_grid);
    std::string text_type;
    const std::string long_text = checkTextLengths(root, text_type, which);
    if (!long_text.empty()) return fail(lineOfNthToken(blanked, text_type, which), long_text);
  }
  ctx.text_bytes += static_cast<double>(bytes.size());

  resolveTextureUrls(root, path, bytes, *ctx.root, *ctx.diag);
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

// ---- Walking the graph ------------------------------------------------------------

struct WalkContext {
  Scene* scene = nullptr;
  SceneBuilder* builder = nullptr;
  // Current shape
  uint32_t object_id = 0;
  std::string texture_file;
  int last_material_index = -1;
  uint32_t last_material_id = 0;
  uint64_t shape_triangles = 0;
  const SoNode* shape = nullptr;
  SbMatrix normal_matrix;
  bool textured = false;
  bool one_sided = false;  // only the front need be drawn (Scene::one_sided)
  // Objects keyed by the path to their named node (USE'd instances are separate objects).
  // Coin's paths stop at an Inline, so an inlined part is named by the node placing it.
  std::unordered_map<std::string, uint32_t> object_of_path;
  // Skips, for the warnings
  std::map<std::string, uint64_t> skipped_shapes;   // type -> shapes without triangles
  uint64_t line_segments = 0, points = 0;
  std::set<std::string> line_types, point_types;
  // Face sets given face normals by flattenOverSharedNormals(): still one-sided when solid.
  std::set<const SoNode*> flattened;
};

void finishShape(WalkContext& w) {
  if (w.shape && w.shape_triangles == 0) {
    const SoNode* s = w.shape;
    // Lines and points are counted by their own callbacks.
    if (!s->isOfType(SoVRMLIndexedLineSet::getClassTypeId()) &&
        !s->isOfType(SoVRMLPointSet::getClassTypeId()))
      ++w.skipped_shapes[s->getTypeId().getName().getString()];
  }
  w.shape = nullptr;
  w.shape_triangles = 0;
}

std::string nodeTypeName(const SoNode* n) {
  std::string t = n->getTypeId().getName().getString();
  if (t.rfind("VRML", 0) == 0) t.erase(0, 4);
  return t;
}

uint32_t objectForPath(WalkContext& w, const SoPath* path) {
  // The nearest named node on the *public* path names the object (SoPath, not
  // SoFullPath: the hidden parts — a Shape's geometry, an Inline's loaded file, a
  // PROTO's body — are left out, so an inlined or PROTO part is named by the node
  // that places it in this file: "Press_1", not the "Frame" inside the PROTO).
  int named = -1;
  for (int i = path->getLength() - 1; i >= 0 && named < 0; --i) {
    const SoNode* n = path->getNode(i);
    if (n->getName().getLength() > 0) named = i;
  }
  // Unnamed: the top-level node holding the shape (a child of the root) is the object.
  int key_len = named >= 0 ? named + 1 : std::min(2, path->getLength());
  std::string key(reinterpret_cast<const char*>(&key_len), sizeof key_len);
  for (int i = 0; i < key_len; ++i) {
    const SoNode* n = path->getNode(i);
    key.append(reinterpret_cast<const char*>(&n), sizeof n);
  }
  auto it = w.object_of_path.find(key);
  if (it != w.object_of_path.end()) return it->second;
  std::string name;
  if (named >= 0) {
    name = path->getNode(named)->getName().getString();
  } else {
    const SoNode* top = path->getNode(key_len - 1);
    int index = key_len >= 2 ? path->getIndex(key_len - 1) : 0;
    name = nodeTypeName(top) + "#" + std::to_string(index);
  }
  uint32_t id = w.builder->addObject(name);
  w.object_of_path.emplace(std::move(key), id);
  return id;
}

/// True when VRML97 lets a browser draw only the shape's front: the closed primitives
/// (a Cylinder or Cone only with all its parts), and `solid TRUE` faces whose normals
/// Coin generates, so that they face the front the `ccw` field names. Faces with normals
/// of their own stay two-sided: an exporter's normals may point either way.
bool isOneSided(const SoNode* node, const std::set<const SoNode*>& flattened) {
  if (node->isOfType(SoVRMLBox::getClassTypeId()) || node->isOfType(SoVRMLSphere::getClassTypeId())) return true;
  if (node->isOfType(SoVRMLCylinder::getClassTypeId())) {
    const auto* c = static_cast<const SoVRMLCylinder*>(node);
    return c->side.getValue() && c->top.getValue() && c->bottom.getValue();
  }
  if (node->isOfType(SoVRMLCone::getClassTypeId())) {
    const auto* c = static_cast<const SoVRMLCone*>(node);
    return c->side.getValue() && c->bottom.getValue();
  }
  if (node->isOfType(SoVRMLIndexedFaceSet::getClassTypeId())) {
    const auto* f = static_cast<const SoVRMLIndexedFaceSet*>(node);
    return f->solid.getValue() && (f->normal.getValue() == nullptr || flattened.count(node));
  }
  if (node->isOfType(SoVRMLElevationGrid::getClassTypeId())) {
    const auto* g = static_cast<const SoVRMLElevationGrid*>(node);
    return g->solid.getValue() && g->normal.getValue() == nullptr;
  }
  if (node->isOfType(SoVRMLExtrusion::getClassTypeId())) return static_cast<const SoVRMLExtrusion*>(node)->solid.getValue();
  return false;
}

SoCallbackAction::Response onShape(void* ud, SoCallbackAction* action, const SoNode* node) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  finishShape(w);
  w.shape = node;
  const SoPath* path = action->getCurPath();
  w.object_id = objectForPath(w, path);
  w.last_material_index = -1;
  w.normal_matrix = action->getModelMatrix().inverse().transpose();
  w.one_sided = isOneSided(node, w.flattened);
  // VRML texture: the ImageTexture of the Shape's Appearance (the tail's parent is the Shape).
  w.texture_file.clear();
  w.textured = false;
  for (int i = path->getLength() - 1; i >= 0; --i) {
    const SoNode* n = path->getNode(i);
    if (!n->isOfType(SoVRMLShape::getClassTypeId())) continue;
    const SoNode* app = static_cast<const SoVRMLShape*>(n)->appearance.getValue();
    if (app && app->isOfType(SoVRMLAppearance::getClassTypeId())) {
      const SoNode* tex = static_cast<const SoVRMLAppearance*>(app)->texture.getValue();
      if (tex && tex->isOfType(SoVRMLImageTexture::getClassTypeId())) {
        const auto* it = static_cast<const SoVRMLImageTexture*>(tex);
        // resolveTextureUrls() made a found image's URL absolute; others stay untextured.
        if (it->url.getNum() > 0 && fs::path(it->url[0].getString()).is_absolute()) {
          w.textured = true;
          w.texture_file = it->url[0].getString();
        }
      }
    }
    break;
  }
  return SoCallbackAction::CONTINUE;
}

uint32_t materialFor(WalkContext& w, SoCallbackAction* action, int index) {
  if (index == w.last_material_index) return w.last_material_id;
  SbColor ambient, diffuse, specular, emission;
  float shininess = 0.2f, transparency = 0.0f;
  action->getMaterial(ambient, diffuse, specular, emission, shininess, transparency, index);
  Material m;
  m.diffuse = {diffuse[0], diffuse[1], diffuse[2]};
  m.specular = {specular[0], specular[1], specular[2]};
  m.emissive = {emission[0], emission[1], emission[2]};
  float dsum = diffuse[0] + diffuse[1] + diffuse[2];
  m.ambient_intensity = dsum > 1e-6f
                            ? std::fmin(1.0f, (ambient[0] + ambient[1] + ambient[2]) / dsum)
                            : 0.2f;
  m.shininess = shininess;
  m.transparency = transparency;
  m.texture_file = w.texture_file;
  w.last_material_index = index;
  w.last_material_id = w.builder->addMaterial(m);
  return w.last_material_id;
}

void onTriangle(void* ud, SoCallbackAction* action, const SoPrimitiveVertex* v1,
                const SoPrimitiveVertex* v2, const SoPrimitiveVertex* v3) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  const SbMatrix& mm = action->getModelMatrix();
  const SoPrimitiveVertex* v[3] = {v1, v2, v3};
  float p[9], n[9], uv[6];
  for (int i = 0; i < 3; ++i) {
    SbVec3f wp, wn;
    mm.multVecMatrix(v[i]->getPoint(), wp);
    w.normal_matrix.multDirMatrix(v[i]->getNormal(), wn);
    p[3 * i] = wp[0], p[3 * i + 1] = wp[1], p[3 * i + 2] = wp[2];
    n[3 * i] = wn[0], n[3 * i + 1] = wn[1], n[3 * i + 2] = wn[2];
    const SbVec4f& tc = v[i]->getTextureCoords();
    uv[2 * i] = tc[0], uv[2 * i + 1] = tc[1];
  }
  uint32_t mat = materialFor(w, action, v1->getMaterialIndex());
  w.builder->addTriangle(p, n, w.textured ? uv : nullptr, w.object_id, mat, w.one_sided);
  ++w.shape_triangles;
}

void onLine(void* ud, SoCallbackAction* action, const SoPrimitiveVertex*, const SoPrimitiveVertex*) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  ++w.line_segments;
  w.line_types.insert(nodeTypeName(action->getCurPathTail()));
}

void onPoint(void* ud, SoCallbackAction* action, const SoPrimitiveVertex*) {
  WalkContext& w = *static_cast<WalkContext*>(ud);
  ++w.points;
  w.point_types.insert(nodeTypeName(action->getCurPathTail()));
}

Vec3f toVec(const SbVec3f& v) { return {v[0], v[1], v[2]}; }

Vec3f worldPoint(SoCallbackAction* action, const SbVec3f& p) {
  SbVec3f out;
  action->getModelMatrix().multVecMatrix(p, out);
  return toVec(out);
}

Vec3f worldDir(SoCallbackAction* action, const SbVec3f& d) {
  SbVec3f out;
  action->getModelMatrix().multDirMatrix(d, out);
  out.normalize();
  return toVec(out);
}

SoCallbackAction::Response onDirectionalLight(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* l = static_cast<const SoVRMLDirectionalLight*>(node);
  Light out;
  out.type = Light::Type::Directional;
  out.color = toVec(l->color.getValue());
  out.intensity = l->intensity.getValue();
  out.ambient_intensity = l->ambientIntensity.getValue();
  out.direction = worldDir(action, l->direction.getValue());
  out.on = l->on.getValue();
  w->scene->lights.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onPointLight(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* l = static_cast<const SoVRMLPointLight*>(node);
  Light out;
  out.type = Light::Type::Point;
  out.color = toVec(l->color.getValue());
  out.intensity = l->intensity.getValue();
  out.ambient_intensity = l->ambientIntensity.getValue();
  out.position = worldPoint(action, l->location.getValue());
  out.attenuation = toVec(l->attenuation.getValue());
  out.radius_m = l->radius.getValue();
  out.on = l->on.getValue();
  w->scene->lights.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onSpotLight(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* l = static_cast<const SoVRMLSpotLight*>(node);
  Light out;
  out.type = Light::Type::Spot;
  out.color = toVec(l->color.getValue());
  out.intensity = l->intensity.getValue();
  out.ambient_intensity = l->ambientIntensity.getValue();
  out.position = worldPoint(action, l->location.getValue());
  out.direction = worldDir(action, l->direction.getValue());
  out.attenuation = toVec(l->attenuation.getValue());
  out.radius_m = l->radius.getValue();
  out.cutoff_rad = l->cutOffAngle.getValue();
  out.on = l->on.getValue();
  w->scene->lights.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onViewpoint(void* ud, SoCallbackAction* action, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* vp = static_cast<const SoVRMLViewpoint*>(node);
  Viewpoint out;
  out.description = vp->description.getValue().getString();
  out.position = worldPoint(action, vp->position.getValue());
  SbVec3f t, s;
  SbRotation r, so;
  action->getModelMatrix().getTransform(t, r, s, so);
  SbRotation world = vp->orientation.getValue() * r;  // Coin: a * b applies a first
  SbVec3f axis;
  float angle = 0;
  world.getValue(axis, angle);
  out.axis = toVec(axis);
  out.angle_rad = angle;
  out.field_of_view_rad = vp->fieldOfView.getValue();
  w->scene->viewpoints.push_back(out);
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onBackground(void* ud, SoCallbackAction*, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  const auto* bg = static_cast<const SoVRMLBackground*>(node);
  if (!w->scene->has_background && bg->skyColor.getNum() > 0) {
    w->scene->has_background = true;
    w->scene->background_color = toVec(bg->skyColor[0]);
  }
  return SoCallbackAction::CONTINUE;
}

SoCallbackAction::Response onNavigationInfo(void* ud, SoCallbackAction*, const SoNode* node) {
  auto* w = static_cast<WalkContext*>(ud);
  if (w->scene->headlight < 0) w->scene->headlight = static_cast<const SoVRMLNavigationInfo*>(node)->headlight.getValue() ? 1 : 0;
  return SoCallbackAction::CONTINUE;
}

std::string joinSet(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : ", ") + x;
  return out;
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

  SceneBuilder builder(scene);
  WalkContext w;
  w.scene = &scene;
  w.builder = &builder;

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
  long widest = 0;
  if (const int flat = flattenOverSharedNormals(root, w.flattened, widest))
    diag.warning(path, 0, std::to_string(flat) + " IndexedFaceSet" + (flat == 1 ? " has" : "s have") +
                              " vertices shared by up to " + std::to_string(widest) +
                              " faces; they get face normals from tourgen (Coin's smooth normals take time "
                              "quadratic in such fans) and are drawn faceted");

  MessageScope scope;
  {  // Reserve the flat arrays once: Coin's count is exact for face sets and close for
     // primitives, and saves the vectors' doubling (about 1.6x the memory at 1M triangles).
    SoGetPrimitiveCountAction count;
    count.apply(root);
    const int estimate = std::max(0, count.getTriangleCount());
    builder.reserve(static_cast<std::size_t>(estimate) * 21 / 20 + 16);
  }
  SoCallbackAction ca;
  ca.addPreCallback(SoShape::getClassTypeId(), onShape, &w);
  ca.addTriangleCallback(SoShape::getClassTypeId(), onTriangle, &w);
  ca.addLineSegmentCallback(SoShape::getClassTypeId(), onLine, &w);
  ca.addPointCallback(SoShape::getClassTypeId(), onPoint, &w);
  ca.addPreCallback(SoVRMLDirectionalLight::getClassTypeId(), onDirectionalLight, &w);
  ca.addPreCallback(SoVRMLPointLight::getClassTypeId(), onPointLight, &w);
  ca.addPreCallback(SoVRMLSpotLight::getClassTypeId(), onSpotLight, &w);
  ca.addPreCallback(SoVRMLViewpoint::getClassTypeId(), onViewpoint, &w);
  ca.addPreCallback(SoVRMLBackground::getClassTypeId(), onBackground, &w);
  ca.addPreCallback(SoVRMLNavigationInfo::getClassTypeId(), onNavigationInfo, &w);
  ca.apply(root);
  finishShape(w);

  for (const CoinMessage& m : scope.messages) diag.warning(path, m.line, m.text);
  for (const auto& [type, count] : w.skipped_shapes) {
    std::string t = type.rfind("VRML", 0) == 0 ? type.substr(4) : type;
    diag.warning(path, 0, "skipped " + std::to_string(count) + " " + t + " shape" +
                              (count == 1 ? "" : "s") +
                              " that produced no triangles (empty geometry" +
                              (t == "Text" ? " or no font engine" : "") + ")");
  }
  if (w.line_segments > 0)
    diag.warning(path, 0, "skipped " + std::to_string(w.line_segments) + " line segment" +
                              (w.line_segments == 1 ? "" : "s") + " (" + joinSet(w.line_types) +
                              "): lines have no surface");
  if (w.points > 0)
    diag.warning(path, 0, "skipped " + std::to_string(w.points) + " point" +
                              (w.points == 1 ? "" : "s") + " (" + joinSet(w.point_types) +
                              "): points have no surface");
  return true;
}

}  // namespace tourgen

// Coin's messages: its error handlers' text, cleaned and with its line, collected while a
// file is read or walked. See coin_messages.h.
#include "coin_messages.h"

#include <Inventor/errors/SoDebugError.h>
#include <Inventor/errors/SoError.h>
#include <Inventor/errors/SoReadError.h>

#include <cctype>
#include <climits>
#include <cstring>

#include "tourgen/base/diagnostics.h"

namespace tourgen {

std::vector<CoinMessage>* g_messages = nullptr;

namespace {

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

}  // namespace

// By hand, not with std::regex or std::stoi: Coin quotes the file's own text (a File
// node's name), which may be of any length (the regex recursed once per character) or
// read "line 99999999999" (std::stoi threw).
int lineOf(const std::string& s) {
  int line = 0;
  const char* kOccurred = "Occurred at line";
  const std::size_t occurred = s.rfind(kOccurred);
  if (occurred != std::string::npos && numberAfterBlanks(s, occurred + std::strlen(kOccurred), line)) return line;
  for (std::size_t at = s.find("line"); at != std::string::npos; at = s.find("line", at + 1))
    if (numberAfterBlanks(s, at + 4, line)) return line;
  return 0;
}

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

namespace {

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
  // A Script is read and not run, in every format: it has no surface (X3D's Scripts are left
  // out silently too), so Coin's word that it cannot run one is no warning of ours.
  if (s.find("No script language evaluation engine available") != std::string::npos) return;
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

}  // namespace

void installCoinMessageHandlers() {
  SoReadError::setHandlerCallback(onCoinReadError, nullptr);
  SoDebugError::setHandlerCallback(onCoinDebugError, nullptr);
  SoError::setHandlerCallback(onCoinDebugError, nullptr);
}

}  // namespace tourgen

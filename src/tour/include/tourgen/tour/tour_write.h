#pragma once
// Tour -> tour file (YAML), the inverse of readTourFile: what it writes reads back to the
// same Tour (the `line` members and `file` aside). For the interactive server's "Save tour".
#include <string>

#include "tourgen/tour/tour.h"

namespace tourgen {

/// The first line of every tour file tourgen writes; writeTourFile replaces only files
/// that start with it.
inline constexpr const char* kTourFileHeader = "# tour file written by tourgen";

/// The YAML text of the whole tour in the schema of tours/README.md, kTourFileHeader its
/// first line, every key the reader reads written (defaults too). `model_as_written` is
/// the model field as it goes into the file (relative to the file's folder, or absolute);
/// render.avatar is written as the Tour holds it (relative to the tour file). Numbers in
/// their shortest exact form (std::to_chars, no locale), text double-quoted with `"`, `\`
/// and control characters escaped. An empty name is left out (the reader then takes the
/// file's name). guide.perturb is written when it was given (line != 0) or differs from
/// the defaults; `camera.smoothing: off` keeps no limits (the schema has no place for them).
std::string tourYaml(const Tour& t, const std::string& model_as_written);

/// Writes tourYaml(t, ...) to `path`: the model as a path relative to `path`'s folder
/// (absolute when no relative path names the same file as the reader resolves it), a
/// relative render.avatar re-based from t.file's folder (the current folder when t.file is
/// empty) to `path`'s. Writes `path + ".part"` first, checks that readTourFile reads it,
/// then renames it to `path`, so no half-written tour appears. Never replaces what tourgen
/// did not write: an existing `path` must be a regular file (not a symbolic link, a folder,
/// ...) whose first line is kTourFileHeader, and so must an existing `.part`. False with
/// `why` (naming the file and what to do) when refused, on I/O errors, and when the text
/// would not read back (the reader's error: a label with a control character, a missing
/// model, ...); `path` is then as it was and no `.part` is left.
bool writeTourFile(const Tour& t, const std::string& path, std::string& why);

}  // namespace tourgen

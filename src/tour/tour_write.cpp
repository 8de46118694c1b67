// Tour -> YAML tour file (tour_write.h): every key readTourFile reads, numbers exact, text
// quoted, written through a ".part" file that must read back before it is renamed.
#include "tourgen/tour/tour_write.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "tourgen/base/paths.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

/// The shortest text that reads back to exactly `v` (std::to_chars: no locale); YAML's
/// .nan and .inf for the others (which the reader refuses at their line).
std::string num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string xz(double x, double z) { return "[" + num(x) + ", " + num(z) + "]"; }

/// A YAML double-quoted scalar holding exactly `s`: `"` and `\` escaped, C0 and C1 control
/// characters, DEL, NEL, the line and paragraph separators and the byte-order mark as
/// escapes (YAML 1.1 readers take some of them for line breaks), all else as it is.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  char buf[16];
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const unsigned char d = i + 1 < s.size() ? static_cast<unsigned char>(s[i + 1]) : 0;
    const unsigned char e = i + 2 < s.size() ? static_cast<unsigned char>(s[i + 2]) : 0;
    if (c == '"' || c == '\\') {
      out += '\\';
      out += s[i];
    } else if (c < 0x20 || c == 0x7F) {
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else if (c == 0xC2 && d >= 0x80 && d <= 0x9F) {  // U+0080..U+009F
      std::snprintf(buf, sizeof buf, "\\u%04x", d);
      out += buf;
      i += 1;
    } else if (c == 0xE2 && d == 0x80 && (e == 0xA8 || e == 0xA9)) {  // U+2028, U+2029
      out += e == 0xA8 ? "\\u2028" : "\\u2029";
      i += 2;
    } else if (c == 0xEF && d == 0xBB && e == 0xBF) {  // U+FEFF
      out += "\\ufeff";
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out + "\"";
}

/// The schema's defaults (tour.h): guide.perturb is written when it differs from them.
bool perturbIsDefault(const GuidePerturbSpec& q) {
  const GuidePerturbSpec d;
  return q.seed == d.seed && q.speed == d.speed && q.every_s == d.every_s && q.pauses == d.pauses &&
         q.pause_s == d.pause_s && !q.detour;
}

/// `p` as the file system names it: absolute, the symbolic links of its existing folders
/// resolved, its own name kept (a model that is a link stays that link).
fs::path osPath(const fs::path& p) {
  std::error_code ec;
  const fs::path a = fs::absolute(p, ec);
  if (ec) return p;
  const fs::path name = a.filename();
  if (name.empty() || name == "." || name == "..") {
    const fs::path w = fs::weakly_canonical(a, ec);
    return ec ? a.lexically_normal() : w;
  }
  const fs::path folder = fs::weakly_canonical(a.parent_path(), ec);
  return (ec ? a.parent_path().lexically_normal() : folder) / name;
}

/// `file` as it is to be written in a file in folder `dir`: relative to `dir` when
/// `resolve(dir, relative)` names the same file, else absolute.
std::string pathFrom(const fs::path& dir, const fs::path& file,
                     fs::path (*resolve)(const fs::path& dir, const fs::path& relative)) {
  const fs::path target = osPath(file);
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(fs::absolute(dir.empty() ? fs::path(".") : dir, ec), ec);
  if (ec) return target.string();
  const fs::path rel = target.lexically_relative(base);
  if (!rel.empty() && osPath(resolve(dir, rel)) == target) return rel.generic_string();
  return target.string();
}

/// How readTourFile resolves the model: the tour's folder as named, joined, normalised.
fs::path readerResolve(const fs::path& dir, const fs::path& rel) { return (dir / rel).lexically_normal(); }
/// How the renderer resolves render.avatar: joined as it is.
fs::path plainResolve(const fs::path& dir, const fs::path& rel) { return dir / rel; }

/// A file's name for a message: quoted like user text, but never cut short.
std::string named(const std::string& path) { return quoteUserText(path, path.size()); }

/// Why `path` must not be replaced by a tour file ("" when it may: absent, or a regular
/// file whose first line is kTourFileHeader).
std::string notOurs(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (st.type() == fs::file_type::not_found) return "";
  if (ec) return named(path) + " cannot be examined (" + ec.message() + "); choose another file name";
  if (st.type() == fs::file_type::symlink)
    return named(path) + " is a symbolic link; tourgen writes tour files only over tour files it wrote; "
                                 "choose another file name, or remove the link first";
  if (st.type() != fs::file_type::regular)
    return named(path) + " is " + fileKind(path) + ", not a tour file tourgen wrote; choose another file name";
  std::ifstream in(path, std::ios::binary);
  std::string first;
  char c = 0;
  const std::size_t header_size = std::strlen(kTourFileHeader);
  while (first.size() <= header_size && in.get(c) && c != '\n') first += c;
  if (!in && !in.eof())
    return named(path) + " exists and cannot be read, so tourgen cannot tell whether it wrote it; "
                                 "choose another file name";
  if (first != kTourFileHeader)
    return named(path) + " exists and was not written by tourgen (its first line is not \"" + kTourFileHeader +
           "\"); choose another file name, or move the file away first";
  return "";
}

bool writeAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

class Yaml {
 public:
  void line(int indent, const std::string& text) { out_ += std::string(2 * indent, ' ') + text + "\n"; }
  void key(int indent, const char* k, const std::string& value) { line(indent, std::string(k) + ": " + value); }
  std::string out_;
};

}  // namespace

std::string tourYaml(const Tour& t, const std::string& model_as_written) {
  Yaml y;
  y.line(0, kTourFileHeader);
  y.line(0, "# The schema: tours/README.md. Positions are world [x, z] in metres on the floor.");
  if (!t.name.empty()) y.key(0, "name", quoted(t.name));
  y.key(0, "model", quoted(model_as_written));
  y.key(0, "units", num(t.units_m));
  y.key(0, "up", quoted(t.up));
  y.key(0, "time_step", num(t.time_step_s));

  y.line(0, "layout:");
  y.key(1, "floor", t.floor_y_m ? num(*t.floor_y_m) : "auto");
  y.key(1, "cell", num(t.cell_m));
  y.key(1, "margin", num(t.margin_m));
  y.key(1, "walk_band", xz(t.walk_band_m[0], t.walk_band_m[1]));
  y.key(1, "sight_band", xz(t.sight_band_m[0], t.sight_band_m[1]));
  if (t.ceiling_m) y.key(1, "ceiling", num(*t.ceiling_m));

  const GuideSpec& g = t.guide;
  y.line(0, "guide:");
  y.key(1, "radius", num(g.radius_m));
  y.key(1, "height", num(g.height_m));
  y.key(1, "speed", num(g.speed_mps));
  y.key(1, "acceleration", num(g.acceleration_mps2));
  y.key(1, "turning_radius", num(g.turning_radius_m));
  y.key(1, "turn_rate", num(g.turn_rate_degps));
  y.key(1, "start", "{position: " + xz(g.start_x_m, g.start_z_m) + ", heading: " + num(g.start_heading_deg) + "}");
  y.line(1, g.stops.empty() ? "stops: []" : "stops:");
  for (const TourStop& s : g.stops) {
    std::string stop = "- {position: " + xz(s.x_m, s.z_m) + ", dwell: " + num(s.dwell_s) + ", label: " + quoted(s.label);
    if (s.face_xz_m) stop += ", face: " + xz(s.face_xz_m->first, s.face_xz_m->second);
    y.line(2, stop + "}");
  }
  const GuidePerturbSpec& q = g.perturb;
  if (q.line != 0 || !perturbIsDefault(q)) {
    y.line(1, "perturb:");
    y.key(2, "seed", std::to_string(q.seed));
    y.key(2, "speed", num(q.speed));
    y.key(2, "every", num(q.every_s));
    y.key(2, "pauses", std::to_string(q.pauses));
    y.key(2, "pause", num(q.pause_s));
    if (q.detour)
      y.key(2, "detour", "{via: " + xz(q.via_x_m, q.via_z_m) + ", before_stop: " + std::to_string(q.before_stop) + "}");
  }

  const CameraSpec& c = t.camera;
  const CameraSpec dc;
  y.line(0, "camera:");
  if (c.height_levels)
    y.key(1, "height", "{min: " + num(c.height_min_m) + ", max: " + num(c.height_max_m) + ", step: " +
                           num(c.height_step_m) + ", neutral: " + num(c.height_neutral_m) + "}");
  else
    y.key(1, "height", num(c.height_m));
  if (c.vertical_speed_line != 0 || c.vertical_speed_mps != dc.vertical_speed_mps)
    y.key(1, "vertical_speed", num(c.vertical_speed_mps));
  y.key(1, "look_at_height", num(c.look_at_height_m));
  y.key(1, "fov", num(c.fov_deg));
  y.key(1, "framing", num(c.framing_deg));
  y.key(1, "radius", num(c.radius_m));
  y.key(1, "v_max", num(c.v_max_mps));
  y.key(1, "distance", "{min: " + num(c.l_min_m) + ", neutral: " + num(c.l_neutral_m) + ", max: " + num(c.l_max_m) + "}");
  y.key(1, "angle", "{range: " + num(c.angle_range_deg) + ", step: " + num(c.angle_step_deg) + "}");
  y.key(1, "start", "{distance: " + num(c.start_l_m) + ", angle: " + num(c.start_alpha_deg) + "}");
  y.key(1, "f4", quoted(c.f4));
  if (!c.smoothing)
    y.key(1, "smoothing", "off");
  else if (c.smooth_max_accel_mps2 == dc.smooth_max_accel_mps2 && c.smooth_max_jerk_mps3 == dc.smooth_max_jerk_mps3 &&
           c.smooth_time_scale_s == dc.smooth_time_scale_s)
    y.key(1, "smoothing", "on");
  else
    y.key(1, "smoothing", "{max_accel: " + num(c.smooth_max_accel_mps2) + ", max_jerk: " + num(c.smooth_max_jerk_mps3) +
                              ", time_scale: " + num(c.smooth_time_scale_s) + "}");
  y.key(1, "window", c.window == 0 ? "whole" : std::to_string(c.window));
  y.key(1, "budget_us", num(c.budget_us));

  if (!t.preferences.empty()) {
    y.line(0, "preferences:");
    for (const PreferenceWindow& w : t.preferences)
      y.line(1, "- {from: " + num(w.from_s) + ", to: " + num(w.to_s) + ", l0: " + num(w.l0_m) + ", alpha0: " +
                    num(w.alpha0_deg) + (c.height_levels ? ", h0: " + num(w.h0_m) : std::string()) + ", w: [" +
                    num(w.w[0]) + ", " + num(w.w[1]) + ", " + num(w.w[2]) + ", " + num(w.w[3]) +
                    (c.height_levels ? ", " + num(w.w5) : std::string()) + "]}");
  }
  y.key(0, "planner", quoted(t.planner));

  y.line(0, "online:");
  y.key(1, "mode", quoted(t.online_mode));
  if (!t.online_edits.empty()) {
    y.line(1, "edits:");
    for (const OnlineEdit& e : t.online_edits)
      y.line(2, "- {at: " + num(e.at_s) + ", box: [" + num(e.min_x_m) + ", " + num(e.min_z_m) + ", " + num(e.max_x_m) +
                    ", " + num(e.max_z_m) + "], height: " + num(e.height_m) + ", label: " + quoted(e.label) + "}");
  }
  if (!t.online_commands.empty()) {
    y.line(1, "commands:");
    for (const OnlineCommandWindow& w : t.online_commands)
      y.line(2, "- {from: " + num(w.from_s) + ", to: " + num(w.to_s) + ", distance: " + num(w.dl_m) +
                    ", angle: " + num(w.dalpha_deg) + (w.dh_m != 0 ? ", height: " + num(w.dh_m) : std::string()) + "}");
  }

  y.line(0, "render:");
  y.key(1, "size", "[" + std::to_string(t.render.width_px) + ", " + std::to_string(t.render.height_px) + "]");
  y.key(1, "fps", num(t.render.fps));
  y.key(1, "samples", std::to_string(t.render.samples));
  y.key(1, "avatar", quoted(t.render.avatar));
  if (t.world.time_offset_s != 0 || !t.world.movers.empty()) {
    y.line(0, "world:");
    y.key(1, "time_offset", num(t.world.time_offset_s));
  }
  if (!t.world.movers.empty()) y.line(1, "movers:");
  for (const MoverSpec& m : t.world.movers) {
    y.line(2, "- label: " + quoted(m.label));
    if (m.shape == MoverSpec::Shape::Box)
      y.key(3, "shape", "{box: [" + num(m.size_m[0]) + ", " + num(m.size_m[1]) + ", " + num(m.size_m[2]) + "]}");
    else
      y.key(3, "shape", "{cylinder: [" + num(m.size_m[0]) + ", " + num(m.size_m[1]) + "]}");
    std::string path = "[";
    for (std::size_t k = 0; k < m.path_xz_m.size(); ++k)
      path += (k ? ", " : "") + xz(m.path_xz_m[k].first, m.path_xz_m[k].second);
    y.key(3, "path", path + "]");
    y.key(3, "speed", num(m.speed_mps));
    y.key(3, "loop", m.loop ? "true" : "false");
    y.key(3, "start", num(m.start_s));
    if (m.has_colour) y.key(3, "colour", "[" + num(m.colour[0]) + ", " + num(m.colour[1]) + ", " + num(m.colour[2]) + "]");
  }
  return y.out_;
}

bool writeTourFile(const Tour& t, const std::string& path, std::string& why) {
  if (path.empty()) {
    why = "no file name given for the tour";
    return false;
  }
  if (why = notOurs(path); !why.empty()) return false;
  const std::string part = path + ".part";
  // A ".part" of an earlier write that did not finish is ours to replace; anything else is not.
  if (why = notOurs(part); !why.empty()) return false;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(part, ec))) {
    fs::remove(part, ec);
    if (ec) {
      why = "cannot remove the unfinished " + named(part) + " of an earlier write (" + ec.message() + ")";
      return false;
    }
  }

  const fs::path dir = fs::path(path).parent_path();
  Tour w = t;
  if (w.render.avatar != "builtin" && !w.render.avatar.empty() && fs::path(w.render.avatar).is_relative())
    w.render.avatar = pathFrom(dir, fs::path(t.file).parent_path() / w.render.avatar, plainResolve);
  const std::string text = tourYaml(w, t.model.empty() ? std::string() : pathFrom(dir, t.model, readerResolve));

  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) {
    why = "cannot create " + named(part) + " (" + std::strerror(errno) + ")" +
          (errno == ENOENT ? "; does the folder exist?" : "");
    return false;
  }
  struct stat old_file {};
  if (::stat(path.c_str(), &old_file) == 0) ::fchmod(fd, old_file.st_mode & 07777);  // keep a replaced file's mode
  const bool written = writeAll(fd, text) && ::fsync(fd) == 0;
  const int write_errno = errno;
  if (::close(fd) != 0 || !written) {
    why = "cannot write " + named(part) + " (" + std::strerror(written ? errno : write_errno) +
          "); is the disk full?";
    fs::remove(part, ec);
    return false;
  }
  Diagnostics diag;
  if (!readTourFile(part, diag)) {
    const Diagnostic* e = diag.firstError();
    why = named(path) + " was not written: the tour would not read back (" +
          (e ? e->message + (e->line > 0 ? " at line " + std::to_string(e->line) + " of the text" : "") : "no reason given") +
          ")";
    fs::remove(part, ec);
    return false;
  }
  // The target may have appeared or changed meanwhile: check it again just before the rename.
  const bool existed = fs::exists(fs::symlink_status(path, ec));
  if (why = notOurs(path); !why.empty()) {
    fs::remove(part, ec);
    return false;
  }
  // A tour file of ours is replaced; where there was none, none that appears since is.
  const bool renamed = existed ? ::rename(part.c_str(), path.c_str()) == 0
                               : ::renameat2(AT_FDCWD, part.c_str(), AT_FDCWD, path.c_str(), RENAME_NOREPLACE) == 0 ||
                                     (errno == EINVAL && ::rename(part.c_str(), path.c_str()) == 0);
  if (!renamed) {
    why = errno == EEXIST ? named(path) + " appeared while the tour was written; choose another file name"
                          : "cannot rename " + named(part) + " to " + named(path) + " (" +
                                std::strerror(errno) + ")";
    fs::remove(part, ec);
    return false;
  }
  return true;
}

}  // namespace tourgen

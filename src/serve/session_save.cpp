// A session's saves and its render job (session_impl.h): the tour written as OUT/<name>.yaml
// under a name this page holds, and `tourgen run` of exactly that file in the background.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "session_impl.h"
#include "tourgen/base/output_folder.h"

namespace tourgen::serve {
namespace fs = std::filesystem;
namespace {

/// A saved tour's bytes (at most 1 MiB, no link followed); nullopt when unreadable.
std::optional<std::string> readSmallFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  std::optional<std::string> out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size <= (1 << 20)) {
    std::string text(static_cast<std::size_t>(st.st_size), '\0');
    if (::read(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size())) out = std::move(text);
  }
  ::close(fd);
  return out;
}

const char* contentTypeOf(const std::string& f) {
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".mp4") == 0) return "video/mp4";
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".wrl") == 0) return "model/vrml";
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".x3d") == 0) return "model/x3d+xml";
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0) return "image/png";
  return "application/octet-stream";
}

}  // namespace

/// Whether OUT/<name>.yaml or OUT/<name>/ is there (a file of an earlier run, or the user's).
bool Session::Impl::onDisk(const std::string& name) const {
  std::error_code ec;
  return fs::exists(fs::symlink_status(fs::path(ctx.out_dir) / (name + ".yaml"), ec)) ||
         fs::exists(fs::symlink_status(fs::path(ctx.out_dir) / name, ec));
}

/// This page's own name to save under, not taken yet (the page shows it in its name box):
/// "<tour>-<n>", the first n from the session's number on that no session holds and
/// nothing on disk uses; where it saved last once it saved. "" when none of 1,000 is free.
std::string Session::Impl::proposedSaveName() const {
  if (!saved_name.empty()) return saved_name;
  const std::string& tour_name = live.tour().name;
  const std::string base = validTourName(tour_name) && tour_name.size() <= 56 ? tour_name : "tour";
  for (int n = id; n < id + 1000; ++n) {
    const std::string name = base + "-" + std::to_string(n);
    if (ctx.names->owner(name) == 0 && !onDisk(name)) return name;
  }
  return "";
}

/// The name a save without one takes and holds from then on: the proposed one (another
/// page may take it between the proposal and the claim: then the next).
std::string Session::Impl::defaultSaveName() {
  for (int tries = 0; tries < 8; ++tries) {
    const std::string name = proposedSaveName();
    if (name.empty() || name == saved_name || ctx.names->claim(name, id)) return name;
  }
  return "";
}

void Session::Impl::save(const ClientMessage& m) {
  std::string name = m.name;
  if (name.empty()) {
    name = defaultSaveName();
    if (name.empty()) return sendError("cannot save: no free name; give one", "name");
  } else if (!ctx.names->claim(name, id)) {
    return sendError("cannot save as " + name + ": another page saved under that name; choose another", "name");
  }
  const std::string path = (fs::path(ctx.out_dir) / (name + ".yaml")).string();
  std::string why;
  if (!live.save(path, why)) return sendError("cannot save: " + why, "name");
  if (!addToMarker(ctx.out_dir, name + ".yaml")) return sendError("cannot save: the output folder's marker cannot be written");
  saved_text = readSmallFile(path);
  saved_path = path, saved_name = name;
  ctx.files->putFile(name + ".yaml", path, "text/yaml; charset=utf-8");
  send({{"type", "saved"}, {"file", path}, {"url", "/files/" + name + ".yaml"}, {"name", name}});
}

void Session::Impl::render() {
  if (saved_path.empty()) return sendError("save the tour first: the video is rendered from the saved file");
  if (job && job->running()) return sendError("a render is running already");
  // Exactly what this page saved: the file must still hold the bytes it wrote.
  if (!saved_text || readSmallFile(saved_path) != saved_text)
    return sendError("the saved tour " + saved_path + " changed on disk since this page saved it: save again, then render");
  const std::string out = (fs::path(ctx.out_dir) / saved_name).string();
  std::string why;
  job = RenderJob::start(ctx.tourgen_exe, saved_path, out, ctx.preview_w, ctx.preview_h, why);
  if (!job) return sendError("cannot start the render: " + why);
  send({{"type", "render"}, {"state", "running"}, {"done", 0}, {"total", 0}});
}

void Session::Impl::pollJob() {
  if (!job) return;
  const RenderJob::Progress p = job->poll();
  if (p.state == RenderJob::State::Running) {
    if (p.done != job_done_sent) send({{"type", "render"}, {"state", "running"}, {"done", p.done}, {"total", p.total}}), job_done_sent = p.done;
    return;
  }
  Json files = Json::array();
  if (p.state == RenderJob::State::Done) {
    for (const char* f : {"tour.mp4", "tour.wrl", "tour.x3d", "map.png"}) {
      const fs::path file = fs::path(job->outDir()) / f;
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) continue;
      const std::string entry = saved_name + "/" + f;
      ctx.files->putFile(entry, file.string(), contentTypeOf(f));
      files.push_back({{"name", f}, {"url", "/files/" + entry}});
    }
  }
  send({{"type", "render"}, {"state", p.state == RenderJob::State::Done ? "done" : "failed"}, {"done", p.done}, {"total", p.total},
        {"files", files}, {"message", p.message}});
  job.reset(), job_done_sent = -1;
}

}  // namespace tourgen::serve

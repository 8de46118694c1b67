// readInChildProcess(): the reader in a child (ChildProcess), the Scene back through a
// memfd and a shared region. See isolation.h.
#include "isolation.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <malloc.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

#include "shared_region.h"
#include "tourgen/base/child_process.h"
#include "tourgen/base/limits.h"

namespace tourgen {
namespace {

constexpr char kMagic[8] = {'T', 'G', 'S', 'C', 'E', 'N', 'E', '1'};
// What the child says in its first byte after the magic.
enum class Outcome : std::uint8_t { Loaded = 1, Refused = 2, Threw = 3, OutOfMemory = 4 };

static_assert(std::is_trivially_copyable_v<Light>, "Light goes through the memfd as bytes");
static_assert(std::is_trivially_copyable_v<Vec3f>, "Vec3f goes through the memfd as bytes");

// ---- Child: writing ------------------------------------------------------------------

/// Buffered writes to a file descriptor; large spans go straight to write().
class FdWriter {
 public:
  explicit FdWriter(int fd) : fd_(fd) {}
  bool ok() const { return ok_; }
  void bytes(const void* p, std::size_t n) {
    if (n >= kDirect) {
      flush();
      raw(p, n);
      return;
    }
    if (buf_.size() + n > kBuffer) flush();
    buf_.append(static_cast<const char*>(p), n);
  }
  template <class T>
  void pod(const T& v) {
    bytes(&v, sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  template <class T, class A>
  void array(const std::vector<T, A>& v) {
    pod<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  /// A SceneArray the child built in the shared region: only where it lies, else inline.
  template <class T>
  void sharedArray(const SceneArray<T>& v, const SharedRegion* region) {
    const char* p = reinterpret_cast<const char*>(v.data());
    const bool shared = region && !v.empty() && p >= regionBase(region) &&
                        p + v.size() * sizeof(T) <= regionBase(region) + regionSize(region);
    pod<std::uint8_t>(shared ? 1 : 0);
    if (!shared) return array(v);
    pod<std::uint64_t>(static_cast<std::uint64_t>(p - regionBase(region)));
    pod<std::uint64_t>(v.size());
  }
  void flush() {
    raw(buf_.data(), buf_.size());
    buf_.clear();
  }

 private:
  static constexpr std::size_t kBuffer = 1 << 16, kDirect = 1 << 14;
  void raw(const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    while (ok_ && n > 0) {
      const ssize_t w = ::write(fd_, c, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        ok_ = false;
        break;
      }
      c += w, n -= static_cast<std::size_t>(w);
    }
  }
  int fd_;
  bool ok_ = true;
  std::string buf_;
};

void writeDiagnostics(FdWriter& w, const Diagnostics& d) {
  w.pod<std::uint64_t>(d.items().size());
  for (const Diagnostic& item : d.items()) {
    w.pod<std::uint8_t>(item.severity == Severity::Error ? 1 : 0);
    w.str(item.file);
    w.pod<std::int32_t>(item.line);
    w.str(item.message);
  }
}

void writeAnimation(FdWriter& w, const AnimationSet& a) {
  w.pod<std::uint64_t>(a.clocks.size());
  for (const AnimClock& c : a.clocks) {
    w.pod(c.cycle_s), w.pod(c.start_s), w.pod(c.stop_s);
    w.pod<std::uint8_t>(c.loop), w.pod<std::uint8_t>(c.enabled);
    w.str(c.name);
  }
  w.pod<std::uint64_t>(a.curves.size());
  for (const AnimCurve& c : a.curves) {
    w.pod(c.kind), w.pod<std::int32_t>(c.clock), w.pod(c.key_first), w.pod(c.key_count), w.pod(c.value_first);
    w.pod(c.width);
    w.str(c.name);
  }
  w.array(a.keys);
  w.array(a.values);
  w.pod<std::uint64_t>(a.routes.size());
  for (const AnimRoute& r : a.routes) w.pod<std::int32_t>(r.curve), w.pod(r.field), w.pod<std::int32_t>(r.target);
  w.pod<std::uint64_t>(a.nodes.size());
  for (const AnimNode& n : a.nodes) {
    w.pod<std::int32_t>(n.parent);
    w.pod(n.above.m), w.pod(n.translation), w.pod(n.rotation), w.pod(n.scale), w.pod(n.scale_orientation);
    w.pod(n.center);
    w.str(n.name);
  }
  w.pod<std::uint64_t>(a.switches.size());
  for (const AnimSwitch& sw : a.switches) {
    w.pod<std::int32_t>(sw.rest_choice);
    w.array(sw.members);
    w.str(sw.name);
  }
  w.array(a.object_node);
}

void writeScene(FdWriter& w, const Scene& s, const SharedRegion* region) {
  w.str(s.format);
  w.sharedArray(s.positions, region);
  w.sharedArray(s.normals, region);
  w.sharedArray(s.uvs, region);
  w.sharedArray(s.object_ids, region);
  w.sharedArray(s.material_ids, region);
  w.sharedArray(s.one_sided, region);
  w.pod<std::uint8_t>(s.has_uvs);
  w.pod<std::uint64_t>(s.objects.size());
  for (const SceneObject& o : s.objects) w.str(o.name);
  w.pod<std::uint64_t>(s.materials.size());
  for (const Material& m : s.materials) {
    w.pod(m.diffuse), w.pod(m.specular), w.pod(m.emissive);
    w.pod(m.ambient_intensity), w.pod(m.shininess), w.pod(m.transparency);
    w.str(m.texture_file);
  }
  w.array(s.lights);
  w.pod<std::uint64_t>(s.viewpoints.size());
  for (const Viewpoint& v : s.viewpoints) {
    w.str(v.description);
    w.pod(v.position), w.pod(v.axis), w.pod(v.angle_rad), w.pod(v.field_of_view_rad);
  }
  w.pod<std::uint8_t>(s.has_background);
  w.pod(s.background_color);
  w.pod<std::int32_t>(s.skipped_geometry_nodes);
  w.pod<std::int32_t>(s.headlight);
  writeAnimation(w, s.animation);
}

// The child's out-of-memory report (Coin's C code does not throw when malloc fails under
// RLIMIT_AS: it dereferences the null pointer). Set before the reader runs; read by the
// signal handler, which may use only async-signal-safe calls.
volatile unsigned long long g_child_as_limit_bytes = 0;  // RLIMIT_AS set (0: none)
volatile unsigned long long g_child_oom_margin_bytes = 0;
volatile int g_child_done_fd = -1;
constexpr char kOutOfMemoryByte = 'm';  // on the done pipe: the child crashed out of memory
constexpr char kDoneByte = 'k';         // on the done pipe: the result is in the memfd

/// This process's address space [bytes] from /proc/self/statm, with open/read/close only
/// (async-signal-safe); 0 when it cannot be read.
unsigned long long addressSpaceBytesInHandler() {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char buf[64];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  unsigned long long pages = 0;
  for (ssize_t i = 0; i < n && buf[i] >= '0' && buf[i] <= '9'; ++i) pages = 10 * pages + static_cast<unsigned>(buf[i] - '0');
  return pages * 4096ULL;  // sysconf is not async-signal-safe; Linux's pages here are 4 KiB on x86-64 and arm64
}

/// SIGSEGV / SIGBUS in the child: when its address space is within the margin of its
/// limit, a failed allocation is the likeliest cause, and the parent is told so before
/// the signal ends the child as it would have.
void onChildFault(int sig) {
  const unsigned long long limit = g_child_as_limit_bytes;
  if (limit > 0 && g_child_done_fd >= 0) {
    const unsigned long long now = addressSpaceBytesInHandler();
    if (now > 0 && now + g_child_oom_margin_bytes >= limit) {
      const char m = kOutOfMemoryByte;
      [[maybe_unused]] const ssize_t w = ::write(g_child_done_fd, &m, 1);
    }
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

/// Installs onChildFault() on a stack of its own (a stack overflow faults too).
void installChildFaultHandler() {
  static char alt_stack[64 * 1024];
  stack_t st{};
  st.ss_sp = alt_stack;
  st.ss_size = sizeof alt_stack;
  ::sigaltstack(&st, nullptr);
  struct sigaction sa {};
  sa.sa_handler = onChildFault;
  sa.sa_flags = SA_ONSTACK | SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGSEGV, &sa, nullptr);
  ::sigaction(SIGBUS, &sa, nullptr);
}

/// The limits the child runs under (ChildProcess: it does not outlive tourgen, no core
/// dumps): its address space as forked (libraries, the parent's data, the shared region
/// the triangles go to, which is reserved already) may grow by the budget, no more; CPU
/// time as a second line behind the parent's wall-clock watch.
ChildProcessLimits childProcessLimits(const ChildLimits& limits, double wall_s) {
  ChildProcessLimits out;
  out.memory_growth_bytes = limits.max_bytes;
  if (limits.max_seconds > 0 && limits.max_seconds < 1e7) out.cpu_s = std::ceil(limits.max_seconds) + 1;
  out.wall_timeout_s = wall_s;
  return out;
}

/// The child: runs `read`, writes its outcome into the memfd, then kDoneByte on the done
/// pipe (ctx.output_fd). It ends with _exit, never returning: no destructor runs (freeing
/// the Scene here would return its pages in the shared region, which the parent adopts).
[[noreturn]] void readInChild(const ChildContext& ctx, int memfd, const ChildLimits& limits, SharedRegion* region,
                              const std::function<std::optional<Scene>(Diagnostics&)>& read) {
  const int done_fd = ctx.output_fd;
  if (ctx.address_space_limit_bytes > 0) {
    g_child_as_limit_bytes = ctx.address_space_limit_bytes;
    // An allocation that failed was at most this far from the limit (Coin's are small;
    // a large one that fails far below it is a std::bad_alloc, caught as such).
    g_child_oom_margin_bytes = std::max<unsigned long long>(64ULL << 20, limits.max_bytes / 8);
  }
  g_child_done_fd = done_fd;
  installChildFaultHandler();
  if (region) allocateSceneArraysFrom(region);
  Outcome outcome = Outcome::Refused;
  Diagnostics diag;
  std::optional<Scene> scene;
  std::string what;
  try {
    scene = read(diag);
    outcome = scene ? Outcome::Loaded : Outcome::Refused;
  } catch (const std::bad_alloc&) {
    outcome = Outcome::OutOfMemory;
    scene.reset();
  } catch (const std::exception& e) {
    outcome = Outcome::Threw;
    what = e.what();
  } catch (...) {
    outcome = Outcome::Threw;
    what = "an exception that is not a std::exception";
  }
  try {
    FdWriter w(memfd);
    w.bytes(kMagic, sizeof kMagic);
    w.pod(outcome);
    w.str(what);
    writeDiagnostics(w, diag);
    if (outcome == Outcome::Loaded) writeScene(w, *scene, region);
    w.flush();
    if (!w.ok()) _exit(11);
  } catch (...) {
    _exit(12);  // out of memory while writing the result back
  }
  const char done = kDoneByte;
  if (::write(done_fd, &done, 1) != 1) _exit(13);
  _exit(0);  // no destructors: the kernel frees the reader's graph faster than Coin would
}

// ---- Parent: reading -----------------------------------------------------------------

/// Reads what the child wrote into the memfd, every size checked against what is there.
/// The memfd is mapped; arrays are copied from it as bytes (its offsets are not aligned
/// for their types), and the pages behind them are freed as they are read. The big
/// arrays do not come this way: they are adopted from the shared region (sharedArray).
class MappedReader {
 public:
  MappedReader(int fd, std::uint64_t size) : fd_(fd), size_(size) {
    if (size_ == 0) return;
    // MAP_POPULATE: one pass over the page tables instead of a fault per page.
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED | MAP_POPULATE, fd, 0);
    if (p == MAP_FAILED) map_errno_ = errno, size_ = 0;
    else base_ = static_cast<const char*>(p);
  }
  /// The errno of a failed mapping (0: mapped, or nothing to map).
  int mapError() const { return map_errno_; }
  ~MappedReader() {
    if (base_) ::munmap(const_cast<char*>(base_), size_);
  }
  MappedReader(const MappedReader&) = delete;
  MappedReader& operator=(const MappedReader&) = delete;

  bool ok() const { return ok_ && base_; }
  void fail() { ok_ = false; }
  void bytes(void* p, std::size_t n) {
    if (!ok() || n > size_ - at_) {
      ok_ = false;
      return;
    }
    std::memcpy(p, base_ + at_, n);
    at_ += n;
  }
  template <class T>
  T pod() {
    T v{};
    bytes(&v, sizeof v);
    return v;
  }
  std::string str() {
    const std::uint64_t n = count(1);
    return ok() ? std::string(take(n), n) : std::string();
  }
  /// The counterpart of FdWriter::sharedArray: adopts the child's buffer in `region`
  /// (no copy) or, when it was written inline, copies it.
  template <class T>
  void sharedArray(SceneArray<T>& v, SharedRegion* region) {
    v.clear();
    v.shrink_to_fit();
    if (pod<std::uint8_t>() == 0) return array(v);
    const std::uint64_t offset = pod<std::uint64_t>(), n = pod<std::uint64_t>();
    if (!ok() || !region || n == 0 || n > regionSize(region) / sizeof(T) ||
        offset > regionSize(region) - n * sizeof(T)) {
      ok_ = false;
      return;
    }
    {
      const AdoptionOffer offer(region, offset, n * sizeof(T));
      v.resize(n);  // takes the offered buffer: n default-initialised elements, not written
      if (offer.taken()) return;
    }
    std::memcpy(v.data(), regionBase(region) + offset, n * sizeof(T));  // not taken: copy
  }
  template <class T, class A>
  void array(std::vector<T, A>& v) {
    const std::uint64_t n = count(sizeof(T));
    v.clear();
    v.resize(n);  // the memfd's bytes need not be aligned for T: copied as bytes
    char* to = reinterpret_cast<char*>(v.data());
    for (std::uint64_t done = 0; done < n * sizeof(T) && ok();) {
      const std::uint64_t k = std::min<std::uint64_t>(n * sizeof(T) - done, kChunkBytes);
      std::memcpy(to + done, take(k), k);
      done += k;
      release();
    }
  }
  /// A count of items of `item_bytes` each that can still be in the file (else 0, not ok).
  std::uint64_t count(std::uint64_t item_bytes) {
    const std::uint64_t n = pod<std::uint64_t>();
    if (!ok() || (item_bytes > 0 && n > (size_ - at_) / item_bytes)) {
      ok_ = false;
      return 0;
    }
    return n;
  }

 private:
  static constexpr std::uint64_t kChunkBytes = 8 << 20;
  const char* take(std::uint64_t n) {
    const char* p = base_ + at_;
    at_ += n;
    return p;
  }
  /// Frees the memfd's pages up to what was read (punched out of the file, and so out of
  /// the mapping too).
  void release() {
    const std::uint64_t page = static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
    const std::uint64_t upto = at_ / page * page;
    if (upto > freed_ && ::fallocate(fd_, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, static_cast<off_t>(freed_),
                                     static_cast<off_t>(upto - freed_)) == 0)
      freed_ = upto;
  }
  int fd_;
  const char* base_ = nullptr;
  std::uint64_t size_, at_ = 0, freed_ = 0;
  int map_errno_ = 0;
  bool ok_ = true;
};

void readDiagnostics(MappedReader& r, Diagnostics& out) {
  const std::uint64_t n = r.count(1 + 8 + 4 + 8);
  for (std::uint64_t i = 0; i < n && r.ok(); ++i) {
    const bool error = r.pod<std::uint8_t>() != 0;
    std::string file = r.str();
    const int line = r.pod<std::int32_t>();
    std::string message = r.str();
    if (!r.ok()) break;
    if (error) out.error(file, line, message);
    else out.warning(file, line, message);
  }
}

/// The counterpart of writeAnimation. Every count is bounded by what the memfd still holds
/// (MappedReader::count); the indices are the evaluation's to check (animationProblems).
void readAnimation(MappedReader& r, AnimationSet& a) {
  a.clocks.resize(r.count(3 * 8 + 2 + 8));
  for (AnimClock& c : a.clocks) {
    c.cycle_s = r.pod<double>(), c.start_s = r.pod<double>(), c.stop_s = r.pod<double>();
    c.loop = r.pod<std::uint8_t>() != 0, c.enabled = r.pod<std::uint8_t>() != 0;
    c.name = r.str();
  }
  a.curves.resize(r.count(1 + 4 * 5 + 8));
  for (AnimCurve& c : a.curves) {
    c.kind = r.pod<CurveKind>(), c.clock = r.pod<std::int32_t>();
    c.key_first = r.pod<std::uint32_t>(), c.key_count = r.pod<std::uint32_t>(), c.value_first = r.pod<std::uint32_t>();
    c.width = r.pod<std::uint32_t>();
    c.name = r.str();
  }
  r.array(a.keys);
  r.array(a.values);
  a.routes.resize(r.count(4 + 1 + 4));
  for (AnimRoute& x : a.routes) x.curve = r.pod<std::int32_t>(), x.field = r.pod<AnimField>(), x.target = r.pod<std::int32_t>();
  a.nodes.resize(r.count(4 + 8 * (16 + 3 + 4 + 3 + 4 + 3) + 8));
  for (AnimNode& n : a.nodes) {
    n.parent = r.pod<std::int32_t>();
    r.bytes(n.above.m, sizeof n.above.m);
    r.bytes(n.translation, sizeof n.translation), r.bytes(n.rotation, sizeof n.rotation);
    r.bytes(n.scale, sizeof n.scale), r.bytes(n.scale_orientation, sizeof n.scale_orientation);
    r.bytes(n.center, sizeof n.center);
    n.name = r.str();
  }
  a.switches.resize(r.count(4 + 8 + 8));
  for (AnimSwitch& sw : a.switches) {
    sw.rest_choice = r.pod<std::int32_t>();
    r.array(sw.members);
    sw.name = r.str();
  }
  r.array(a.object_node);
  if (!r.ok()) a = AnimationSet();
}

/// The indices of `a` point into its own arrays and the Scene's (what evaluation indexes
/// without checking); a child that wrote others is refused as broken.
bool animationIndicesValid(const AnimationSet& a, const Scene& s) {
  // The enums as bytes from the child: in range, then the set's own checks (animation.h), which
  // bound every index the evaluation follows.
  for (const AnimCurve& c : a.curves)
    if (c.kind > CurveKind::Boolean) return false;
  for (const AnimRoute& r : a.routes)
    if (r.field > AnimField::WhichChoice) return false;
  return animationProblems(a, s.objects.size(), s.materials.size()).empty();
}

void readScene(MappedReader& r, Scene& s, SharedRegion* region) {
  s.format = r.str();
  r.sharedArray(s.positions, region);
  r.sharedArray(s.normals, region);
  r.sharedArray(s.uvs, region);
  r.sharedArray(s.object_ids, region);
  r.sharedArray(s.material_ids, region);
  r.sharedArray(s.one_sided, region);
  s.has_uvs = r.pod<std::uint8_t>() != 0;
  s.objects.resize(r.count(8));
  for (SceneObject& o : s.objects) o.name = r.str();
  s.materials.resize(r.count(3 * sizeof(Vec3f) + 3 * sizeof(float) + 8));
  for (Material& m : s.materials) {
    m.diffuse = r.pod<Vec3f>(), m.specular = r.pod<Vec3f>(), m.emissive = r.pod<Vec3f>();
    m.ambient_intensity = r.pod<float>(), m.shininess = r.pod<float>(), m.transparency = r.pod<float>();
    m.texture_file = r.str();
  }
  r.array(s.lights);
  s.viewpoints.resize(r.count(8 + 2 * sizeof(Vec3f) + 2 * sizeof(float)));
  for (Viewpoint& v : s.viewpoints) {
    v.description = r.str();
    v.position = r.pod<Vec3f>(), v.axis = r.pod<Vec3f>();
    v.angle_rad = r.pod<float>(), v.field_of_view_rad = r.pod<float>();
  }
  s.has_background = r.pod<std::uint8_t>() != 0;
  s.background_color = r.pod<Vec3f>();
  s.skipped_geometry_nodes = r.pod<std::int32_t>();
  s.headlight = r.pod<std::int32_t>();
  readAnimation(r, s.animation);
  if (!animationIndicesValid(s.animation, s)) r.fail();
}

/// RAII file descriptor.
struct Fd {
  int fd = -1;
  Fd() = default;
  explicit Fd(int f) : fd(f) {}
  ~Fd() { reset(); }
  void reset() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};

std::string signalText(int sig) {
  switch (sig) {
    case SIGSEGV: return "a segmentation fault";
    case SIGBUS: return "a bus error";
    case SIGABRT: return "an abort";
    case SIGFPE: return "an arithmetic fault";
    case SIGILL: return "an illegal instruction";
    case SIGKILL: return "killed (SIGKILL: by the system's out-of-memory killer, or by another program)";
    default: {
      const char* s = strsignal(sig);
      return std::string("signal ") + std::to_string(sig) + (s ? std::string(" (") + s + ")" : std::string());
    }
  }
}

std::string outOfMemoryText(const std::string& reader, const ChildLimits& limits) {
  return reader + " ran out of memory reading this file: it needs more than the memory budget of " +
         describeBytes(static_cast<double>(limits.max_bytes)) + " (raise it with --max-memory if the machine has it)";
}

/// Why a child that did not say done gave no result, from how it ended.
std::string endText(const std::string& reader, const ChildEnd& end, const ChildLimits& limits) {
  const std::string budget = describeBytes(static_cast<double>(limits.max_bytes));
  if (end.signal == SIGXCPU)
    return reader + " used more than its CPU time limit reading this file and was stopped; "
                    "the file is broken or far larger than a tour needs (--load-timeout SECONDS)";
  if (end.signal > 0)
    return reader + " crashed reading this file (" + signalText(end.signal) +
           "): the file is damaged or holds something the reader cannot handle (a stack "
           "overflow on deep nesting, or more than the memory budget of " + budget +
           "); check it in another viewer or export it again";
  // Exit status 0 also when the child could not be waited for.
  return reader + " stopped without a result (exit status " + std::to_string(end.exited ? end.exit_code : 0) +
         "): it ran out of memory passing the model back, or the system refused it";
}

/// What the child wrote into `memfd` (its outcome, its diagnostics into `diag`, the Scene
/// with its arrays adopted from `region`), as readInChildProcess returns it.
std::optional<Scene> readBack(int memfd, SharedRegion* region, const std::string& path, const std::string& reader,
                              const ChildLimits& limits, Diagnostics& diag) {
  struct stat st {};
  std::optional<Scene> scene;
  Outcome outcome = Outcome::Refused;
  std::string what;
  std::string failure;  // why the result could not be read back: each cause its own (no stale errno)
  if (::fstat(memfd, &st) != 0) {
    failure = std::string("fstat: ") + std::strerror(errno);
  } else if (st.st_size == 0) {
    failure = "the reader wrote nothing";
  } else {
    MappedReader r(memfd, static_cast<std::uint64_t>(st.st_size));
    if (!r.ok()) failure = std::string("mmap: ") + std::strerror(r.mapError());
    char magic[sizeof kMagic] = {};
    r.bytes(magic, sizeof magic);
    outcome = r.pod<Outcome>();
    what = r.str();
    readDiagnostics(r, diag);
    if (r.ok() && outcome == Outcome::Loaded) {
      scene.emplace();
      readScene(r, *scene, region);
    }
    if (failure.empty() && (!r.ok() || std::memcmp(magic, kMagic, sizeof kMagic) != 0))
      failure = "it is cut short or not in the form tourgen writes";
  }
  if (!failure.empty()) {
    scene.reset();
    diag.error(path, 0, "the model reader's result could not be read back (" + failure + ")");
    return std::nullopt;
  }
  switch (outcome) {
    case Outcome::Loaded: return scene;
    case Outcome::Refused:
      if (!diag.hasErrors()) diag.error(path, 0, reader + " refused the file without saying why");
      return std::nullopt;
    case Outcome::OutOfMemory:
      diag.error(path, 0, outOfMemoryText(reader, limits));
      return std::nullopt;
    case Outcome::Threw: throw std::runtime_error(reader + " failed on " + path + ": " + what);
  }
  diag.error(path, 0, "the model reader's result is not one tourgen wrote");
  return std::nullopt;
}

}  // namespace

std::optional<Scene> readInChildProcess(const std::string& path, const std::string& reader,
                                        const ChildLimits& limits,
                                        const std::function<std::optional<Scene>(Diagnostics&)>& read,
                                        Diagnostics& diag) {
  Fd memfd(::memfd_create("tourgen-scene", MFD_CLOEXEC));
  if (memfd.fd < 0) {
    diag.error(path, 0, std::string("cannot start the model reader: ") + std::strerror(errno));
    return std::nullopt;
  }
  // Where the child builds the Scene's arrays; without it (refused) they come back inline.
  const std::size_t region_bytes = limits.max_bytes > 0 ? limits.max_bytes : std::size_t(1) << 34;
  const std::unique_ptr<SharedRegion, void (*)(SharedRegion*)> region(createSharedRegion(region_bytes),
                                                                     [](SharedRegion* r) {
                                                                       if (r) finishAdoption(r);
                                                                     });
  // Free heap pages go back to the system first: the child would otherwise reuse them
  // copy-on-write, a page copy on each first write where a fresh page costs less.
  malloc_trim(0);
  const double seconds = limits.max_seconds > 0 ? std::min(limits.max_seconds, 1e7) : 1e7;
  // One byte on the done pipe says how the child ended: kDoneByte, kOutOfMemoryByte, or
  // none (it crashed or exited without a result).
  const ChildRun run = runInChildProcess(
      childProcessLimits(limits, seconds),
      [&](const ChildContext& ctx) -> int { readInChild(ctx, memfd.fd, limits, region.get(), read); }, 1);
  if (run.start_error.call) {
    const bool fork_failed = std::strcmp(run.start_error.call, "fork") == 0;
    diag.error(path, 0, std::string("cannot start the model reader") + (fork_failed ? " (fork)" : "") + ": " +
                            std::strerror(run.start_error.error));
    return std::nullopt;
  }
  if (run.timed_out) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", seconds);
    diag.error(path, 0, reader + " took longer than " + buf +
                            " s reading this file and was stopped; the file is broken or far larger than a "
                            "tour needs (raise the limit with --load-timeout SECONDS)");
    return std::nullopt;
  }
  if (run.output == std::string(1, kOutOfMemoryByte)) {
    diag.error(path, 0, outOfMemoryText(reader, limits));
    return std::nullopt;
  }
  if (run.output != std::string(1, kDoneByte)) {
    diag.error(path, 0, endText(reader, run.end, limits));
    return std::nullopt;
  }
  return readBack(memfd.fd, region.get(), path, reader, limits, diag);
}

}  // namespace tourgen

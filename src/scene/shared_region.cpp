// SceneArray storage (scene_array.h) and the shared regions behind it (shared_region.h).
#include "shared_region.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <new>
#include <vector>

#include "tourgen/scene/scene_array.h"

namespace tourgen {

struct SharedRegion {
  char* base = nullptr;
  std::size_t size = 0;
  std::size_t used = 0;    ///< child: bump pointer; parent: end of the adopted buffers [bytes from base]
  long live = 0;           ///< buffers handed out and not yet freed
  bool finished = false;   ///< parent: adoption over; unmap when live reaches 0
};

namespace {

std::mutex g_mutex;                      // guards g_regions and their counts
std::vector<SharedRegion*> g_regions;    // mapped regions of this process
SharedRegion* g_arena = nullptr;         // child: where SceneArrays are allocated

struct Offer {
  SharedRegion* region = nullptr;
  std::size_t offset = 0, bytes = 0;
  bool taken = false;
};
thread_local Offer* t_offer = nullptr;

std::size_t pageSize() {
  static const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return page;
}

SharedRegion* regionOf(const void* p) {
  const char* c = static_cast<const char*>(p);
  for (SharedRegion* r : g_regions)
    if (c >= r->base && c < r->base + r->size) return r;
  return nullptr;
}

/// Gives the whole pages inside [p, p + bytes) back (they read as zeros afterwards).
void dropPages(void* p, std::size_t bytes) {
  const std::uintptr_t page = pageSize();
  const std::uintptr_t from = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const std::uintptr_t to = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  if (to > from) ::madvise(reinterpret_cast<void*>(from), to - from, MADV_REMOVE);
}

void unmapIfDone(SharedRegion* r) {  // under g_mutex
  if (!r->finished || r->live > 0) return;
  ::munmap(r->base, r->size);
  g_regions.erase(std::find(g_regions.begin(), g_regions.end(), r));
  delete r;
}

}  // namespace

SharedRegion* createSharedRegion(std::size_t bytes) {
  bytes = (bytes + pageSize() - 1) / pageSize() * pageSize();
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (p == MAP_FAILED) return nullptr;
  auto* r = new SharedRegion;
  r->base = static_cast<char*>(p);
  r->size = bytes;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_regions.push_back(r);
  return r;
}

char* regionBase(const SharedRegion* r) { return r->base; }
std::size_t regionSize(const SharedRegion* r) { return r->size; }

void allocateSceneArraysFrom(SharedRegion* r) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_arena = r;
}

AdoptionOffer::AdoptionOffer(SharedRegion* r, std::size_t offset, std::size_t bytes) {
  t_offer = new Offer{r, offset, bytes, false};
}
AdoptionOffer::~AdoptionOffer() {
  delete t_offer;
  t_offer = nullptr;
}
bool AdoptionOffer::taken() const { return t_offer && t_offer->taken; }

void finishAdoption(SharedRegion* r) {
  std::lock_guard<std::mutex> lock(g_mutex);
  r->finished = true;
  // The reservation beyond the adopted buffers goes now (it holds address space only).
  const std::size_t keep = (r->used + pageSize() - 1) / pageSize() * pageSize();
  if (r->live > 0 && keep < r->size) {
    ::munmap(r->base + keep, r->size - keep);
    r->size = keep;
  }
  unmapIfDone(r);
}

namespace scene_memory {

void* allocate(std::size_t bytes, std::size_t align) {
  if (Offer* o = t_offer; o && !o->taken && o->bytes == bytes && o->offset + bytes <= o->region->size) {
    std::lock_guard<std::mutex> lock(g_mutex);
    o->taken = true;
    ++o->region->live;
    o->region->used = std::max(o->region->used, o->offset + bytes);
    return o->region->base + o->offset;
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  if (SharedRegion* r = g_arena) {
    const std::size_t page = pageSize();
    const std::size_t start = (r->used + page - 1) / page * page;
    if (bytes > r->size || start > r->size - bytes) throw std::bad_alloc();
    r->used = start + std::max<std::size_t>(bytes, 1);
    ++r->live;
    return r->base + start;
  }
  (void)align;  // SceneArray's element types need no more than operator new gives
  return ::operator new(bytes);
}

void deallocate(void* p, std::size_t bytes, std::size_t) noexcept {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (SharedRegion* r = regionOf(p)) {
    dropPages(p, bytes);
    --r->live;
    unmapIfDone(r);
    return;
  }
  ::operator delete(p);
}

}  // namespace scene_memory
}  // namespace tourgen

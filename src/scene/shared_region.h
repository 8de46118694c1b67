#pragma once
// Internal: the shared-memory region behind SceneArray's zero-copy hand-over from the
// loader's child process (scene_array.h). One region per isolated load:
//   parent: createSharedRegion() before fork();
//   child:  allocateSceneArraysFrom(region): every SceneArray buffer comes from it;
//   parent: adopt(region, offset, bytes) per array the child reports, then
//           finishAdoption(region); the region is unmapped once its last adopted buffer
//           is freed.
#include <cstddef>

namespace tourgen {

struct SharedRegion;

/// Maps `bytes` of shared anonymous memory (MAP_NORESERVE: pages cost only when touched).
/// nullptr when the system refuses.
SharedRegion* createSharedRegion(std::size_t bytes);
/// The region's address, size [bytes].
char* regionBase(const SharedRegion* r);
std::size_t regionSize(const SharedRegion* r);

/// Child only: from now on every SceneArray buffer is cut from `r` (page-aligned, so that
/// freeing one returns its pages); beyond its end allocation throws std::bad_alloc.
void allocateSceneArraysFrom(SharedRegion* r);

/// Parent: the next SceneArray allocation of exactly `bytes` on this thread returns the
/// buffer at `offset` in `r` instead of new memory (RAII; the offer ends with the scope).
class AdoptionOffer {
 public:
  AdoptionOffer(SharedRegion* r, std::size_t offset, std::size_t bytes);
  ~AdoptionOffer();
  /// True when the offered buffer was taken.
  bool taken() const;
  AdoptionOffer(const AdoptionOffer&) = delete;
  AdoptionOffer& operator=(const AdoptionOffer&) = delete;
};

/// Parent: no more adoptions from `r`; unmaps it now if none was adopted, else when the
/// last adopted buffer is freed.
void finishAdoption(SharedRegion* r);

}  // namespace tourgen

#pragma once
// SceneArray<T>: the std::vector that holds a Scene's flat arrays (positions, normals, …).
// Its allocator takes memory from the heap, or, while a model is read in the loader's
// child process, from a region of shared memory mapped before the fork: the child's
// triangles then lie where the parent sees them, and the parent adopts those buffers
// without copying them (scene/isolation.cpp). To the rest of tourgen it is a vector.
//
// One difference from std::vector: resize() and the sized constructor leave new elements
// uninitialised (default-initialised), which is what lets the parent adopt a buffer.
// Give a value (resize(n, 0.0f), assign(n, 0.0f)) when zeros are meant.
#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace tourgen {
namespace scene_memory {
/// `bytes` of storage: from the active shared region when there is one (the child), the
/// buffer being adopted when one is offered (the parent), else from the heap.
void* allocate(std::size_t bytes, std::size_t align);
/// Returns storage from allocate(): to the heap, or its pages to the shared region.
void deallocate(void* p, std::size_t bytes, std::size_t align) noexcept;
}  // namespace scene_memory

template <class T>
struct SceneAllocator {
  using value_type = T;
  SceneAllocator() = default;
  template <class U>
  SceneAllocator(const SceneAllocator<U>&) noexcept {}
  static_assert(alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__, "plain operator new must do");
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(scene_memory::allocate(n * sizeof(T), alignof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { scene_memory::deallocate(p, n * sizeof(T), alignof(T)); }
  /// Default-initialise (no zero fill) when no value is given.
  template <class U>
  void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U)) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  friend bool operator==(const SceneAllocator&, const SceneAllocator&) { return true; }
  friend bool operator!=(const SceneAllocator&, const SceneAllocator&) { return false; }
};

template <class T>
using SceneArray = std::vector<T, SceneAllocator<T>>;

}  // namespace tourgen

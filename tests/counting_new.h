#pragma once
// Counts the allocations of a test executable: every plain form of operator new and delete
// replaced (malloc and free), counting while g_count is set. Include it in exactly one file of
// an executable of its own (the replacements are the program's), as tests/CMakeLists.txt does
// for test_animation and test_moving_occupancy.
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_count{false};
std::atomic<long> g_allocations{0};

void* counted(std::size_t n) noexcept {
  if (g_count.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(n ? n : 1);
}
}  // namespace

// Every plain form replaced, so each new pairs with its delete (malloc with free).
void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
// GCC pairs its built-in notion of operator new with these frees once inlined and warns; here
// both sides are the replacements above, malloc and free.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

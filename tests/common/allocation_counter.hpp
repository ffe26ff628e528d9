#pragma once
// Counts heap allocations inside a window, for the real-time tests.
// Replaces the global operator new of the test binary that includes it:
// include it in exactly one translation unit per binary. Allocations outside
// a window (gtest's own) are not counted.
#include <atomic>
#include <cstdlib>
#include <new>

namespace drivebench::test {

inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};

inline void* counted_allocation(std::size_t n, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}

/// Allocations made by `f()`.
template <class F>
long allocations_in(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

}  // namespace drivebench::test

void* operator new(std::size_t n) { return drivebench::test::counted_allocation(n, 0); }
void* operator new[](std::size_t n) { return drivebench::test::counted_allocation(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return drivebench::test::counted_allocation(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return drivebench::test::counted_allocation(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

// Global allocation hook for the allocation-free proof: every operator new /
// new[] variant is replaced, and malloc, calloc, realloc, aligned_alloc and
// posix_memalign are wrapped at link time (-Wl,--wrap) for every object
// linked into the test, the firmware library included. While armed, each
// allocation is counted (and still served, so a failure reports cleanly);
// operator new goes to __real_malloc so that it counts once.
#include "alloc_hook.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
}

namespace {
std::atomic<bool> g_armed{false};
std::atomic<std::size_t> g_count{0};

void note() {
  if (g_armed.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
}

void* checked(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

namespace arcpilot::test {
void arm_alloc_hook() {
  g_count = 0;
  g_armed = true;
}
std::size_t disarm_alloc_hook() {
  g_armed = false;
  return g_count.load();
}
}  // namespace arcpilot::test

extern "C" {

void* __wrap_malloc(std::size_t n) {
  note();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t k, std::size_t n) {
  note();
  return __real_calloc(k, n);
}
void* __wrap_realloc(void* p, std::size_t n) {
  note();
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) {
  note();
  return __real_aligned_alloc(a, n);
}
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) {
  note();
  return __real_posix_memalign(p, a, n);
}
}

void* operator new(std::size_t n) {
  note();
  return checked(__real_malloc(n == 0 ? 1 : n));
}
void* operator new[](std::size_t n) {
  note();
  return checked(__real_malloc(n == 0 ? 1 : n));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return __real_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return __real_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  void* p = nullptr;
  if (__real_posix_memalign(&p, static_cast<std::size_t>(a), n == 0 ? 1 : n) != 0) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

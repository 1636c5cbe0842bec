// SPDX-License-Identifier: MIT
// Counting allocator hooks. The counters are initial-exec TLS so that reading them never allocates.
#include "firmware/alloc_counter/alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace {
__attribute__((tls_model("initial-exec"))) thread_local bool t_counting = false;
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_count = 0;
// STRIDER_ALLOC_ABORT set when counting begins: a counted allocation aborts, so a debugger or core dump shows where
// it came from (diagnosis of a non-zero rt_heap_allocations).
__attribute__((tls_model("initial-exec"))) thread_local bool t_abort = false;

inline void Note() noexcept {
  if (t_counting) {
    ++t_count;
    if (t_abort) std::abort();
  }
}
}  // namespace

namespace strider::firmware {
void AllocCounter::Begin() noexcept {
  t_abort = std::getenv("STRIDER_ALLOC_ABORT") != nullptr;
  t_count = 0;
  t_counting = true;
}
std::uint64_t AllocCounter::End() noexcept {
  t_counting = false;
  return t_count;
}
std::uint64_t AllocCounter::Count() noexcept { return t_count; }
bool AllocCounter::Suspend() noexcept {
  const bool was = t_counting;
  t_counting = false;
  return was;
}
void AllocCounter::Restore(bool counting) noexcept { t_counting = counting; }
bool AllocCounter::MallocInterposed() noexcept {
#if defined(STRIDER_SANITIZED)
  return false;
#else
  return true;
#endif
}
}  // namespace strider::firmware

#if !defined(STRIDER_SANITIZED)
// glibc's internal entry points: the interposed functions forward to them.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  Note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  Note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  Note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  Note();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  Note();
  return __libc_memalign(align, n);
}
}  // extern "C"

// operator new/delete go through malloc above, which counts; only the aligned forms need their own path.
void* operator new(std::size_t n) {
  void* p = malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new(std::size_t n, std::align_val_t a) {
  Note();
  void* p = __libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { free(p); }
#else
// Under a sanitizer the sanitizer owns malloc; count operator new only.
void* operator new(std::size_t n) {
  Note();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

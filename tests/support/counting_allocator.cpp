#include "tests/support/counting_allocator.hpp"

#include <cstdlib>
#include <new>

namespace {
thread_local bool t_counting = false;
thread_local long t_allocations = 0;

void* counted_malloc(std::size_t size) noexcept {
  if (t_counting) ++t_allocations;
  return std::malloc(size != 0 ? size : 1);
}
}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
// The nothrow forms too: LLVM (Mesa's llvmpipe) allocates with them and frees with the plain
// delete, which ASan reports as a mismatch if only the plain forms are replaced.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace dynzone::test {

AllocationCounter::AllocationCounter() {
  t_allocations = 0;
  t_counting = true;
}

AllocationCounter::~AllocationCounter() { stop(); }

long AllocationCounter::allocations() const { return running_ ? t_allocations : stopped_count_; }

void AllocationCounter::stop() {
  if (!running_) return;
  t_counting = false;
  stopped_count_ = t_allocations;
  running_ = false;
}

}  // namespace dynzone::test

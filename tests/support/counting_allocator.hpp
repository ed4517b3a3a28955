#pragma once
// Counts the calling thread's heap allocations, for the tests that show a hot path never allocates.
//
// tests/support/counting_allocator.cpp replaces the global operator new and delete (all forms the
// program uses: plain, sized and nothrow) with malloc/free plus a thread-local counter; add it to a
// test executable's SOURCES to use this header. Only the calling thread's allocations are counted,
// so a test's own worker threads (a video encoder, an LCM receiver) do not disturb the count of
// the path it measures. The replacements live in their own translation unit: inlined next to a
// new-expression, GCC 12 would take their free() for a mismatched deallocation.
//
//   test::AllocationCounter counter;     // counts from here
//   sup.step(...);
//   EXPECT_EQ(counter.allocations(), 0);

namespace dynzone::test {

/// Counts the calling thread's operator new calls between construction and destruction (or
/// stop()). Counters do not nest: one at a time per thread.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations counted so far (frozen once stopped).
  long allocations() const;
  /// Stops counting; allocations() keeps the count.
  void stop();

 private:
  bool running_ = true;
  long stopped_count_ = 0;
};

}  // namespace dynzone::test

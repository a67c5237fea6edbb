// Replaces global operator new with one that counts calls, for tests that check "no heap
// allocation". Include it in exactly one file of a test binary of its own: the
// replacement applies to the whole binary.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace handsim::testing {
inline std::atomic<long> g_allocations{0};  // test instrumentation only
inline long allocations() { return g_allocations.load(); }
}  // namespace handsim::testing

// GCC flags free() on memory from a replaced operator new; here both sides are ours.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  handsim::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's buffer): left to the runtime, its memory would
// come back through the replaced delete, a mismatch AddressSanitizer reports.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  handsim::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

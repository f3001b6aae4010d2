// core/process_setup: the allocator policy the executables set at start-up is really in effect.
#include "core/process_setup.h"

#include <cstddef>
#include <cstdlib>
#include <cstring>

#include <catch2/catch.hpp>

// defined when AddressSanitizer's runtime is linked in (the asan preset), whether or not this unit
// was compiled with it
extern "C" void __asan_init() __attribute__((weak));

TEST_CASE("keep_freed_memory takes effect under glibc: a 31 MB block comes from the heap", "[unit][core]") {
#if defined(__GLIBC__)
  if (&__asan_init != nullptr) {  // AddressSanitizer replaces malloc, and its mallopt takes nothing
    CHECK_FALSE(caerl::keep_freed_memory());
    return;
  }
  CHECK(caerl::keep_freed_memory());  // every mallopt taken (false: compiled to nothing)
  // glibc's chunk header: the size word before the block, bit 1 set for a block of its own mmap.
  // With the default thresholds (128 KB, rising only to the size of freed mmap'd blocks) a 31 MB
  // block is mmap'd; with the 32 MB threshold it comes from the heap.
  void* p = std::malloc(31u << 20);
  REQUIRE(p != nullptr);
  std::memset(p, 1, 4096);
  std::size_t size_word = 0;
  std::memcpy(&size_word, static_cast<char*>(p) - sizeof(std::size_t), sizeof size_word);
  CHECK((size_word & 2u) == 0u);
  std::free(p);
#else
  CHECK_FALSE(caerl::keep_freed_memory());
#endif
}

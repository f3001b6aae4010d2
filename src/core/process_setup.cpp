#include "core/process_setup.h"

// <cstdlib> first: it defines __GLIBC__ (through <features.h>) on glibc systems, which the test
// below needs; without a libc header before it the whole body would compile to nothing
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace caerl {

bool keep_freed_memory() {
#if defined(__GLIBC__)
  // mallopt returns 1 when it takes the value
  bool ok =
      mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;  // glibc's maximum on 64-bit: blocks up to 32 MB from the heap
  ok = mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) == 1 && ok;
  ok = mallopt(M_TOP_PAD, 64 * 1024 * 1024) == 1 && ok;
  return ok;
#else
  return false;
#endif
}

}  // namespace caerl

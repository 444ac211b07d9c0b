#include "model/allocator.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace cryptomatte::viewer {

void keep_freed_memory() noexcept {
#if defined(__GLIBC__)
    // 32 MB is glibc's largest mmap threshold on 64-bit: bands and previews stay on the
    // heap; whole frames (hundreds of MB) are still mapped and returned when freed.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace cryptomatte::viewer

// Process-wide allocator tuning for the viewer: keep freed memory for reuse instead of
// handing it back to the kernel. Loading decodes band after band into buffers of a few MB;
// with glibc's defaults each one is a fresh mmap, and the page faults cost more than the
// decompression (measured 144 -> 60 ms CPU per 4K band of 6 ranks). Call once, early.
#pragma once

namespace cryptomatte::viewer {

void keep_freed_memory() noexcept;

}  // namespace cryptomatte::viewer

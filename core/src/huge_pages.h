// Internal: pixel buffers backed by transparent huge pages. On this kind of machine (a VM)
// faulting memory in 4 KB pages costs about 10 us a page: a 4K frame's 6-rank RankImage
// (400 MB) took 1 s to zero-fill, against 0.09 s in 2 MB pages (docs/performance.md).
#pragma once

#include <cstddef>
#include <vector>

namespace cryptomatte::detail {

// Asks for huge pages over the 2 MB-aligned interior of [data, data + bytes), before the
// first touch: only a hint, which the kernel may refuse.
void advise_huge_pages(void* data, std::size_t bytes) noexcept;

// Reserves `floats` in `pixels` and asks for huge pages before the first touch (only a
// hint: the kernel may say no, and small buffers are left alone).
void reserve_in_huge_pages(std::vector<float>& pixels, std::size_t floats) noexcept;

// `pixels` holding `floats` zeros, in huge pages where it is large.
void assign_zeros(std::vector<float>& pixels, std::size_t floats);

}  // namespace cryptomatte::detail

// Internal: pixel buffers backed by transparent huge pages, so a large buffer is faulted in
// 2 MB at a time rather than 4 KB: where page faults are dear (virtual machines), a 4K frame's
// 6-rank RankImage zero-fills ten times faster (measured in docs/performance.md).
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

// The same for any large array (a tree's nodes, a hash table's slots).
template <typename T>
void reserve_huge(std::vector<T>& items, std::size_t count) noexcept {
    try {
        items.reserve(count);
    } catch (...) {
        return;  // the caller's own allocation reports running out of memory
    }
    advise_huge_pages(items.data(), count * sizeof(T));
}

// `pixels` holding `floats` zeros, in huge pages where it is large.
void assign_zeros(std::vector<float>& pixels, std::size_t floats);

}  // namespace cryptomatte::detail
